//! A hand-built home for tests and examples: one 7 m x 4 m room (0.5 m cells) with a table whose
//! right end holds a cup at (6.75, 2.75), and an episode "cup on table" starting at the far end.

use crate::ascii_home::home_from_ascii;
use crate::config::SimConfig;
use crate::episode::Episode;
use crate::error::SimResult;
use crate::home_library::HomeLibrary;
use aprr_types::{EpisodeId, Goal, HomeIndex, ObjectCategory, Pose2, ReceptacleCategory, Split};
use std::sync::Arc;

/// The room's plan (see `ascii_home.rs`): `T` table, `o` a cup on it.
pub const CUP_ROOM: &str = "
################
#..............#
#..............#
#..............#
#...........To.#
#...........TT.#
#..............#
#..............#
#..............#
################
";

/// A library whose train home 0 is the cup room (built with `config`), and its episode: find the
/// cup on the table (then the shelves) from (1.25, 2.25) facing +x, at most `config`'s steps.
pub fn cup_room(config: &SimConfig) -> SimResult<(Arc<HomeLibrary>, Episode)> {
    let library = Arc::new(HomeLibrary::new(config.clone()));
    library.insert(Split::Train, 0, home_from_ascii(CUP_ROOM, 0.5, config)?)?;
    let goal = Goal {
        object: ObjectCategory::from_name("cup").expect("a catalogue object"),
        start_receptacle: ReceptacleCategory::from_name("table").expect("a receptacle"),
        goal_receptacle: ReceptacleCategory::from_name("shelves").expect("a receptacle"),
    };
    let episode = Episode {
        id: EpisodeId(0),
        split: Split::Train,
        home: HomeIndex(0),
        start: Pose2::new(1.25, 2.25, 0.0),
        goal,
    };
    Ok((library, episode))
}
