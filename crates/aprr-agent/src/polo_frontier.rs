//! PoLo's frontier choice (ours, after Wang & Soh 2024): frontier cells grouped into 8-connected
//! clusters; each cluster scored by the prior probability that a candidate lies near it (the
//! most telling receptacle category the map shows within the prior's radius of the cluster, or
//! the prior of any receptacle when it shows none), discounted by its distance:
//! `U = P * exp(-d / distance_scale_m)`; the agent heads for the best cluster.

use crate::polo_prior::{GoalPrior, PoloPrior};
use aprr_grid::GridGeometry;
use aprr_map::SemanticMap;
use glam::Vec2;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// PoLo's parameters (the `[polo]` table of a Rule* / FBE config).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PoloConfig {
    /// Rank frontiers by the prior (the PoLo agent) instead of taking the nearest (false).
    pub enabled: bool,
    /// Distance over which a frontier's score falls by a factor e, metres (ours: 8.0, chosen
    /// among 0.1-100 on 100 train episodes).
    pub distance_scale_m: f32,
    /// Frontier clusters smaller than this are ignored, cells (ours: 4, 20 cm).
    pub min_cluster_cells: usize,
}

impl Default for PoloConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            distance_scale_m: 8.0,
            min_cluster_cells: 4,
        }
    }
}

/// A frontier cluster's score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterScore {
    /// Prior probability of a candidate near it.
    pub probability: f32,
    /// Distance from the agent to its representative cell, metres.
    pub distance_m: f32,
    /// `probability * exp(-distance / scale)`.
    pub utility: f32,
}

/// The score of a frontier `cluster` (cell indices of `g`) for an agent at `agent`: its cell
/// nearest its centroid stands for it; its probability is the highest of the goal's base rate and
/// the rates of the receptacle categories in `cats` (1 + index per cell, 0: none) within
/// `radius_m` of that cell.
pub fn score_cluster(
    cats: &[u8],
    g: &GridGeometry,
    cluster: &[usize],
    agent: Vec2,
    goal: &GoalPrior,
    radius_m: f32,
    distance_scale_m: f32,
) -> ClusterScore {
    let centre = |k: usize| g.center(k / g.cols, k % g.cols);
    let mean = cluster.iter().map(|&k| centre(k)).sum::<Vec2>() / cluster.len().max(1) as f32;
    let rep = cluster
        .iter()
        .map(|&k| centre(k))
        .min_by(|a, b| {
            (*a - mean)
                .length_squared()
                .total_cmp(&(*b - mean).length_squared())
        })
        .unwrap_or(mean);
    let r = (radius_m / g.cell).round() as i64;
    let row = ((rep.y - g.origin.y) / g.cell) as i64;
    let col = ((rep.x - g.origin.x) / g.cell) as i64;
    let mut probability = goal.base;
    for rr in (row - r).max(0)..=(row + r).min(g.rows as i64 - 1) {
        for cc in (col - r).max(0)..=(col + r).min(g.cols as i64 - 1) {
            let v = cats[rr as usize * g.cols + cc as usize];
            if v > 0 && (rr - row).pow(2) + (cc - col).pow(2) <= r * r {
                probability = probability.max(goal.near[v as usize - 1]);
            }
        }
    }
    let distance_m = (rep - agent).length();
    ClusterScore {
        probability,
        distance_m,
        utility: probability * (-distance_m / distance_scale_m).exp(),
    }
}

/// The ranking state of one agent: the prior, the episode goal's rates and scratch space.
#[derive(Clone)]
pub struct PoloRanker {
    config: PoloConfig,
    prior: Arc<PoloPrior>,
    goal: Option<GoalPrior>,
    /// Per cell: 0 not a frontier cell, 1 not yet clustered, 2 clustered.
    label: Vec<u8>,
    stack: Vec<usize>,
    clusters: Vec<Vec<usize>>,
}

impl PoloRanker {
    /// A ranker with `prior`.
    pub fn new(config: PoloConfig, prior: Arc<PoloPrior>) -> Self {
        Self {
            config,
            prior,
            goal: None,
            label: Vec::new(),
            stack: Vec::new(),
            clusters: Vec::new(),
        }
    }

    /// A new episode's goal.
    pub fn reset(&mut self, goal: &aprr_types::Goal) {
        self.goal = Some(self.prior.for_goal(goal));
    }

