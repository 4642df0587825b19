//! `aprr bench map`: map update, frontier and planner times on recorded frames (one core), and
//! the allocations the hot loop makes.

use crate::alloc_counter::allocations;
use crate::cmd_episodes::load_config;
use crate::scripted_walk::{Recorded, record_walk};
use anyhow::Result;
use aprr_map::{GoalSpec, MapConfig, Planner, PlannerConfig, SemanticMap};
use aprr_perception::Vocabulary;
use aprr_sim::{Env, HomeLibrary, val_episodes};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

#[derive(Serialize)]
struct MapReport {
    map_update_ms: f64,
    plan_ms: f64,
    frontier_ms: f64,
    plan_480_ms: f64,
    agent_step_ms: f64,
    frames: usize,
    allocations_per_step: f64,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// Records the walks, then replays them through map, frontier and planner, timing each.
pub fn bench_map(episodes: u32, steps: u32, json: bool, config: &Option<PathBuf>) -> Result<()> {
    anyhow::ensure!(
        episodes >= 1 && steps >= 1,
        "--episodes and --steps must be at least 1"
    );
    let library = Arc::new(HomeLibrary::new(load_config(config)?));
    let all = val_episodes(&library)?;
    let mut env = Env::new(library);
    let stride = (all.len() / episodes as usize).max(1);
    let mut walks: Vec<(Vocabulary, Vec<Recorded>)> = Vec::new();
    for e in all.iter().step_by(stride).take(episodes as usize) {
        walks.push((
            Vocabulary::for_goal(e.goal),
            record_walk(&mut env, e, steps, 0)?,
        ));
    }
    let mut map = SemanticMap::new(MapConfig::default())?;
    let mut planner = Planner::new(PlannerConfig::default());
    let dilation = planner.config().dilation_cells;
    let (mut update, mut plan, mut front, mut big) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut frontier = Vec::with_capacity(1 << 16);
    let (mut counted_steps, mut counted_allocs) = (0u64, 0u64);
    for (vocab, frames) in &walks {
        map.reset();
        for (k, f) in frames.iter().enumerate() {
            let a0 = allocations();
            let t = Instant::now();
            map.update(&f.observation, &f.detections, vocab, f.last_action)?;
            let t1 = Instant::now();
            map.frontier(&mut frontier);
            let t2 = Instant::now();
            let p = planner.plan(
                &map,
                &GoalSpec {
                    cells: &frontier,
                    radius_m: 0.0,
                },
                dilation,
            );
            let t3 = Instant::now();
            std::hint::black_box(p);
            // The first frames of an episode warm the buffers up (ray table, planner window).
            if k >= 2 {
                counted_allocs += allocations() - a0;
                counted_steps += 1;
            }
            update.push((t1 - t).as_secs_f64() * 1e3);
            front.push((t2 - t1).as_secs_f64() * 1e3);
            plan.push((t3 - t2).as_secs_f64() * 1e3);
        }
        // Worst case: a goal at the corner of the 480 x 480 local window.
        let g = *map.geometry();
        let a = map.agent_cell();
        let half = map.config().local_cells / 2 - 1;
        let corner = g.index(
            (a / g.cols + half).min(g.rows - 1),
            (a % g.cols + half).min(g.cols - 1),
        );
        let t = Instant::now();
        std::hint::black_box(planner.plan(
            &map,
            &GoalSpec {
                cells: &[corner],
                radius_m: 0.0,
            },
            dilation,
        ));
        big.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let frames = update.len();
    let (u, f, p) = (median(&mut update), median(&mut front), median(&mut plan));
    let report = MapReport {
        map_update_ms: u,
        plan_ms: p,
        frontier_ms: f,
        plan_480_ms: median(&mut big),
        agent_step_ms: u + f + p,
        frames,
        allocations_per_step: counted_allocs as f64 / counted_steps.max(1) as f64,
    };
    if json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "map over {} frames (medians, one core): update {:.3} ms, frontier {:.3} ms, plan {:.3} ms, plan on a full 480x480 window {:.2} ms; {:.2} allocations per step",
            report.frames,
            report.map_update_ms,
            report.frontier_ms,
            report.plan_ms,
            report.plan_480_ms,
            report.allocations_per_step
        );
    }
    Ok(())
}
