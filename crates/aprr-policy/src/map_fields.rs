//! Planner distance fields as map inputs (ours, [`NetConfig::map_fields`]): geodesic distances
//! on the agent's own semantic map (fast marching over the obstacle map dilated as the planner
//! does, TASK.md section 5) to the goal region of the target object seen on a start receptacle, to
//! the start receptacles the agent has not yet been close to, and to the frontier: the three
//! kinds of goal Rule* ranks. Each field becomes a heading-up crop channel relative to the
//! agent's own distance, and the agent's three distances become pose inputs. They read only the
//! agent's map, never the simulator.

use crate::net_config::NetConfig;
use aprr_agent::{object_on_start_receptacle, start_receptacles_not_close};
use aprr_map::{
    DilationCache, EgoSamples, GoalSpec, LentMarch, Planner, PlannerConfig, SemanticMap,
};

/// Field channels added to the map input.
pub const FIELD_CHANNELS: usize = 3;
/// Pose inputs added: the agent's distance to each goal.
pub const FIELD_INPUTS: usize = 3;
/// A field difference of this many metres maps to +-1 in the crop channels.
pub const FIELD_SCALE_M: f32 = 1.0;
/// An agent distance of this many metres (or more, or no path) maps to 1 in the pose inputs.
pub const FIELD_RANGE_M: f32 = 5.0;
/// An object cell counts as on a start receptacle within this distance of one, m (Rule*'s).
const ON_RECEPTACLE_M: f32 = 0.3;
/// Frames an object cell must have been seen in to count (Rule*'s: false positives rarely
/// repeat in one place).
const MIN_OBJECT_FRAMES: u8 = 2;
/// The object's goal region, m (home-robot's 0.5).
const OBJECT_RADIUS_M: f32 = 0.5;
/// A start receptacle's goal region, m (Rule*'s 0.8).
const RECEPTACLE_RADIUS_M: f32 = 0.8;

/// The goals of the three fields, in channel order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FieldGoal {
    Object,
    Receptacle,
    Frontier,
}

/// The field planners of one map: a planner per field, each reusing its last field when its
/// inputs did not change (a turn that saw nothing new), the dilations they share (the three
/// dilate the same window at every step), a march borrowed from another planner of the same map
/// ([`MapFields::borrow_march`]) and a goal-cell buffer. Keep one per map
/// (per environment or agent): a planner shared by several maps would see another map's inputs
/// at every call and never reuse a field. The fields are the same either way.
#[derive(Clone, Debug)]
pub struct MapFields {
    planners: [Planner; FIELD_CHANNELS],
    dilation: DilationCache,
    /// Another planner's last march on this map, for the next encoding.
    lent: Option<LentMarch>,
    cells: Vec<usize>,
    /// No cell is blacklisted (Rule*'s blacklist is its own memory, not the map's).
    no_blacklist: Vec<u8>,
}

impl Default for MapFields {
    fn default() -> Self {
        Self {
            planners: std::array::from_fn(|_| {
                Planner::with_field_margin(PlannerConfig::default(), FIELD_SCALE_M)
            }),
            dilation: DilationCache::default(),
            lent: None,
            cells: Vec::new(),
            no_blacklist: Vec::new(),
        }
    }
}

impl MapFields {
    /// Fast-marching solves run by the three planners so far (reused fields not counted).
    pub fn solves(&self) -> u64 {
        self.planners.iter().map(Planner::solves).sum()
    }

    /// Field solves answered by going on with a borrowed march.
    pub fn resumed(&self) -> u64 {
        self.planners.iter().map(Planner::resumed).sum()
    }

    /// Borrows another planner's last march on the same map (APRR's Rule Model's, lent by
    /// [`Planner::lend_march`]) for the next encoding: a field solved from the inputs that march
    /// had goes on from it instead of marching from its goal cells. The fields are the same
    /// either way; give it back with [`MapFields::return_march`].
    pub fn borrow_march(&mut self, march: Option<LentMarch>) {
        self.lent = march;
    }

    /// The borrowed march, to give back to its lender ([`Planner::take_back_march`]).
    pub fn return_march(&mut self) -> Option<LentMarch> {
        self.lent.take()
    }
}

