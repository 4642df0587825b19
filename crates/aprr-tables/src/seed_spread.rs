//! Training-seed variance (`aprr reproduce --train-seeds N`): a row whose learned part was
//! retrained with N seeds, its SR per seed, the spread across seeds beside the spread across
//! episodes.

use crate::row_metrics::RowMetrics;
use crate::rows::Row;
use aprr_eval::EpisodeResult;
use aprr_perception::PerceptionMode;
use serde::Serialize;

/// One retrained run of a row in one mode.
pub struct SeedRun {
    /// The row.
    pub row: &'static Row,
    /// The perception mode.
    pub mode: PerceptionMode,
    /// The training seed.
    pub seed: u64,
    /// Wall time of its training (s).
    pub train_wall_s: f64,
    /// Its episodes.
    pub results: Vec<EpisodeResult>,
}

/// The spread of a row's SR over training seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedSpread {
    /// The row's key.
    pub key: &'static str,
    /// Its name.
    pub name: &'static str,
    /// The perception mode.
    pub perception: &'static str,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// SR (%) per seed.
    pub sr: Vec<f64>,
    /// Their mean.
    pub mean: f64,
    /// Their sample standard deviation (n - 1), the spread across seeds.
    pub sd: f64,
    /// The mean half-width of the seeds' 95% bootstrap intervals over episodes.
    pub episode_half_width: f64,
    /// Training wall time per seed (s).
    pub train_wall_s: Vec<f64>,
}

/// The spreads of `runs`, one per (row, mode), in the order they first appear.
pub fn seed_spreads(runs: &[SeedRun]) -> Vec<SeedSpread> {
    let mut out: Vec<SeedSpread> = Vec::new();
    for r in runs {
        let m = RowMetrics::of(&r.results);
        let perception = r.mode.name();
        let i = match out
            .iter()
            .position(|s| s.key == r.row.key && s.perception == perception)
        {
            Some(i) => i,
            None => {
                out.push(SeedSpread {
                    key: r.row.key,
                    name: r.row.name,
                    perception,
                    seeds: vec![],
                    sr: vec![],
                    mean: 0.0,
                    sd: 0.0,
                    episode_half_width: 0.0,
                    train_wall_s: vec![],
                });
                out.len() - 1
            }
        };
        let s = &mut out[i];
        s.seeds.push(r.seed);
        s.sr.push(m.sr.mean);
        s.train_wall_s.push(r.train_wall_s);
        s.episode_half_width += (m.sr.high - m.sr.low) / 2.0;
    }
    for s in &mut out {
        let n = s.sr.len() as f64;
        s.mean = s.sr.iter().sum::<f64>() / n;
        s.sd = if s.sr.len() > 1 {
            (s.sr.iter().map(|x| (x - s.mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        s.episode_half_width /= n;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn results(successes: &[bool]) -> Vec<EpisodeResult> {
        successes
            .iter()
            .enumerate()
            .map(|(i, &ok)| {
                let mut r: EpisodeResult = serde_json::from_str(&format!(
                    r#"{{"episode":{i},"home":0,"goal":"g","success":{ok},"oriented_success":false,"dtg":1.0,"dtg_geo":1.0,"pic":0.0,"spl":0.0,"steps":10,"collisions":0,"path_length_m":1.0,"shortest_path_m":1.0,"end_reason":"max_steps","wall_s":0.0}}"#
                ))
                .unwrap();
                r.metrics.success = ok;
                r
            })
            .collect()
    }

    /// Hand-computed: SRs of 50, 75 and 25 % over three seeds have mean 50 and sample standard
    /// deviation 25; a constant run's episode interval has half-width 0.
    #[test]
    fn the_spread_across_seeds_is_the_sample_standard_deviation() {
        let row = crate::row_by_key("rule-lm").unwrap();
        let run = |seed, s: &[bool]| SeedRun {
            row,
            mode: PerceptionMode::Gt,
            seed,
            train_wall_s: 10.0,
            results: results(s),
        };
        let runs = [
            run(0, &[true, false, true, false]),
            run(1, &[true, true, true, false]),
            run(2, &[true, false, false, false]),
        ];
        let s = &seed_spreads(&runs)[0];
        assert_eq!(s.seeds, vec![0, 1, 2]);
        assert_eq!(s.sr, vec![50.0, 75.0, 25.0]);
        assert!(
            (s.mean - 50.0).abs() < 1e-9 && (s.sd - 25.0).abs() < 1e-9,
            "{s:?}"
        );
        assert!(s.episode_half_width > 0.0);
        let flat = seed_spreads(&[run(0, &[true; 4]), run(1, &[true; 4])]);
        assert_eq!((flat[0].sd, flat[0].episode_half_width), (0.0, 0.0));
    }
}
