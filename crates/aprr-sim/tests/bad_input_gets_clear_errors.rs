//! Bad input gets a clear error naming what was wrong, never a panic.

use aprr_sim::{
    HomeLibrary, SimConfig, SimError, load_episodes_checked, parse_episodes, parse_resolution,
    save_episodes, val_episodes,
};
use aprr_types::Split;

#[test]
fn unknown_split_and_home_out_of_range() {
    let e = "validation".parse::<Split>().unwrap_err().to_string();
    assert!(e.contains("validation") && e.contains("train"), "{e}");
    let lib = HomeLibrary::new(SimConfig::default());
    let e = lib.get(Split::Val, 12).unwrap_err();
    assert!(
        matches!(
            e,
            SimError::HomeOutOfRange {
                index: 12,
                count: 12,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("0..12"), "{e}");
}

#[test]
fn bad_resolutions() {
    for s in ["0x0", "160x0", "99999x120", "160", "160x120x3", "ax1"] {
        let e = parse_resolution(s).unwrap_err().to_string();
        assert!(
            e.contains("resolution") && e.contains("HEIGHTxWIDTH"),
            "{s}: {e}"
        );
    }
}

#[test]
fn episode_files_round_trip_and_bad_lines_are_named() {
    let lib = HomeLibrary::new(SimConfig::default());
    let episodes = val_episodes(&lib).unwrap();
    let scratch = tempfile::tempdir().unwrap();
    let path = scratch.path().join("episodes.jsonl");
    save_episodes(&path, &episodes[..5]).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(parse_episodes(&text, "f").unwrap(), episodes[..5]);

    // Truncated in the middle of line 4.
    let cut = text.lines().take(3).collect::<Vec<_>>().join("\n")
        + "\n"
        + &text.lines().nth(3).unwrap()[..20];
    let e = parse_episodes(&cut, "ep.jsonl").unwrap_err().to_string();
    assert!(e.starts_with("ep.jsonl:4:"), "{e}");

    let wrong_version = text.replacen("\"version\":1", "\"version\":7", 1);
    let e = parse_episodes(&wrong_version, "ep.jsonl")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("ep.jsonl:1:") && e.contains("version 7"),
        "{e}"
    );

    let unknown = text.replacen(
        &format!("\"object\":\"{}\"", episodes[1].goal.object),
        "\"object\":\"unicorn\"",
        1,
    );
    let e = parse_episodes(&unknown, "ep.jsonl")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("ep.jsonl:3:") && e.contains("unicorn"), "{e}");

    let e = parse_episodes("", "empty.jsonl").unwrap_err().to_string();
    assert!(e.contains("empty.jsonl:1:"), "{e}");

    // An id used twice: the second line is named, with the first.
    let twice = format!("{text}{}\n", text.lines().nth(2).unwrap());
    let e = parse_episodes(&twice, "ep.jsonl").unwrap_err().to_string();
    assert!(
        e.starts_with("ep.jsonl:7:") && e.contains("id 1 is used twice (first on line 3)"),
        "{e}"
    );

    // A home out of the split's range.
    let far = text.replacen("\"home\":0,", "\"home\":12,", 1);
    let e = parse_episodes(&far, "ep.jsonl").unwrap_err().to_string();
    assert!(
        e.starts_with("ep.jsonl:2:") && e.contains("home 12 is out of range"),
        "{e}"
    );
}

#[test]
fn an_episode_file_whose_start_is_off_the_navigable_grid_is_refused_naming_the_line() {
    let lib = HomeLibrary::new(SimConfig::default());
    let episodes = val_episodes(&lib).unwrap();
    let scratch = tempfile::tempdir().unwrap();
    let path = scratch.path().join("episodes.jsonl");
    save_episodes(&path, &episodes[..3]).unwrap();
    assert_eq!(load_episodes_checked(&path, &lib).unwrap(), episodes[..3]);
    // Episode 1 starts at (-50, -50): outside every home.
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.lines().nth(2).unwrap();
    let i = start.find("\"start\":[").unwrap() + "\"start\":[".len();
    let j = i + start[i..].find(',').unwrap();
    let k = j + 1 + start[j + 1..].find(',').unwrap();
    let moved = format!("{}-50,-50{}", &start[..i], &start[k..]);
    std::fs::write(&path, text.replacen(start, &moved, 1)).unwrap();
    let e = load_episodes_checked(&path, &lib).unwrap_err().to_string();
    assert!(
        e.contains(":3:")
            && e.contains("episode 1: the start (-50.00, -50.00) is not on the navigable grid"),
        "{e}"
    );
}

#[test]
fn bad_config_files_name_the_field() {
    let scratch = tempfile::tempdir().unwrap();
    let path = scratch.path().join("sim.toml");
    std::fs::write(&path, "[camera]\nheight = 0\n").unwrap();
    let e = SimConfig::from_toml_file(&path).unwrap_err().to_string();
    assert!(e.contains("camera.height"), "{e}");
    std::fs::write(&path, "[nav]\nturn_degrees = 15\n").unwrap();
    let e = SimConfig::from_toml_file(&path).unwrap_err().to_string();
    assert!(e.contains("turn_degrees"), "{e}");
    let e = SimConfig::from_toml_file(std::path::Path::new("/no/such/sim.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("/no/such/sim.toml"), "{e}");
}

#[test]
fn the_shipped_config_file_holds_the_defaults() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/sim.toml");
    assert_eq!(
        SimConfig::from_toml_file(&path).unwrap(),
        SimConfig::default()
    );
}
