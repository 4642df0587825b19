//! The shipped Rule* configuration equals the defaults; FBE differs only where documented.

use aprr_agent::RuleConfig;

#[test]
fn the_shipped_config_holds_the_defaults() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/rule.toml");
    assert_eq!(
        RuleConfig::from_toml_file(&path).unwrap(),
        RuleConfig::default()
    );
    let fbe = RuleConfig::fbe();
    assert_eq!(fbe.panorama_turns, 0);
    assert!(!fbe.visit_receptacles && !fbe.blacklist_failing_goals);
    assert_eq!(fbe.blocked_near_object_m, 1.0);
    assert_eq!(
        RuleConfig {
            panorama_turns: 12,
            visit_receptacles: true,
            blacklist_failing_goals: true,
            blocked_near_object_m: 0.85,
            ..fbe
        },
        RuleConfig::default()
    );
    let e = RuleConfig::from_toml_file(std::path::Path::new("/no/rule.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("/no/rule.toml"), "{e}");
}

/// UniTeam (configs/uniteam.toml) is Rule* without its collision-handling and map-update
/// refinements: it differs from the defaults in those four fields and nowhere else.
#[test]
fn uniteam_is_rule_star_without_its_refinements() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/uniteam.toml");
    let uniteam = RuleConfig::from_toml_file(&path).unwrap();
    assert_eq!(uniteam.min_object_frames, 1);
    assert!(!uniteam.fall_back_to_any_object && !uniteam.forget_collision_marks);
    assert_eq!(uniteam.blocked_near_object_m, 1.0);
    assert_eq!(
        RuleConfig {
            min_object_frames: 2,
            fall_back_to_any_object: true,
            blocked_near_object_m: 0.85,
            forget_collision_marks: true,
            ..uniteam
        },
        RuleConfig::default()
    );
}

#[test]
fn values_out_of_range_are_refused_naming_the_file_the_field_the_value_and_the_range() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let cases = [
        (
            "[planner]\nturn_deg = -30.0\n",
            "planner.turn_deg`: is -30, expected a finite number in 1..=180",
        ),
        ("[planner]\nturn_deg = 0.0\n", "planner.turn_deg`: is 0"),
        (
            "[planner]\ngoal_radius_m = nan\n",
            "planner.goal_radius_m`: is NaN",
        ),
        (
            "[map.camera]\ntilt_deg = nan\n",
            "map.camera.tilt_deg`: is NaN",
        ),
        ("[map]\nmax_depth_m = inf\n", "map.max_depth_m`: is inf"),
        (
            "[map]\nvision_range_cells = 0\n",
            "map.vision_range_cells`: is 0, expected 1..=480",
        ),
        (
            "stuck_window = 0\n",
            "stuck_window`: is 0, expected 1..=100000",
        ),
        ("stop_facing_deg = nan\n", "stop_facing_deg`: is NaN"),
        (
            "object_far_radius_m = 0.1\n",
            "object_far_radius_m`: is 0.1, expected a finite number in 0.5..=10",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let p = dir.join(format!("r{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let e = RuleConfig::from_toml_file(&p).unwrap_err().to_string();
        assert!(
            e.contains(expected) && e.contains(&p.display().to_string()),
            "{text}: {e}"
        );
    }
    // The map file's loader checks the planner too.
    let p = dir.join("map.toml");
    std::fs::write(&p, "[planner]\nturn_deg = 0.0\n").unwrap();
    let e = aprr_map::MapFile::from_toml_file(&p)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("planner.turn_deg") && e.contains("map.toml"),
        "{e}"
    );
    // And a Rule* agent built in code refuses a bad config too.
    let bad = RuleConfig {
        stuck_window: 0,
        ..RuleConfig::default()
    };
    assert!(aprr_agent::RuleAgent::new(bad).is_err());
}
