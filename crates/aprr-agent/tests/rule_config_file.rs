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
