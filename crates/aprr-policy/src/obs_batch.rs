//! A batch of encoded observations in plain vectors (the policy's input, framework-free), and the
//! encoding of one percept into a batch slot.

use crate::map_fields::{FIELD_INPUTS, MapFields, encode_fields};
use crate::net_config::{DETECTION_INPUTS, MAP_CHANNELS, NetConfig};
use crate::target_range::{RANGE_INPUTS, range_inputs};
use aprr_agent::Percept;
use aprr_map::{Channel, EgoCrop, EgoSamples, SemanticMap};
use aprr_perception::{Detections, GoalRole, Vocabulary};
use aprr_types::Action;

/// `n` encoded observations, row-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObsBatch {
    /// Batch size.
    pub n: usize,
    /// `[n, 3, H, W]`: depth / max depth, target-object mask fraction, start-receptacle mask
    /// fraction, each in [0, 1].
    pub image: Vec<f32>,
    /// `[n, C, M, M]` (empty when the map branch is off): obstacle, explored, object, start
    /// receptacle around the agent, fractions of each input cell (C = 4), then with the map
    /// fields the object, receptacle and frontier distance fields in [-1, 1] (C = 7).
    pub map: Vec<f32>,
    /// `[n, 4]`: GPS forward / 10 m, GPS left / 10 m, sin and cos of the compass; then with
    /// egomotion the last step's forward and left displacement / 0.25 m (+2); then with the map
    /// fields the agent's distance to the object, receptacle and frontier goal regions / 5 m
    /// (+3).
    pub pose: Vec<f32>,
    /// `[n]`: target object category index.
    pub object: Vec<i64>,
    /// `[n]`: start receptacle category index.
    pub receptacle: Vec<i64>,
    /// `[n]`: previous action index, 4 at the episode start.
    pub prev_action: Vec<i64>,
}

impl ObsBatch {
    /// A zeroed batch of `n` observations for `config`.
    pub fn zeros(config: &NetConfig, n: usize) -> Self {
        Self {
            n,
            image: vec![0.0; n * config.image_len()],
            map: vec![0.0; n * config.map_len()],
            pose: vec![0.0; n * config.pose_len()],
            object: vec![0; n],
            receptacle: vec![0; n],
            prev_action: vec![4; n],
        }
    }

    /// Copies observation `i` of `other` into slot `j` of this batch.
    pub fn copy_slot(&mut self, j: usize, other: &ObsBatch, i: usize) {
        let (il, ml, pl) = (
            other.image.len() / other.n,
            other.map.len() / other.n.max(1),
            other.pose.len() / other.n.max(1),
        );
        self.image[j * il..(j + 1) * il].copy_from_slice(&other.image[i * il..(i + 1) * il]);
        self.map[j * ml..(j + 1) * ml].copy_from_slice(&other.map[i * ml..(i + 1) * ml]);
        self.pose[j * pl..(j + 1) * pl].copy_from_slice(&other.pose[i * pl..(i + 1) * pl]);
        self.object[j] = other.object[i];
        self.receptacle[j] = other.receptacle[i];
        self.prev_action[j] = other.prev_action[i];
    }

    /// Appends all of `other`.
    pub fn extend(&mut self, other: &ObsBatch) {
        self.n += other.n;
        self.image.extend_from_slice(&other.image);
        self.map.extend_from_slice(&other.map);
        self.pose.extend_from_slice(&other.pose);
        self.object.extend_from_slice(&other.object);
        self.receptacle.extend_from_slice(&other.receptacle);
        self.prev_action.extend_from_slice(&other.prev_action);
    }

    /// An empty batch (n = 0) to [`extend`](Self::extend).
    pub fn empty() -> Self {
        Self::default()
    }
}

/// One observation's slots in a batch, to write into.
pub struct ObsSlot<'a> {
    /// `[3, H, W]`.
    pub image: &'a mut [f32],
    /// `[C, M, M]` (empty when the map branch is off).
    pub map: &'a mut [f32],
    /// `[P]`, P = [`NetConfig::pose_len`].
    pub pose: &'a mut [f32],
    /// Target object, start receptacle, previous action ids.
    pub ids: [&'a mut i64; 3],
}

impl ObsBatch {
    /// Mutable views of the observations, one per slot, for parallel encoding.
    pub fn slots_mut(&mut self, config: &NetConfig) -> Vec<ObsSlot<'_>> {
        let (il, ml) = (config.image_len(), config.map_len());
        let images = self.image.chunks_mut(il);
        let maps: Vec<&mut [f32]> = if ml == 0 {
            (0..self.n).map(|_| Default::default()).collect()
        } else {
            self.map.chunks_mut(ml).collect()
        };
        let poses = self.pose.chunks_mut(config.pose_len());
        let ids = self
            .object
            .iter_mut()
            .zip(self.receptacle.iter_mut())
            .zip(self.prev_action.iter_mut());
        images
            .zip(maps)
            .zip(poses)
            .zip(ids)
            .map(|(((image, map), pose), ((o, r), a))| ObsSlot {
                image,
                map,
                pose,
                ids: [o, r, a],
            })
            .collect()
    }
}

