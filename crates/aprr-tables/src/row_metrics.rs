//! One row's metrics over its episodes, each with its 95% bootstrap interval.

use aprr_eval::{EpisodeResult, MeanInterval, bootstrap_mean};
use serde::Serialize;

/// The metrics of one row in one perception mode (SR and oriented SR in %).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RowMetrics {
    /// Episodes averaged.
    pub episodes: usize,
    /// Success rate (%).
    pub sr: MeanInterval,
    /// Oriented success rate (%).
    pub oriented_sr: MeanInterval,
    /// Distance to the goal (m), over the episodes where it is finite.
    pub dtg: MeanInterval,
    /// Geodesic distance to the nearest viewpoint (m), where finite.
    pub dtg_geo: MeanInterval,
    /// Pick-goal IoU coverage.
    pub pic: MeanInterval,
    /// Success weighted by path length.
    pub spl: MeanInterval,
    /// Steps.
    pub steps: MeanInterval,
    /// Rejected moves.
    pub collisions: MeanInterval,
}

/// A metric's value for one episode (as a fraction for SR).
pub type EpisodeValue = fn(&EpisodeResult) -> f64;

/// Success (0 or 1).
pub fn success(r: &EpisodeResult) -> f64 {
    f64::from(u8::from(r.metrics.success))
}

/// PIC.
pub fn pic(r: &EpisodeResult) -> f64 {
    f64::from(r.metrics.pic)
}

fn interval(results: &[EpisodeResult], f: EpisodeValue, scale: f64) -> MeanInterval {
    let v: Vec<f64> = results
        .iter()
        .map(|r| f(r) * scale)
        .filter(|x| x.is_finite())
        .collect();
    bootstrap_mean(&v)
}

impl RowMetrics {
    /// The metrics of `results` (the same averages as the run's `summary.json`).
    pub fn of(results: &[EpisodeResult]) -> Self {
        Self {
            episodes: results.len(),
            sr: interval(results, success, 100.0),
            oriented_sr: interval(
                results,
                |r| f64::from(u8::from(r.metrics.oriented_success)),
                100.0,
            ),
            dtg: interval(results, |r| f64::from(r.metrics.dtg), 1.0),
            dtg_geo: interval(results, |r| f64::from(r.metrics.dtg_geo), 1.0),
            pic: interval(results, pic, 1.0),
            spl: interval(results, |r| f64::from(r.metrics.spl), 1.0),
            steps: interval(results, |r| f64::from(r.steps), 1.0),
            collisions: interval(results, |r| f64::from(r.collisions), 1.0),
        }
    }
}
