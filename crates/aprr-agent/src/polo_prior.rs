//! PoLo's object-location prior (Wang & Soh, ICRA 2024; paper Table 1's PoLo row), ours as
//! counted on the `train` homes: how often a receptacle of category c has a candidate (an object
//! of the goal's category on a receptacle of its start category) within `radius_m`. The counts
//! come from `aprr polo-prior` (crate `aprr-train`), which reads the simulator's train homes;
//! this crate only reads the file, so the agent never sees a home.

use aprr_map::MapError;
use aprr_types::{Goal, ReceptacleCategory};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the file layout.
pub const POLO_PRIOR_VERSION: u32 = 1;

/// The counts of the prior (`models/polo_prior.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoloPrior {
    /// Layout version ([`POLO_PRIOR_VERSION`]).
    pub format_version: u32,
    /// Where the counts come from (split, homes, generator).
    pub source: String,
    /// A candidate is near a receptacle within this distance of its footprint, metres.
    pub radius_m: f32,
    /// Pseudo-count with which an (object, start, c) estimate leans on the (start, c) one.
    pub backoff_weight: f32,
    /// `[hits, total]` per (start receptacle s, receptacle c), index `s * 21 + c`, over every
    /// target object category: c-instances with a candidate on an s within the radius, and all
    /// c-instances, in homes that hold such candidates.
    pub receptacle_pairs: Vec<[u32; 2]>,
    /// `[object, start, c, hits, total]`: the same counts for one target object category.
    pub object_entries: Vec<[u32; 5]>,
}

/// The prior of one goal: the probability of a candidate within the radius of a receptacle of
/// each category, and of any receptacle (a frontier with none seen near it).
#[derive(Clone, Debug, PartialEq)]
pub struct GoalPrior {
    /// Per receptacle category (by index).
    pub near: Vec<f32>,
    /// Of any receptacle.
    pub base: f32,
}

const R: usize = ReceptacleCategory::COUNT;

impl PoloPrior {
    /// Reads and checks a prior file.
    pub fn from_json_file(path: &Path) -> Result<Self, MapError> {
        let err = |message: String| MapError::Config {
            field: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let p: Self = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
        p.validate().map_err(err)?;
        Ok(p)
    }

    /// Checks the layout and the counts.
    pub fn validate(&self) -> Result<(), String> {
        if self.format_version != POLO_PRIOR_VERSION {
            return Err(format!(
                "format_version is {}, expected {POLO_PRIOR_VERSION} (rerun `aprr polo-prior`)",
                self.format_version
            ));
        }
        if self.receptacle_pairs.len() != R * R {
            return Err(format!(
                "receptacle_pairs has {} entries, expected {}",
                self.receptacle_pairs.len(),
                R * R
            ));
        }
        if !(self.backoff_weight.is_finite() && self.backoff_weight >= 0.0) {
            return Err(format!(
                "backoff_weight is {}, expected >= 0",
                self.backoff_weight
            ));
        }
        let bad = self.receptacle_pairs.iter().any(|[h, t]| h > t)
            || self.object_entries.iter().any(|e| {
                e[0] as usize >= aprr_types::ObjectCategory::COUNT
                    || e[1] as usize >= R
                    || e[2] as usize >= R
                    || e[3] > e[4]
            });
        if bad {
            return Err("a count has more hits than total or a category out of range".into());
        }
        Ok(())
    }

    /// The prior of `goal`: Laplace-smoothed (start, c) rates, each refined by the goal object's
    /// own counts with [`Self::backoff_weight`] pseudo-counts of the (start, c) rate.
    pub fn for_goal(&self, goal: &Goal) -> GoalPrior {
        let s = goal.start_receptacle.index();
        let o = goal.object.index() as u32;
        let mut own = vec![[0u32; 2]; R];
        for e in &self.object_entries {
            if e[0] == o && e[1] as usize == s {
                own[e[2] as usize] = [e[3], e[4]];
            }
        }
        let w = self.backoff_weight;
        let rate = |[h, t]: [u32; 2], [oh, ot]: [u32; 2]| {
            let pair = (h as f32 + 1.0) / (t as f32 + 2.0);
            if ot as f32 + w > 0.0 {
                (oh as f32 + w * pair) / (ot as f32 + w)
            } else {
                pair
            }
        };
        let pairs = &self.receptacle_pairs[s * R..(s + 1) * R];
        let near = (0..R).map(|c| rate(pairs[c], own[c])).collect();
        let sum = |v: &[[u32; 2]]| v.iter().fold([0, 0], |a, x| [a[0] + x[0], a[1] + x[1]]);
        GoalPrior {
            near,
            base: rate(sum(pairs), sum(&own)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_types::ObjectCategory;

    fn prior() -> PoloPrior {
        let mut pairs = vec![[0, 0]; R * R];
        // Start receptacle 2: receptacle 5 had a candidate near 3 of 4 times, receptacle 6 in
        // 0 of 6.
        pairs[2 * R + 5] = [3, 4];
        pairs[2 * R + 6] = [0, 6];
        PoloPrior {
            format_version: POLO_PRIOR_VERSION,
            source: "test".into(),
            radius_m: 3.0,
            backoff_weight: 2.0,
            receptacle_pairs: pairs,
            // Object 7 on start 2: near receptacle 5 in 1 of 2 cases.
            object_entries: vec![[7, 2, 5, 1, 2]],
        }
    }

    /// Hand-computed: the (2, 5) rate is (3 + 1) / (4 + 2) = 2/3; object 7's own 1 of 2 with two
    /// pseudo-counts of 2/3 gives (1 + 4/3) / 4 = 7/12; (2, 6) is 1/8 with no own counts; an
    /// unseen pair is 1/2; the base pools all receptacles: (3 + 1) / (10 + 2) = 1/3 for (2, *),
    /// then (1 + 2/3) / 4 = 5/12 with object 7's counts.
    #[test]
    fn rates_back_off_from_the_object_to_the_receptacle_pair() {
        let p = prior();
        p.validate().unwrap();
        let goal = |o: usize| Goal {
            object: ObjectCategory::new(o).unwrap(),
            start_receptacle: ReceptacleCategory::new(2).unwrap(),
            goal_receptacle: ReceptacleCategory::new(3).unwrap(),
        };
        let g = p.for_goal(&goal(7));
        assert!((g.near[5] - 7.0 / 12.0).abs() < 1e-6, "{}", g.near[5]);
        assert!((g.near[6] - 1.0 / 8.0).abs() < 1e-6);
        assert!((g.near[0] - 0.5).abs() < 1e-6);
        assert!((g.base - 5.0 / 12.0).abs() < 1e-6, "{}", g.base);
        let other = p.for_goal(&goal(8));
        assert!((other.near[5] - 2.0 / 3.0).abs() < 1e-6);
        assert!((other.base - 1.0 / 3.0).abs() < 1e-6);
    }

    /// A file with a wrong version, layout or counts is refused, saying what is wrong.
    #[test]
    fn bad_priors_are_refused() {
        let mut p = prior();
        p.format_version = 0;
        assert!(p.validate().unwrap_err().contains("format_version is 0"));
        let mut p = prior();
        p.receptacle_pairs.pop();
        assert!(p.validate().unwrap_err().contains("receptacle_pairs has"));
        let mut p = prior();
        p.object_entries[0][3] = 9;
        assert!(p.validate().unwrap_err().contains("more hits than total"));
    }
}