/// Writes the three field channels `[3, M, M]` (object, receptacle, frontier) into `channels`
/// and the agent's three distances into `inputs` (`[3]`, distance / 5 m clipped to 1). Channel
/// value at a point: (agent's distance - the point's) / 1 m clipped to [-1, 1], so the way to the
/// goal reads positive; -1 where the goal is farther than from the agent, unreachable or off the
/// map; all 0 when the map holds no such goal. `samples` are the crop's sample cells (found here
/// unless they are this pose's already, so the map channels' can be passed on); `fields` are
/// `map`'s planners; `buffer` is scratch space.
pub fn encode_fields(
    config: &NetConfig,
    map: &SemanticMap,
    samples: &mut EgoSamples,
    fields: &mut MapFields,
    channels: &mut [f32],
    inputs: &mut [f32],
    buffer: &mut Vec<f32>,
) {
    let plane = config.map_size * config.map_size;
    let crop = crate::obs_batch::ego_crop(config, map);
    samples.find_unless_found(map, crop);
    let goals = [
        FieldGoal::Object,
        FieldGoal::Receptacle,
        FieldGoal::Frontier,
    ];
    for (k, goal) in goals.into_iter().enumerate() {
        let out = &mut channels[k * plane..(k + 1) * plane];
        inputs[k] = fields.field(map, goal, samples, out, buffer);
    }
}