thread_local! {
    /// Valid depth returns per output cell, reused between calls (encoding allocates nothing
    /// once warmed up on a thread).
    static COUNTS: std::cell::RefCell<Vec<u16>> = const { std::cell::RefCell::new(Vec::new()) };
    /// One channel's map crop, reused between calls.
    static CROP: std::cell::RefCell<Vec<f32>> = const { std::cell::RefCell::new(Vec::new()) };
    /// The map cells under the heading-up crop's sample points, found once per step for the map
    /// channels and the field channels alike.
    static SAMPLES: std::cell::RefCell<EgoSamples> = std::cell::RefCell::new(EgoSamples::default());
}

/// What the encoder needs from the agent's previous step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepHistory {
    /// The previous action (`None` at the episode start).
    pub prev_action: Option<Action>,
    /// GPS (m, forward and left of the start) and compass (rad) of the previous observation
    /// (`None` at the episode start).
    pub prev_pose: Option<([f32; 2], f32)>,
}

impl StepHistory {
    /// The history after `action` was taken from the pose of `observation`.
    pub fn after(action: Action, observation: &aprr_types::Observation) -> Self {
        Self {
            prev_action: Some(action),
            prev_pose: Some((observation.gps, observation.compass)),
        }
    }
}

/// Length (m) of a forward step, the unit of the egomotion inputs.
const STEP_M: f32 = 0.25;

/// Encodes `percept` (with the previous step's action and pose, and the agent's map when the
/// map branch is on) into `slot`. The depth is block-averaged over valid returns, the masks are
/// block fractions. `fields` are `map`'s field planners (one per map: [`MapFields`]); they are
/// used only with [`NetConfig::map_fields`].
pub fn encode(
    config: &NetConfig,
    percept: &Percept<'_>,
    vocabulary: &Vocabulary,
    history: StepHistory,
    map: Option<&SemanticMap>,
    fields: &mut MapFields,
    slot: ObsSlot<'_>,
) {
    let obs = percept.observation;
    let (h, w) = (obs.depth.height, obs.depth.width);
    let (oh, ow) = (config.image_height, config.image_width);
    let plane = oh * ow;
    let image = slot.image;
    image.fill(0.0);
    let (depth, masks) = image.split_at_mut(plane);
    let cell = |r: usize, c: usize| (r * oh / h) * ow + c * ow / w;
    COUNTS.with_borrow_mut(|counts| {
        counts.clear();
        counts.resize(plane, 0);
        for r in 0..h {
            for c in 0..w {
                let d = obs.depth.data[r * w + c];
                if d > 0.0 {
                    let k = cell(r, c);
                    depth[k] += (d / config.max_depth_m).min(1.0);
                    counts[k] += 1;
                }
            }
        }
        for (d, &n) in depth.iter_mut().zip(counts.iter()) {
            *d = if n > 0 { *d / n as f32 } else { 1.0 };
        }
    });
    let per_cell = (h as f32 / oh as f32) * (w as f32 / ow as f32);
    for det in &percept.detections.items {
        let channel = match vocabulary.role(det.category) {
            Some(GoalRole::Object) => 0,
            Some(GoalRole::StartReceptacle) => 1,
            _ => continue,
        };
        let m = &mut masks[channel * plane..(channel + 1) * plane];
        for &p in &det.mask {
            let (r, c) = (p as usize / w, p as usize % w);
            if r < h {
                m[cell(r, c)] += 1.0 / per_cell;
            }
        }
    }
    masks.iter_mut().for_each(|v| *v = v.min(1.0));
    let (s, co) = obs.compass.sin_cos();
    slot.pose[..4].copy_from_slice(&[obs.gps[0] / 10.0, obs.gps[1] / 10.0, s, co]);
    if config.egomotion {
        slot.pose[4..6].copy_from_slice(&egomotion(history.prev_pose, obs));
    }
    if config.detection_inputs {
        let at = config.detection_offset();
        slot.pose[at..at + DETECTION_INPUTS]
            .copy_from_slice(&detection_inputs(percept.detections, vocabulary));
    }
    if config.range_inputs {
        let at = config.range_offset();
        slot.pose[at..at + RANGE_INPUTS].copy_from_slice(&range_inputs(
            obs,
            percept.detections,
            vocabulary,
            map,
        ));
    }
    *slot.ids[0] = obs.goal.object.index() as i64;
    *slot.ids[1] = obs.goal.start_receptacle.index() as i64;
    *slot.ids[2] = history.prev_action.map_or(4, |a| a.index() as i64);
    if let Some(map) = map.filter(|_| config.map_size > 0) {
        SAMPLES.with_borrow_mut(|samples| {
            encode_map(config, map, samples, slot.map);
            if config.map_fields {
                let plane = config.map_size * config.map_size;
                let inputs = &mut slot.pose[config.pose_len() - FIELD_INPUTS..];
                CROP.with_borrow_mut(|buffer| {
                    encode_fields(
                        config,
                        map,
                        samples,
                        fields,
                        &mut slot.map[MAP_CHANNELS * plane..],
                        inputs,
                        buffer,
                    )
                });
            }
        });
    }
}

