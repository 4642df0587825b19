//! The episode-set file format (version 1), JSON lines:
//!
//! ```text
//! {"format":"aprr-episodes","version":1,"generator_version":1}
//! {"id":0,"split":"val","home":0,"start":[3.175,4.925,1.2],"object":"cup","start_receptacle":"table","goal_receptacle":"counter"}
//! ...
//! ```
//!
//! The first line is a header; every following line is one episode: its id, the split and index
//! of its home, the start pose `[x m, y m, yaw rad]` in the home's world frame and the goal's OVMM
//! category names. Candidates and viewpoints are not stored: they follow from the home and the
//! goal. Homes are those of `generator_version`; a file made for another version is refused,
//! because its homes differ.

use crate::episode::Episode;
use crate::error::{SimError, SimResult};
use crate::home::GENERATOR_VERSION;
use crate::home_library::HomeLibrary;
use aprr_types::{EpisodeId, Goal, HomeIndex, ObjectCategory, Pose2, ReceptacleCategory, Split};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// Format name in the header.
pub const EPISODE_FORMAT: &str = "aprr-episodes";
/// Current format version.
pub const EPISODE_FORMAT_VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    format: String,
    version: u32,
    generator_version: u32,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Record {
    id: u32,
    split: String,
    home: u32,
    start: [f32; 3],
    object: String,
    start_receptacle: String,
    goal_receptacle: String,
}

/// Writes `episodes` to `path`.
pub fn save_episodes(path: &Path, episodes: &[Episode]) -> SimResult<()> {
    let io = |e: std::io::Error| SimError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let header = Header {
        format: EPISODE_FORMAT.into(),
        version: EPISODE_FORMAT_VERSION,
        generator_version: GENERATOR_VERSION,
    };
    writeln!(
        f,
        "{}",
        serde_json::to_string(&header).expect("header serialises")
    )
    .map_err(io)?;
    for e in episodes {
        let r = Record {
            id: e.id.0,
            split: e.split.name().into(),
            home: e.home.0,
            start: [e.start.x, e.start.y, e.start.yaw],
            object: e.goal.object.name().into(),
            start_receptacle: e.goal.start_receptacle.name().into(),
            goal_receptacle: e.goal.goal_receptacle.name().into(),
        };
        writeln!(
            f,
            "{}",
            serde_json::to_string(&r).expect("record serialises")
        )
        .map_err(io)?;
    }
    f.flush().map_err(io)
}

/// Reads an episode file, naming the line of the first problem.
pub fn load_episodes(path: &Path) -> SimResult<Vec<Episode>> {
    let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_episodes(&text, &path.display().to_string())
}

/// Reads an episode file and checks every episode against the homes of `library`: the home
/// exists in its split and the start pose is on the navigable grid. Errors name the line.
pub fn load_episodes_checked(path: &Path, library: &HomeLibrary) -> SimResult<Vec<Episode>> {
    let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let name = path.display().to_string();
    let lined = parse_lined(&text, &name)?;
    for (line, e) in &lined {
        let home = library.get(e.split, e.home.0)?;
        if !home.nav.is_navigable(glam::Vec2::new(e.start.x, e.start.y)) {
            return Err(SimError::EpisodeFile {
                path: name.clone(),
                line: *line,
                message: format!(
                    "episode {}: the start ({:.2}, {:.2}) is not on the navigable grid of {} home {}",
                    e.id.0, e.start.x, e.start.y, e.split, e.home.0
                ),
            });
        }
    }
    Ok(lined.into_iter().map(|(_, e)| e).collect())
}

/// Parses episode-file text; `name` is used in errors.
pub fn parse_episodes(text: &str, name: &str) -> SimResult<Vec<Episode>> {
    Ok(parse_lined(text, name)?
        .into_iter()
        .map(|(_, e)| e)
        .collect())
}

/// The episodes of episode-file text with their 1-based line numbers.
fn parse_lined(text: &str, name: &str) -> SimResult<Vec<(usize, Episode)>> {
    let err = |line: usize, message: String| SimError::EpisodeFile {
        path: name.into(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, first) = lines
        .next()
        .ok_or_else(|| err(1, "empty file: expected a header line".into()))?;
    let header: Header =
        serde_json::from_str(first).map_err(|e| err(1, format!("bad header: {e}")))?;
    if header.format != EPISODE_FORMAT {
        return Err(err(
            1,
            format!("format is `{}`, expected `{EPISODE_FORMAT}`", header.format),
        ));
    }
    if header.version != EPISODE_FORMAT_VERSION {
        return Err(err(
            1,
            format!(
                "format version {} is not supported (expected {EPISODE_FORMAT_VERSION})",
                header.version
            ),
        ));
    }
    if header.generator_version != GENERATOR_VERSION {
        return Err(err(
            1,
            format!(
                "made for home generator version {}, this build has {GENERATOR_VERSION}",
                header.generator_version
            ),
        ));
    }
    let mut out = Vec::new();
    let mut ids = std::collections::BTreeMap::new();
    for (i, l) in lines {
        let line = i + 1;
        let r: Record =
            serde_json::from_str(l).map_err(|e| err(line, format!("bad episode record: {e}")))?;
        let episode = record_to_episode(r).map_err(|m| err(line, m))?;
        if let Some(first) = ids.insert(episode.id.0, line) {
            return Err(err(
                line,
                format!(
                    "episode id {} is used twice (first on line {first})",
                    episode.id.0
                ),
            ));
        }
        out.push((line, episode));
    }
    Ok(out)
}

fn record_to_episode(r: Record) -> Result<Episode, String> {
    let split: Split = r
        .split
        .parse()
        .map_err(|e: aprr_types::ParseSplitError| e.to_string())?;
    let object = ObjectCategory::from_name(&r.object)
        .ok_or(format!("unknown object category `{}`", r.object))?;
    let rec = |n: &str| {
        ReceptacleCategory::from_name(n).ok_or(format!("unknown receptacle category `{n}`"))
    };
    if r.start.iter().any(|v| !v.is_finite()) {
        return Err("start pose has a non-finite value".into());
    }
    let homes = crate::home_generator::homes_in_split(split);
    if r.home >= homes {
        return Err(format!(
            "home {} is out of range: {split} has homes 0..{}",
            r.home,
            homes - 1
        ));
    }
    Ok(Episode {
        id: EpisodeId(r.id),
        split,
        home: HomeIndex(r.home),
        start: Pose2::new(r.start[0], r.start[1], r.start[2]),
        goal: Goal {
            object,
            start_receptacle: rec(&r.start_receptacle)?,
            goal_receptacle: rec(&r.goal_receptacle)?,
        },
    })
}
