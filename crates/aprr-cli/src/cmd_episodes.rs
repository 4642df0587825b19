//! `aprr episodes`: what a split contains and how hard it is.

use anyhow::{Context, Result};
use aprr_sim::{
    Episode, EpisodeGeometry, HomeLibrary, SimConfig, homes_in_split, save_episodes, train_episode,
    val_episodes,
};
use aprr_types::Split;
use clap::Parser;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `aprr episodes`.
#[derive(Parser)]
pub struct Args {
    /// Split.
    #[arg(long, value_enum, default_value = "val")]
    split: Split,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Episodes to sample for `train` (val is a fixed set of 400).
    #[arg(long, default_value_t = 400)]
    episodes: u64,
    /// Seed of the train episode stream.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Save the episodes to this file (JSON lines, see `aprr_sim::episode_file`).
    #[arg(long)]
    save: Option<PathBuf>,
    /// Statistics of the episodes of this file (checked against the homes) instead of --split.
    #[arg(long)]
    file: Option<PathBuf>,
    /// Simulator config (TOML); defaults are docs/TASK.md's.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Difficulty statistics of an episode set.
#[derive(Serialize)]
struct Stats {
    split: String,
    homes: u32,
    episodes: usize,
    mean_start_geodesic_m: f32,
    median_start_geodesic_m: f32,
    min_start_geodesic_m: f32,
    mean_area_m2: f32,
    mean_rooms: f32,
    mean_receptacles: f32,
    mean_objects: f32,
    object_categories_in_homes: usize,
    occluded_target_fraction: f32,
    mean_candidates: f32,
    mean_viewpoints: f32,
    object_histogram: BTreeMap<String, usize>,
    start_receptacle_histogram: BTreeMap<String, usize>,
}

/// Loads the simulator config from a file or the defaults.
pub fn load_config(path: &Option<PathBuf>) -> Result<SimConfig> {
    match path {
        Some(p) => Ok(SimConfig::from_toml_file(p)?),
        None => Ok(SimConfig::default()),
    }
}

/// The episodes of `split`: the fixed val set, or `n` train episodes of stream `seed`.
pub fn split_episodes(
    library: &HomeLibrary,
    split: Split,
    n: u64,
    seed: u64,
) -> Result<Vec<Episode>> {
    Ok(match split {
        Split::Val => val_episodes(library)?,
        Split::Train => (0..n)
            .into_par_iter()
            .map(|k| train_episode(library, seed, k))
            .collect::<Result<_, _>>()?,
    })
}

pub fn run(a: Args) -> Result<()> {
    let library = Arc::new(HomeLibrary::new(load_config(&a.config)?));
    let (split, episodes) = match &a.file {
        Some(path) => {
            let episodes = aprr_sim::load_episodes_checked(path, &library)?;
            let split = episodes
                .first()
                .with_context(|| format!("{}: holds no episodes", path.display()))?
                .split;
            anyhow::ensure!(
                episodes.iter().all(|e| e.split == split),
                "{}: mixes splits",
                path.display()
            );
            (split, episodes)
        }
        None => (
            a.split,
            split_episodes(&library, a.split, a.episodes, a.seed)?,
        ),
    };
    if let Some(path) = &a.save {
        save_episodes(path, &episodes).with_context(|| format!("saving {}", path.display()))?;
    }
    let stats = compute_stats(&library, split, &episodes)?;
    if a.json {
        println!("{}", serde_json::to_string(&stats)?);
    } else {
        print_table(&stats);
    }
    Ok(())
}

fn compute_stats(library: &HomeLibrary, split: Split, episodes: &[Episode]) -> Result<Stats> {
    let n_homes = homes_in_split(split);
    let homes: Vec<_> = (0..n_homes)
        .into_par_iter()
        .map(|k| library.get(split, k))
        .collect::<Result<_, _>>()?;
    let per_episode: Vec<(f32, f32, usize, usize)> = episodes
        .par_iter()
        .map(|e| {
            let home = &homes[e.home.0 as usize];
            let g = EpisodeGeometry::for_episode(home, e)?;
            let d = g.field.distance_at(glam::Vec2::new(e.start.x, e.start.y));
            let occluded = g
                .candidates
                .iter()
                .filter(|&&o| {
                    let best = home.viewpoints[o]
                        .iter()
                        .max_by(|a, b| a.coverage.total_cmp(&b.coverage));
                    best.is_some_and(|v| v.visible_fraction < 0.95)
                })
                .count();
            Ok((
                d,
                occluded as f32 / g.candidates.len() as f32,
                g.candidates.len(),
                g.viewpoints.len(),
            ))
        })
        .collect::<Result<_, aprr_sim::SimError>>()?;
    let mut dists: Vec<f32> = per_episode.iter().map(|p| p.0).collect();
    dists.sort_by(f32::total_cmp);
    let n = episodes.len().max(1) as f32;
    let mean = |f: &dyn Fn(&aprr_sim::Home) -> f32| {
        homes.iter().map(|h| f(h)).sum::<f32>() / homes.len() as f32
    };
    let mut object_histogram = BTreeMap::new();
    let mut start_receptacle_histogram = BTreeMap::new();
    for e in episodes {
        *object_histogram
            .entry(e.goal.object.name().to_string())
            .or_insert(0) += 1;
        *start_receptacle_histogram
            .entry(e.goal.start_receptacle.name().to_string())
            .or_insert(0) += 1;
    }
    let mut cats: Vec<_> = homes
        .iter()
        .flat_map(|h| h.objects.iter().map(|o| o.category))
        .collect();
    cats.sort();
    cats.dedup();
    Ok(Stats {
        split: split.name().into(),
        homes: n_homes,
        episodes: episodes.len(),
        mean_start_geodesic_m: dists.iter().sum::<f32>() / n,
        median_start_geodesic_m: median(&dists),
        min_start_geodesic_m: dists.first().copied().unwrap_or(0.0),
        mean_area_m2: mean(&|h| h.area_m2()),
        mean_rooms: mean(&|h| h.plan.rooms.len() as f32),
        mean_receptacles: mean(&|h| h.receptacles.len() as f32),
        mean_objects: mean(&|h| h.objects.len() as f32),
        object_categories_in_homes: cats.len(),
        occluded_target_fraction: per_episode.iter().map(|p| p.1).sum::<f32>() / n,
        mean_candidates: per_episode.iter().map(|p| p.2 as f32).sum::<f32>() / n,
        mean_viewpoints: per_episode.iter().map(|p| p.3 as f32).sum::<f32>() / n,
        object_histogram,
        start_receptacle_histogram,
    })
}

fn median(sorted: &[f32]) -> f32 {
    match sorted.len() {
        0 => 0.0,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

fn print_table(s: &Stats) {
    println!(
        "split {}: {} homes, {} episodes",
        s.split, s.homes, s.episodes
    );
    println!(
        "  start -> viewpoint geodesic: mean {:.2} m, median {:.2} m, min {:.2} m",
        s.mean_start_geodesic_m, s.median_start_geodesic_m, s.min_start_geodesic_m
    );
    println!(
        "  per home: area {:.1} m^2, {:.1} rooms, {:.1} receptacles, {:.1} objects",
        s.mean_area_m2, s.mean_rooms, s.mean_receptacles, s.mean_objects
    );
    println!(
        "  object categories present: {}",
        s.object_categories_in_homes
    );
    println!(
        "  per episode: {:.2} candidates, {:.1} viewpoints",
        s.mean_candidates, s.mean_viewpoints
    );
    println!(
        "  targets partly occluded from their best viewpoint: {:.1}%",
        100.0 * s.occluded_target_fraction
    );
    println!("  goal objects:");
    for (k, v) in &s.object_histogram {
        println!("    {k:<20} {v}");
    }
    println!("  start receptacles:");
    for (k, v) in &s.start_receptacle_histogram {
        println!("    {k:<20} {v}");
    }
}