    /// Groups `cells` (frontier cells of `map`) into 8-connected clusters of at least
    /// `min_cluster_cells`.
    fn cluster(&mut self, map: &SemanticMap, cells: &[usize]) {
        let cols = map.geometry().cols;
        self.label.resize(map.geometry().rows * cols, 0);
        for &k in cells {
            self.label[k] = 1;
        }
        self.clusters.clear();
        for &seed in cells {
            if self.label[seed] != 1 {
                continue;
            }
            self.label[seed] = 2;
            self.stack.push(seed);
            let mut cluster = Vec::new();
            while let Some(k) = self.stack.pop() {
                cluster.push(k);
                let (r, c) = (k / cols, k % cols);
                for dr in -1i64..=1 {
                    for dc in -1i64..=1 {
                        let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                        if rr < 0 || cc < 0 || cc >= cols as i64 {
                            continue;
                        }
                        let n = rr as usize * cols + cc as usize;
                        if n < self.label.len() && self.label[n] == 1 {
                            self.label[n] = 2;
                            self.stack.push(n);
                        }
                    }
                }
            }
            if cluster.len() >= self.config.min_cluster_cells {
                self.clusters.push(cluster);
            }
        }
        for &k in cells {
            self.label[k] = 0;
        }
    }

    /// The score of `cluster` (see [`score_cluster`]).
    fn score(&self, map: &SemanticMap, cluster: &[usize], goal: &GoalPrior) -> ClusterScore {
        let p = map.pose();
        score_cluster(
            map.receptacle_categories(),
            map.geometry(),
            cluster,
            Vec2::new(p.x, p.y),
            goal,
            self.prior.radius_m,
            self.config.distance_scale_m,
        )
    }

    /// Keeps in `cells` (frontier cells) only the best cluster's; leaves them unchanged when no
    /// cluster is large enough or before `reset`.
    pub fn keep_best(&mut self, map: &SemanticMap, cells: &mut Vec<usize>) {
        let Some(goal) = self.goal.take() else {
            return;
        };
        self.cluster(map, cells);
        let best = (0..self.clusters.len())
            .map(|i| (i, self.score(map, &self.clusters[i], &goal).utility))
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
        self.goal = Some(goal);
        if let Some((i, _)) = best {
            cells.clear();
            cells.extend_from_slice(&self.clusters[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 20 x 20 grid of 0.1 m cells: a chair (category 3, rate 0.6) 0.57 m from a far cluster,
    /// nothing near a close one (base rate 0.1). The far cluster (2.42 m away) wins at a distance
    /// scale of 8 m: 0.6 e^-0.30 = 0.44 against 0.1 e^-0.025 = 0.098; at 0.5 m the close one
    /// (0.2 m away) wins: 0.0047 against 0.067.
    #[test]
    fn a_frontier_near_a_telling_receptacle_beats_a_nearer_one() {
        let g = GridGeometry {
            origin: Vec2::ZERO,
            cell: 0.1,
            rows: 20,
            cols: 20,
        };
        let mut cats = vec![0u8; 400];
        cats[g.index(15, 19)] = 4;
        let goal = GoalPrior {
            near: (0..21).map(|c| if c == 3 { 0.6 } else { 0.2 }).collect(),
            base: 0.1,
        };
        let agent = g.center(0, 0);
        let far: Vec<usize> = (0..3).map(|c| g.index(19, 14 + c)).collect();
        let near: Vec<usize> = (0..3).map(|c| g.index(0, 1 + c)).collect();
        let s_far = score_cluster(&cats, &g, &far, agent, &goal, 0.6, 8.0);
        let s_near = score_cluster(&cats, &g, &near, agent, &goal, 0.6, 8.0);
        assert_eq!(s_far.probability, 0.6);
        assert_eq!(s_near.probability, 0.1);
        assert!((s_near.distance_m - 0.2).abs() < 1e-5, "{s_near:?}");
        let expect = 0.6 * (-s_far.distance_m / 8.0).exp();
        assert!((s_far.utility - expect).abs() < 1e-6);
        assert!(s_far.utility > s_near.utility);
        let short = |c: &[usize]| score_cluster(&cats, &g, c, agent, &goal, 0.6, 0.5).utility;
        assert!(short(&near) > short(&far));
        // Out of the radius, the chair does not count.
        assert_eq!(
            score_cluster(&cats, &g, &far, agent, &goal, 0.3, 8.0).probability,
            0.1
        );
    }
}