impl MapFields {
    /// One field into `out`; returns the pose input.
    fn field(
        &mut self,
        map: &SemanticMap,
        goal: FieldGoal,
        samples: &EgoSamples,
        out: &mut [f32],
        buffer: &mut Vec<f32>,
    ) -> f32 {
        let radius_m = match goal {
            FieldGoal::Object => {
                let reach = (ON_RECEPTACLE_M / map.geometry().cell).round() as usize;
                object_on_start_receptacle(map, reach, MIN_OBJECT_FRAMES, &mut self.cells);
                OBJECT_RADIUS_M
            }
            FieldGoal::Receptacle => {
                let n = map.geometry().len();
                self.no_blacklist.resize(n, 0);
                start_receptacles_not_close(map, &self.no_blacklist, &mut self.cells);
                RECEPTACLE_RADIUS_M
            }
            FieldGoal::Frontier => {
                map.frontier(&mut self.cells);
                0.0
            }
        };
        if self.cells.is_empty() {
            out.fill(0.0);
            return 1.0;
        }
        let spec = GoalSpec {
            cells: &self.cells,
            radius_m,
        };
        let planner = &mut self.planners[goal as usize];
        let config = planner.config().clone();
        let cache = &mut self.dilation;
        let lent = &mut self.lent;
        let mut plan = planner.plan_with(map, &spec, config.dilation_cells, cache, lent.as_mut());
        if plan.no_path {
            let d = config.replan_dilation_cells;
            plan = planner.plan_with(map, &spec, d, cache, lent.as_mut());
        }
        if plan.no_path {
            out.fill(-1.0);
            return 1.0;
        }
        let here = plan.distance_m;
        let (field, [r0, c0, r1, c1]) = planner.last_field();
        let cols = map.geometry().cols;
        let window_cols = c1 - c0 + 1;
        samples.crop_into(buffer, |cell| {
            let Some(k) = cell else { return -1.0 };
            let (r, c) = (k / cols, k % cols);
            if r < r0 || r > r1 || c < c0 || c > c1 {
                return -1.0;
            }
            let d = field[(r - r0) * window_cols + (c - c0)];
            if d.is_finite() {
                ((here - d) / FIELD_SCALE_M).clamp(-1.0, 1.0)
            } else {
                -1.0
            }
        });
        out.copy_from_slice(buffer);
        (here / FIELD_RANGE_M).min(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_map::{Channel, MapConfig};
    use glam::Vec2;

    /// A map explored over x in [-3, 1.5] m, y in [-3, 3] m, the agent at the origin facing +x:
    /// the nearest frontier lies 1.5 m ahead.
    fn explored_box() -> SemanticMap {
        let mut map = SemanticMap::new(MapConfig::default()).unwrap();
        for i in 0..90 {
            for j in 0..120 {
                let p = Vec2::new(
                    -3.0 + 0.05 * i as f32 + 0.025,
                    -3.0 + 0.05 * j as f32 + 0.025,
                );
                let k = map.cell_index(p).unwrap();
                map.layer_mut(Channel::Explored)[k] = 1;
                map.touch_cell(k);
            }
        }
        map
    }

    /// A 16 x 16 heading-up crop of 25 cm cells with the map fields.
    fn fields_config() -> NetConfig {
        NetConfig {
            map_size: 16,
            map_factor: 5,
            map_egocentric: true,
            map_fields: true,
            ..NetConfig::default()
        }
    }

    /// The three field channels and inputs of `map` through `fields`.
    fn encode_all(
        config: &NetConfig,
        map: &SemanticMap,
        fields: &mut MapFields,
    ) -> (Vec<f32>, [f32; 3]) {
        let plane = config.map_size * config.map_size;
        let (mut channels, mut inputs) = (vec![0.0; 3 * plane], [0.0; 3]);
        encode_fields(
            config,
            map,
            &mut EgoSamples::default(),
            fields,
            &mut channels,
            &mut inputs,
            &mut Vec::new(),
        );
        (channels, inputs)
    }

    #[test]
    fn the_frontier_field_points_the_way_and_unseen_goals_read_zero() {
        let config = fields_config();
        let map = explored_box();
        let plane = 16 * 16;
        let (mut channels, mut inputs) = (vec![9.0; 3 * plane], [9.0; 3]);
        let mut fields = MapFields::default();
        encode_fields(
            &config,
            &map,
            &mut EgoSamples::default(),
            &mut fields,
            &mut channels,
            &mut inputs,
            &mut Vec::new(),
        );
        // No object or receptacle seen: their channels are all 0 and their distance inputs 1.
        assert!(channels[..2 * plane].iter().all(|&v| v == 0.0));
        assert_eq!(inputs[..2], [1.0, 1.0]);
        // The frontier is ~1.5 m ahead.
        assert!((inputs[2] - 1.5 / FIELD_RANGE_M).abs() < 0.03, "{inputs:?}");
        let frontier = &channels[2 * plane..];
        let at = |i: usize, j: usize| frontier[i * 16 + j];
        // The cell ahead of the agent is downhill (positive), the one behind uphill (negative),
        // and the cell 1 m ahead reads about +1.
        assert!(
            at(7, 7) > 0.1 && at(7, 8) > 0.1,
            "{} {}",
            at(7, 7),
            at(7, 8)
        );
        assert!(at(8, 7) < 0.0 && at(8, 8) < 0.0);
        assert!(at(4, 7) > 0.8, "{}", at(4, 7));
        assert!(frontier.iter().all(|v| (-1.0..=1.0).contains(v)));
    }

    #[test]
    fn each_maps_fields_reuse_their_own_last_solve_and_equal_a_fresh_encoding() {
        let config = fields_config();
        let (a, mut b) = (explored_box(), explored_box());
        for i in 0..30 {
            for j in 0..40 {
                let p = Vec2::new(1.5 + 0.05 * i as f32, -1.0 + 0.05 * j as f32);
                let k = b.cell_index(p).unwrap();
                b.layer_mut(Channel::Explored)[k] = 1;
                b.touch_cell(k);
            }
        }
        let encode = |map: &SemanticMap, fields: &mut MapFields| encode_all(&config, map, fields);
        // Two environments' maps stepped in turn, each with its own planners: the second
        // encoding of each map reuses its field (no new solve) and equals a fresh one.
        let (mut fa, mut fb) = (MapFields::default(), MapFields::default());
        let first = [encode(&a, &mut fa), encode(&b, &mut fb)];
        let solves = [fa.solves(), fb.solves()];
        assert!(solves[0] > 0 && solves[1] > 0);
        assert_eq!([fa.dilation.hits(), fb.dilation.hits()], [0, 0]);
        let again = [encode(&a, &mut fa), encode(&b, &mut fb)];
        assert_eq!([fa.solves(), fb.solves()], solves);
        // The same obstacles: each map's dilation comes from its fields' memory.
        assert_eq!([fa.dilation.hits(), fb.dilation.hits()], [1, 1]);
        assert_eq!(first, again);
        assert_eq!(first[1], encode(&b, &mut MapFields::default()));
        assert_ne!(first[0], first[1]);
    }

    #[test]
    fn fields_going_on_with_a_lent_frontier_march_equal_their_own() {
        // A plain planner on the same map plans to the frontier as Rule* explores; the fields
        // borrow its march: the frontier field goes on from it and the encoding is the same.
        let config = fields_config();
        let map = explored_box();
        let mut frontier = Vec::new();
        map.frontier(&mut frontier);
        let mut rule = Planner::new(PlannerConfig::default());
        let spec = GoalSpec {
            cells: &frontier,
            radius_m: 0.0,
        };
        rule.plan(&map, &spec, PlannerConfig::default().dilation_cells);
        let encode = |fields: &mut MapFields| encode_all(&config, &map, fields);
        let mut borrowing = MapFields::default();
        borrowing.borrow_march(rule.lend_march());
        let lent = encode(&mut borrowing);
        assert_eq!((borrowing.resumed(), borrowing.solves()), (1, 0));
        rule.take_back_march(borrowing.return_march().unwrap());
        let mut own = MapFields::default();
        assert_eq!(lent, encode(&mut own));
        assert_eq!((own.resumed(), own.solves()), (0, 1));
    }
}