/// The detector's view of the target object: the best confidence, sqrt of the target masks'
/// share of the frame, the best detection's box centre in [-1, 1] and size as shares of the
/// frame; zeros when it is not detected.
pub fn detection_inputs(
    detections: &Detections,
    vocabulary: &Vocabulary,
) -> [f32; DETECTION_INPUTS] {
    let targets = || {
        detections
            .items
            .iter()
            .filter(|d| vocabulary.role(d.category) == Some(GoalRole::Object))
    };
    let Some(best) = targets().max_by(|a, b| a.confidence.total_cmp(&b.confidence)) else {
        return [0.0; DETECTION_INPUTS];
    };
    let (w, h) = (
        detections.width.max(1) as f32,
        detections.height.max(1) as f32,
    );
    let pixels: usize = targets().map(|d| d.mask.len()).sum();
    let share = (pixels as f32 / (w * h)).min(1.0);
    let [x0, y0, x1, y1] = best.bbox.map(|v| v as f32);
    [
        best.confidence,
        share.sqrt(),
        (x0 + x1 + 1.0) / w - 1.0,
        (y0 + y1 + 1.0) / h - 1.0,
        (x1 - x0 + 1.0) / w,
        (y1 - y0 + 1.0) / h,
    ]
}

/// The displacement from the previous pose to `obs`'s, in the previous agent frame (forward,
/// left), in forward steps; zero at the episode start.
fn egomotion(prev: Option<([f32; 2], f32)>, obs: &aprr_types::Observation) -> [f32; 2] {
    let Some((gps, yaw)) = prev else {
        return [0.0, 0.0];
    };
    let (dx, dy) = (obs.gps[0] - gps[0], obs.gps[1] - gps[1]);
    let (s, c) = yaw.sin_cos();
    [(dx * c + dy * s) / STEP_M, (dy * c - dx * s) / STEP_M]
}

/// The map layers of the map input, in order.
const MAP_INPUT_CHANNELS: [Channel; MAP_CHANNELS] = [
    Channel::Obstacle,
    Channel::Explored,
    Channel::Object,
    Channel::StartReceptacle,
];

/// Sample points per input cell and axis of an egocentric map crop.
const EGO_SAMPLES: usize = 3;

/// The heading-up crop of the map input: `map_size` cells of `map_factor` map cells each.
pub(crate) fn ego_crop(config: &NetConfig, map: &SemanticMap) -> EgoCrop {
    EgoCrop {
        size: config.map_size,
        cell_m: config.map_factor as f32 * map.geometry().cell,
        samples: EGO_SAMPLES,
    }
}

/// The agent-centred map crop, `[4, M, M]`: world-aligned and block-averaged by `map_factor`,
/// or heading-up with [`NetConfig::map_egocentric`].
fn encode_map(config: &NetConfig, map: &SemanticMap, samples: &mut EgoSamples, out: &mut [f32]) {
    if config.map_egocentric {
        return encode_egocentric_map(config, map, samples, out);
    }
    let side = config.map_size * config.map_factor;
    let plane = config.map_size * config.map_size;
    let norm = 1.0 / (config.map_factor * config.map_factor) as f32;
    CROP.with_borrow_mut(|crop| {
        for (k, ch) in MAP_INPUT_CHANNELS.into_iter().enumerate() {
            map.local_crop_into(ch, side, crop);
            let o = &mut out[k * plane..(k + 1) * plane];
            o.fill(0.0);
            for r in 0..side {
                for c in 0..side {
                    o[(r / config.map_factor) * config.map_size + c / config.map_factor] +=
                        crop[r * side + c] * norm;
                }
            }
        }
    });
}

