//! Episode sampling (TASK.md sections 1 and 3): a goal whose candidates have viewpoints, and a
//! navigable start at least 3 m geodesic from every viewpoint, uniform over such cells.
//! `val` is a fixed set of 400 episodes over its 12 homes; `train` samples on demand from a seed.

use crate::config::SimConfig;
use crate::episode::{Episode, EpisodeGeometry};
use crate::error::{SimError, SimResult};
use crate::home::Home;
use crate::home_generator::homes_in_split;
use crate::home_library::HomeLibrary;
use aprr_types::{EpisodeId, Goal, ObjectCategory, Pose2, ReceptacleCategory, Split};
use rand::seq::{IndexedRandom, SliceRandom};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::collections::BTreeSet;

/// Episodes in the fixed val set (the paper's protocol).
pub const VAL_EPISODES: u32 = 400;

/// The (object, start receptacle) pairs of `home` that have at least one candidate, sorted.
pub fn goal_pairs(home: &Home) -> Vec<(ObjectCategory, ReceptacleCategory)> {
    let set: BTreeSet<_> = (0..home.objects.len())
        .filter(|&i| !home.viewpoints[i].is_empty())
        .map(|i| {
            (
                home.objects[i].category,
                home.receptacles[home.objects[i].receptacle].category,
            )
        })
        .collect();
    set.into_iter().collect()
}

/// Samples a start pose for `goal` in `home`, or `None` when no navigable cell is far enough.
pub fn sample_start(
    home: &Home,
    geometry: &EpisodeGeometry,
    min_geodesic: f32,
    rng: &mut impl Rng,
) -> Option<Pose2> {
    let g = &home.nav.geometry;
    let cells: Vec<usize> = (0..g.len())
        .filter(|&i| {
            let d = geometry.field.distance[i];
            home.nav.component[i] == home.main_component && d.is_finite() && d >= min_geodesic
        })
        .collect();
    let &i = cells.choose(rng)?;
    let p = g.center(i / g.cols, i % g.cols);
    Some(Pose2::new(
        p.x,
        p.y,
        rng.random_range(-std::f32::consts::PI..std::f32::consts::PI),
    ))
}

/// Draws one episode in `home` from `rng`, or `None` when the home has no usable goal.
pub fn sample_episode(
    home: &Home,
    id: EpisodeId,
    config: &SimConfig,
    rng: &mut impl Rng,
) -> Option<Episode> {
    sample_episode_with_geometry(home, id, config, rng).map(|(e, _)| e)
}

/// As [`sample_episode`], with the episode's geometry (which depends only on the home and the
/// goal), so a reset need not compute it again.
pub fn sample_episode_with_geometry(
    home: &Home,
    id: EpisodeId,
    config: &SimConfig,
    rng: &mut impl Rng,
) -> Option<(Episode, EpisodeGeometry)> {
    let pairs = goal_pairs(home);
    let &(object, start_receptacle) = pairs.choose(rng)?;
    episode_for_pair(home, id, (object, start_receptacle), config, rng)
}

fn episode_for_pair(
    home: &Home,
    id: EpisodeId,
    (object, start_receptacle): (ObjectCategory, ReceptacleCategory),
    config: &SimConfig,
    rng: &mut impl Rng,
) -> Option<(Episode, EpisodeGeometry)> {
    let others: Vec<_> = home
        .receptacle_categories()
        .into_iter()
        .filter(|&c| c != start_receptacle)
        .collect();
    let goal_receptacle = *others.choose(rng)?;
    let goal = Goal {
        object,
        start_receptacle,
        goal_receptacle,
    };
    let geometry = EpisodeGeometry::new(home, &goal);
    let start = sample_start(home, &geometry, config.episode.min_start_geodesic_m, rng)?;
    let episode = Episode {
        id,
        split: home.split,
        home: home.index,
        start,
        goal,
    };
    Some((episode, geometry))
}

/// The fixed val set: 400 episodes, home k getting 400/12 (the first 400 mod 12 homes one more),
/// goals cycling through a shuffled list of the home's goal pairs so that each home's episodes
/// vary. Ids are 0..400 in home order.
pub fn val_episodes(library: &HomeLibrary) -> SimResult<Vec<Episode>> {
    let homes = homes_in_split(Split::Val);
    let per_home: Vec<u32> = (0..homes)
        .map(|k| VAL_EPISODES / homes + u32::from(k < VAL_EPISODES % homes))
        .collect();
    let lists: Vec<SimResult<Vec<Episode>>> = (0..homes)
        .into_par_iter()
        .map(|k| {
            let home = library.get(Split::Val, k)?;
            let first: u32 = per_home[..k as usize].iter().sum();
            home_episodes(&home, first, per_home[k as usize], library.config())
        })
        .collect();
    let mut out = Vec::with_capacity(VAL_EPISODES as usize);
    for l in lists {
        out.extend(l?);
    }
    Ok(out)
}

fn home_episodes(
    home: &Home,
    first_id: u32,
    n: u32,
    config: &SimConfig,
) -> SimResult<Vec<Episode>> {
    let mut rng = ChaCha8Rng::seed_from_u64(home.seed ^ 0x6570_6973_6f64_6573);
    let mut pairs = goal_pairs(home);
    pairs.shuffle(&mut rng);
    let mut out = Vec::with_capacity(n as usize);
    let mut tries = 0;
    while out.len() < n as usize {
        if pairs.is_empty() || tries > 20 * n as usize {
            return Err(SimError::Episode {
                episode: first_id + out.len() as u32,
                message: format!(
                    "home {} of {} has too few usable goals",
                    home.index, home.split
                ),
            });
        }
        let pair = pairs[tries % pairs.len()];
        tries += 1;
        let id = EpisodeId(first_id + out.len() as u32);
        if let Some((e, _)) = episode_for_pair(home, id, pair, config, &mut rng) {
            out.push(e);
        }
    }
    Ok(out)
}

/// Train episode `k` of the stream seeded by `seed`: a uniformly drawn training home and an
/// episode in it. The same (seed, k) always gives the same episode.
pub fn train_episode(library: &HomeLibrary, seed: u64, k: u64) -> SimResult<Episode> {
    train_episode_prepared(library, seed, k).map(|p| p.episode)
}

/// A training episode with its home and geometry, ready for [`crate::Env::reset_prepared`].
pub struct PreparedEpisode {
    /// The episode.
    pub episode: Episode,
    /// Its home.
    pub home: std::sync::Arc<Home>,
    /// Its geometry (candidates, viewpoints, geodesic field).
    pub geometry: EpisodeGeometry,
}

/// As [`train_episode`], keeping the home and the geometry the sampler computed.
pub fn train_episode_prepared(
    library: &HomeLibrary,
    seed: u64,
    k: u64,
) -> SimResult<PreparedEpisode> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(k);
    for _ in 0..16 {
        let index = rng.random_range(0..homes_in_split(Split::Train));
        let home = library.get(Split::Train, index)?;
        let sampled =
            sample_episode_with_geometry(&home, EpisodeId(k as u32), library.config(), &mut rng);
        if let Some((episode, geometry)) = sampled {
            return Ok(PreparedEpisode {
                episode,
                home,
                geometry,
            });
        }
    }
    Err(SimError::Episode {
        episode: k as u32,
        message: "no training home gave a usable episode".into(),
    })
}
