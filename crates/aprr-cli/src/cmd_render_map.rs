//! `aprr render-map`: the semantic map, its frontier and a plan after N steps of a scripted walk.

use crate::cmd_episodes::load_config;
use crate::png::save_rgb;
use crate::scripted_walk::record_walk;
use anyhow::{Context, Result};
use aprr_map::{GoalSpec, MapConfig, Overlay, Planner, PlannerConfig, SemanticMap, map_image};
use aprr_perception::Vocabulary;
use aprr_sim::{Env, HomeLibrary, val_episodes};
use aprr_types::Split;
use clap::Parser;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `aprr render-map`.
#[derive(Parser)]
pub struct Args {
    /// Split (only `val` has a fixed episode list).
    #[arg(long, value_enum, default_value = "val")]
    split: Split,
    /// Episode id in the val set.
    #[arg(long, default_value_t = 0)]
    episode: u32,
    /// Steps of the scripted walk.
    #[arg(long, default_value_t = 200)]
    steps: u32,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    anyhow::ensure!(
        a.split == Split::Val,
        "render-map walks val episodes; `--split {}` is not supported",
        a.split
    );
    let library = Arc::new(HomeLibrary::new(load_config(&a.config)?));
    let episodes = val_episodes(&library)?;
    let episode = episodes.get(a.episode as usize).with_context(|| {
        format!(
            "episode {} is out of range: val has {} episodes (0..{})",
            a.episode,
            episodes.len(),
            episodes.len()
        )
    })?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut env = Env::new(library);
    let frames = record_walk(&mut env, episode, a.steps, 0)?;
    let vocab = Vocabulary::for_goal(episode.goal);
    let mut map = SemanticMap::new(MapConfig::default())?;
    for f in &frames {
        map.update(&f.observation, &f.detections, &vocab, f.last_action)?;
    }
    let mut frontier = Vec::new();
    map.frontier(&mut frontier);
    let mut planner = Planner::new(PlannerConfig::default());
    let plan = planner.plan(
        &map,
        &GoalSpec {
            cells: &frontier,
            radius_m: 0.0,
        },
        planner.config().dilation_cells,
    );
    let path = planner.last_path(map.agent_cell(), map.geometry().cols);
    let overlays = [
        Overlay {
            cells: &frontier,
            color: [255, 140, 0],
        },
        Overlay {
            cells: &path,
            color: [220, 20, 20],
        },
    ];
    let img = map_image(&map, &overlays, 2);
    save_rgb(&a.out.join("map.png"), &img)?;
    println!(
        "episode {} '{}' after {} steps: {} explored cells, {} frontier cells, plan to the nearest frontier {:.2} m ({}); wrote {}",
        episode.id,
        episode.goal,
        frames.len() - 1,
        map.layer(aprr_map::Channel::Explored)
            .iter()
            .filter(|&&v| v == 1)
            .count(),
        frontier.len(),
        plan.distance_m,
        plan.action,
        a.out.join("map.png").display()
    );
    Ok(())
}