/// The heading-up map crop of `map_size` cells of `map_factor` map cells each: `[4, M, M]`
/// (`samples`: the crop's sample cells, found here unless they are this pose's already).
fn encode_egocentric_map(
    config: &NetConfig,
    map: &SemanticMap,
    samples: &mut EgoSamples,
    out: &mut [f32],
) {
    let plane = config.map_size * config.map_size;
    samples.find_unless_found(map, ego_crop(config, map));
    CROP.with_borrow_mut(|buffer| {
        for (k, ch) in MAP_INPUT_CHANNELS.into_iter().enumerate() {
            samples.crop_layer_into(map.layer(ch), buffer);
            out[k * plane..(k + 1) * plane].copy_from_slice(buffer);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_types::{DepthImage, Goal, ObjectCategory, Observation, ReceptacleCategory, RgbImage};

    fn at(gps: [f32; 2], compass: f32) -> Observation {
        Observation {
            rgb: RgbImage::new(2, 2),
            depth: DepthImage::new(2, 2),
            gps,
            compass,
            goal: Goal {
                object: ObjectCategory::from_name("cup").unwrap(),
                start_receptacle: ReceptacleCategory::from_name("table").unwrap(),
                goal_receptacle: ReceptacleCategory::from_name("sink").unwrap(),
            },
            step: 0,
        }
    }

    #[test]
    fn egomotion_is_the_last_step_in_the_agent_frame() {
        let close =
            |a: [f32; 2], b: [f32; 2]| (a[0] - b[0]).abs() < 1e-5 && (a[1] - b[1]).abs() < 1e-5;
        // Nothing before the first step.
        assert_eq!(egomotion(None, &at([3.0, 1.0], 0.4)), [0.0, 0.0]);
        // Facing +y (left of the start) and moving 0.25 m along it: one step forward.
        let half_pi = std::f32::consts::FRAC_PI_2;
        let moved = egomotion(Some(([1.0, 1.0], half_pi)), &at([1.0, 1.25], half_pi));
        assert!(close(moved, [1.0, 0.0]), "{moved:?}");
        // Facing +x and displaced to the left by 0.25 m.
        let sideways = egomotion(Some(([0.0, 0.0], 0.0)), &at([0.0, 0.25], 0.0));
        assert!(close(sideways, [0.0, 1.0]), "{sideways:?}");
        // A rejected move: the same position.
        assert_eq!(
            egomotion(Some(([2.0, 2.0], 1.0)), &at([2.0, 2.0], 1.0)),
            [0.0, 0.0]
        );
    }

    #[test]
    fn egomotion_fills_the_two_extra_pose_inputs_only_when_on() {
        let vocabulary = Vocabulary::for_goal(at([0.0, 0.0], 0.0).goal);
        let obs = at([0.25, 0.0], 0.0);
        let detections = aprr_perception::Detections::default();
        let percept = Percept {
            observation: &obs,
            detections: &detections,
        };
        let history = StepHistory::after(Action::MoveForward, &at([0.0, 0.0], 0.0));
        for (egomotion, len) in [(false, 4), (true, 6)] {
            let config = NetConfig {
                egomotion,
                ..NetConfig::default()
            };
            let mut batch = ObsBatch::zeros(&config, 1);
            let slot = batch.slots_mut(&config).pop().unwrap();
            encode(
                &config,
                &percept,
                &vocabulary,
                history,
                None,
                &mut MapFields::default(),
                slot,
            );
            assert_eq!(batch.pose.len(), len);
            assert_eq!(batch.pose[..4], [0.025, 0.0, 0.0, 1.0]);
            if egomotion {
                assert!((batch.pose[4] - 1.0).abs() < 1e-5 && batch.pose[5].abs() < 1e-5);
            }
            assert_eq!(batch.prev_action, vec![Action::MoveForward.index() as i64]);
        }
    }

    /// Hand-computed: a 10x8 frame, two cup detections (the best at 0.8 with box columns 2-5,
    /// rows 1-2, 8 pixels; another of 4 pixels) and a table detection that does not count.
    #[test]
    fn detection_inputs_describe_the_best_target_detection() {
        let goal = at([0.0, 0.0], 0.0).goal;
        let vocabulary = Vocabulary::for_goal(goal);
        let det = |category, confidence, bbox, n: u32| aprr_perception::Detection {
            category,
            confidence,
            bbox,
            mask: (0..n).collect(),
        };
        let cup = aprr_perception::Category::Object(goal.object);
        let table = aprr_perception::Category::Receptacle(goal.start_receptacle);
        let detections = Detections {
            height: 8,
            width: 10,
            items: vec![
                det(cup, 0.6, [0, 0, 1, 1], 4),
                det(cup, 0.8, [2, 1, 5, 2], 8),
                det(table, 0.99, [0, 0, 9, 7], 80),
            ],
        };
        let v = detection_inputs(&detections, &vocabulary);
        let expected = [0.8, (12.0f32 / 80.0).sqrt(), -0.2, -0.5, 0.4, 0.25];
        for (a, b) in v.iter().zip(expected) {
            assert!((a - b).abs() < 1e-6, "{v:?} vs {expected:?}");
        }
        assert_eq!(
            detection_inputs(&Detections::default(), &vocabulary),
            [0.0; DETECTION_INPUTS]
        );
    }
}
