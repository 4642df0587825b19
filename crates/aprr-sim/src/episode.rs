//! Episodes: a home, a start pose and a goal; and the per-episode geometry derived from them
//! (candidates, viewpoints, the geodesic field), computed once per episode.

use crate::error::{SimError, SimResult};
use crate::fast_marching::GeodesicField;
use crate::home::{Home, Viewpoint};
use aprr_types::{EpisodeId, Goal, HomeIndex, Pose2, Split};

/// One episode (what an episode file stores).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Episode {
    /// Identifier, unique in its set.
    pub id: EpisodeId,
    /// Split of the home.
    pub split: Split,
    /// Home index in the split.
    pub home: HomeIndex,
    /// Start pose in the home's world frame (m, rad).
    pub start: Pose2,
    /// The instruction.
    pub goal: Goal,
}

/// A viewpoint together with the candidate it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoalViewpoint {
    /// The viewpoint.
    pub viewpoint: Viewpoint,
    /// Index of its candidate in `home.objects`.
    pub object: usize,
}

/// What an episode's goal means in its home: privileged, for metrics and rewards only.
#[derive(Clone, Debug)]
pub struct EpisodeGeometry {
    /// Candidate objects (indices into `home.objects`).
    pub candidates: Vec<usize>,
    /// All viewpoints of all candidates.
    pub viewpoints: Vec<GoalViewpoint>,
    /// Geodesic distance to the nearest viewpoint (m).
    pub field: GeodesicField,
}

impl EpisodeGeometry {
    /// Candidates, viewpoints and the fast-marching field of `goal` in `home`.
    pub fn new(home: &Home, goal: &Goal) -> Self {
        let candidates = home.candidates(goal);
        let viewpoints: Vec<GoalViewpoint> = candidates
            .iter()
            .flat_map(|&o| {
                home.viewpoints[o]
                    .iter()
                    .map(move |&viewpoint| GoalViewpoint {
                        viewpoint,
                        object: o,
                    })
            })
            .collect();
        let sources: Vec<_> = viewpoints.iter().map(|v| v.viewpoint.position).collect();
        let field = GeodesicField::compute(&home.nav, &sources);
        Self {
            candidates,
            viewpoints,
            field,
        }
    }

    /// The geometry of `episode`, checking that it can run: it has candidates and its start is
    /// navigable and connected to a viewpoint.
    pub fn for_episode(home: &Home, episode: &Episode) -> SimResult<Self> {
        let g = Self::for_episode_unchecked_path(home, episode)?;
        let p = glam::Vec2::new(episode.start.x, episode.start.y);
        if !g.field.distance_at(p).is_finite() {
            return Err(SimError::Episode {
                episode: episode.id.0,
                message: "no path from the start to any viewpoint".into(),
            });
        }
        Ok(g)
    }

    /// As [`EpisodeGeometry::for_episode`] without the path check: for hand-built homes that hold
    /// unsolvable episodes on purpose (tests of how agents give up).
    pub fn for_episode_unchecked_path(home: &Home, episode: &Episode) -> SimResult<Self> {
        let bad = |message: String| SimError::Episode {
            episode: episode.id.0,
            message,
        };
        let g = Self::new(home, &episode.goal);
        if g.candidates.is_empty() {
            return Err(bad(format!(
                "home {} has no `{}` with a viewpoint on a `{}`",
                episode.home, episode.goal.object, episode.goal.start_receptacle
            )));
        }
        let p = glam::Vec2::new(episode.start.x, episode.start.y);
        if !home.nav.is_navigable(p) {
            return Err(bad(format!(
                "start ({:.2}, {:.2}) is not navigable",
                p.x, p.y
            )));
        }
        Ok(g)
    }

    /// Euclidean distance (m) to the nearest viewpoint and that viewpoint.
    pub fn nearest_viewpoint(&self, p: glam::Vec2) -> Option<(f32, &GoalViewpoint)> {
        self.viewpoints
            .iter()
            .map(|v| ((v.viewpoint.position - p).length(), v))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }
}
