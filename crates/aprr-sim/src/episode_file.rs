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

/// Parses episode-file text; `name` is used in errors.
pub fn parse_episodes(text: &str, name: &str) -> SimResult<Vec<Episode>> {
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
    for (i, l) in lines {
        let line = i + 1;
        let r: Record =
            serde_json::from_str(l).map_err(|e| err(line, format!("bad episode record: {e}")))?;
        out.push(record_to_episode(r).map_err(|m| err(line, m))?);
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
