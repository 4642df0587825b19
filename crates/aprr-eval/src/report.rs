//! Summaries (`summary.json`), reports (`report.md`) and tables of several runs.

use crate::episode_result::EpisodeResult;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The averages of a run (TASK.md section 2: per episode, then averaged over all episodes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Agent name.
    pub agent: String,
    /// Perception mode.
    pub perception: String,
    /// Split.
    pub split: String,
    /// Episodes averaged.
    pub episodes: usize,
    /// Success rate (fraction).
    pub sr: f32,
    /// Oriented success rate (fraction).
    pub oriented_sr: f32,
    /// Mean DTG (m).
    pub dtg: f32,
    /// Mean DTG-geo (m).
    pub dtg_geo: f32,
    /// Mean PIC.
    pub pic: f32,
    /// Mean SPL.
    pub spl: f32,
    /// Mean steps.
    pub mean_steps: f32,
    /// Mean collisions.
    pub mean_collisions: f32,
    /// Sum of the episodes' wall times (s).
    pub episode_wall_s: f64,
    /// Wall time of the invocation that finished the run (s).
    pub wall_s: f64,
    /// Fraction of episodes that reached a state where a STOP would have succeeded (an upper
    /// bound of SR for the agent's path; 0 in summaries written before it existed).
    #[serde(default)]
    pub reached_stoppable: f32,
    /// Episodes per end reason.
    pub end_reasons: BTreeMap<String, usize>,
    /// The run's manifest (`run.json`; absent in summaries written before it existed).
    #[serde(default)]
    pub run: Option<crate::run_manifest::RunManifest>,
}

/// Averages `results` (finite DTG values only for the distance means).
pub fn summarize(
    agent: &str,
    perception: &str,
    split: &str,
    results: &[EpisodeResult],
    wall_s: f64,
) -> Summary {
    let n = results.len().max(1) as f32;
    let mean = |f: &dyn Fn(&EpisodeResult) -> f32| results.iter().map(f).sum::<f32>() / n;
    let finite_mean = |f: &dyn Fn(&EpisodeResult) -> f32| {
        let v: Vec<f32> = results.iter().map(f).filter(|x| x.is_finite()).collect();
        v.iter().sum::<f32>() / v.len().max(1) as f32
    };
    let mut end_reasons = BTreeMap::new();
    for r in results {
        *end_reasons.entry(r.end_reason.clone()).or_insert(0) += 1;
    }
    Summary {
        agent: agent.into(),
        perception: perception.into(),
        split: split.into(),
        episodes: results.len(),
        sr: mean(&|r| f32::from(u8::from(r.metrics.success))),
        oriented_sr: mean(&|r| f32::from(u8::from(r.metrics.oriented_success))),
        dtg: finite_mean(&|r| r.metrics.dtg),
        dtg_geo: finite_mean(&|r| r.metrics.dtg_geo),
        pic: mean(&|r| r.metrics.pic),
        spl: mean(&|r| r.metrics.spl),
        mean_steps: mean(&|r| r.steps as f32),
        mean_collisions: mean(&|r| r.collisions as f32),
        episode_wall_s: results.iter().map(|r| r.wall_s).sum(),
        wall_s,
        reached_stoppable: mean(&|r| f32::from(u8::from(r.first_stoppable_step.is_some()))),
        end_reasons,
        run: None,
    }
}

/// A markdown table like the paper's Table 1, one row per summary.
pub fn markdown_table(summaries: &[Summary]) -> String {
    let mut s = String::from(
        "| Method | Percep | Episodes | SR(%) | Oriented SR(%) | DTG (m) | DTG-geo (m) | PIC | SPL | Steps |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for m in summaries {
        s.push_str(&format!(
            "| {} | {} | {} | {:.1} | {:.1} | {:.2} | {:.2} | {:.4} | {:.3} | {:.0} |\n",
            m.agent,
            m.perception,
            m.episodes,
            100.0 * m.sr,
            100.0 * m.oriented_sr,
            m.dtg,
            m.dtg_geo,
            m.pic,
            m.spl,
            m.mean_steps
        ));
    }
    s
}
