//! Sizes of the actor-critic network (TASK.md section 6: every size is a config value; the defaults
//! train on 2 CPU cores, unlike the paper's ResNet18 + 2x512 LSTM).

use crate::map_fields::{FIELD_CHANNELS, FIELD_INPUTS};
use crate::target_range::RANGE_INPUTS;
use serde::{Deserialize, Serialize};

/// The network's sizes. Defaults are sized for training on 2 CPU cores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetConfig {
    /// Height of the egocentric image input (depth + 2 goal masks), pixels after block
    /// down-sampling of the camera frame (160 / 4).
    pub image_height: usize,
    /// Width of the egocentric image input, pixels (120 / 4).
    pub image_width: usize,
    /// Output channels of the three image convolutions (5x5 stride 2, 3x3 stride 2, 3x3 stride 1).
    pub conv_channels: [usize; 3],
    /// Width of the image feature vector.
    pub image_features: usize,
    /// Side of the agent-centred down-sampled map input (cells); 0 disables the map branch
    /// (RL* sees no map, TASK.md section 6).
    pub map_size: usize,
    /// Map cells merged into one input cell (5 cm map cells: 8 gives 40 cm input cells).
    pub map_factor: usize,
    /// Width of the map feature vector (when the map branch is on).
    pub map_features: usize,
    /// Width of the pose feature vector (from GPS / 10 m and the compass's sin, cos).
    pub pose_features: usize,
    /// Width of the goal category embeddings (target object, start receptacle).
    pub goal_embedding: usize,
    /// Width of the previous-action embedding.
    pub action_embedding: usize,
    /// LSTM hidden (and cell) state width.
    pub hidden: usize,
    /// Depth (m) mapped to 1.0 in the depth channel; farther returns are clipped.
    pub max_depth_m: f32,
    /// Add the last step's egomotion to the pose input: the displacement since the previous
    /// observation in the agent's frame (forward, left) / 0.25 m, from the same GPS and compass,
    /// so a rejected move (0, 0 after MOVE_FORWARD) is visible (ours; off = the 4 pose inputs).
    pub egomotion: bool,
    /// Crop the map input in the agent's frame, heading up (row 0 ahead, column 0 to the left),
    /// each input cell the average of 3 x 3 points of its `map_factor` x `map_factor` map cells
    /// (ours; off = the world-aligned crop, each input cell the mean of all its map cells).
    pub map_egocentric: bool,
    /// Add planner distance fields on the agent's own map (ours; needs the heading-up map):
    /// three more map channels, the fast-marching distance to the target object seen on a start
    /// receptacle, to the start receptacles not yet been close to and to the frontier, each
    /// relative to the agent's own distance, and three more pose inputs, the agent's distance to
    /// each / 5 m (see `map_fields.rs`).
    pub map_fields: bool,
    /// Width of the hidden layer of a separate STOP classifier (ours; 0 = none, the actor's STOP
    /// probability decides): a two-layer MLP on the detached trunk features, LSTM state, pose
    /// inputs and target-mask statistics, trained on the simulator's success check
    /// (`stop_head.rs`).
    pub stop_head: usize,
    /// Add the detector's view of the target to the pose input (the last-mile policy, paper
    /// Sec. 3.5): the best target-object confidence in this frame, the square root of the
    /// target masks' share of the frame, and that detection's box centre (x, y in [-1, 1]) and
    /// size (width, height as shares of the frame); all 0 when the target is not detected.
    pub detection_inputs: bool,
    /// Add where the target is, in metres, to the pose input (ours, for the last mile; see
    /// `target_range.rs`): the floor-plane range and bearing of the best target detection of
    /// this frame (from the depth under its mask) and of the nearest target-object cell of the
    /// agent's map, each with a present flag.
    pub range_inputs: bool,
}

impl Default for NetConfig {
    fn default() -> Self {
        Self {
            image_height: 40,
            image_width: 30,
            conv_channels: [8, 16, 16],
            image_features: 128,
            map_size: 0,
            map_factor: 8,
            map_features: 64,
            pose_features: 32,
            goal_embedding: 16,
            action_embedding: 8,
            hidden: 128,
            max_depth_m: 5.0,
            egomotion: false,
            map_egocentric: false,
            map_fields: false,
            stop_head: 0,
            detection_inputs: false,
            range_inputs: false,
        }
    }
}

/// Channels of the image input: depth, target-object mask, start-receptacle mask.
pub const IMAGE_CHANNELS: usize = 3;
/// Channels of the map input: obstacle, explored, target object, start receptacle (then, with
/// [`NetConfig::map_fields`], the three distance fields).
pub const MAP_CHANNELS: usize = 4;
/// Pose features: GPS forward / 10 m, GPS left / 10 m, sin and cos of the compass (then, with
/// [`NetConfig::egomotion`], the last step's forward and left displacement / 0.25 m).
pub const POSE_INPUTS: usize = 4;
/// Extra pose features with [`NetConfig::egomotion`].
pub const EGOMOTION_INPUTS: usize = 2;
/// Extra pose features with [`NetConfig::detection_inputs`].
pub const DETECTION_INPUTS: usize = 6;
/// Previous-action ids: the four actions and "none" at the episode start.
pub const ACTION_IDS: usize = 5;
/// The policy's actions ([`aprr_types::Action::ALL`]).
pub const ACTIONS: usize = 4;

impl NetConfig {
    /// Values of one image input, `[3, H, W]`.
    pub fn image_len(&self) -> usize {
        IMAGE_CHANNELS * self.image_height * self.image_width
    }

    /// Values of one pose input: 4, plus 2 with egomotion, plus 6 with the detection inputs,
    /// plus 6 with the range inputs, plus 3 with the map fields.
    pub fn pose_len(&self) -> usize {
        self.range_offset()
            + if self.range_inputs { RANGE_INPUTS } else { 0 }
            + if self.map_fields { FIELD_INPUTS } else { 0 }
    }

    /// Where the range inputs start in the pose input (after the detection inputs).
    pub fn range_offset(&self) -> usize {
        self.detection_offset()
            + if self.detection_inputs {
                DETECTION_INPUTS
            } else {
                0
            }
    }

    /// Where the detection inputs start in the pose input (after the pose and egomotion).
    pub fn detection_offset(&self) -> usize {
        POSE_INPUTS + if self.egomotion { EGOMOTION_INPUTS } else { 0 }
    }

    /// Channels of the map input: 4, or 7 with the map fields.
    pub fn map_channels(&self) -> usize {
        MAP_CHANNELS + if self.map_fields { FIELD_CHANNELS } else { 0 }
    }

    /// Values of one map input, `[C, M, M]` with C = [`map_channels`](Self::map_channels) (0
    /// when the map branch is off).
    pub fn map_len(&self) -> usize {
        self.map_channels() * self.map_size * self.map_size
    }

    /// Whether `other` has the same trunk, actor and critic (it may differ in the STOP head).
    pub fn same_trunk(&self, other: &NetConfig) -> bool {
        let without_head = |c: &NetConfig| NetConfig {
            stop_head: 0,
            ..c.clone()
        };
        without_head(self) == without_head(other)
    }

    /// Checks the sizes, naming the first bad field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("image_height", self.image_height),
            ("image_width", self.image_width),
            ("image_features", self.image_features),
            ("pose_features", self.pose_features),
            ("goal_embedding", self.goal_embedding),
            ("action_embedding", self.action_embedding),
            ("hidden", self.hidden),
            ("map_factor", self.map_factor),
        ];
        for (name, v) in positive {
            if v == 0 || v > 4096 {
                return Err(format!("net.{name} is {v}, expected a size in 1..=4096"));
            }
        }
        if self.conv_channels.contains(&0) {
            return Err("net.conv_channels has a 0, expected positive channel counts".into());
        }
        let (h, w) = conv_output(self.image_height, self.image_width);
        if h == 0 || w == 0 {
            return Err(format!(
                "net.image_height x image_width = {}x{} is too small for the convolutions, expected at least 17x17",
                self.image_height, self.image_width
            ));
        }
        if self.map_size > 0 && self.map_size < 8 {
            return Err(format!(
                "net.map_size = {} is too small, expected 0 (off) or at least 8",
                self.map_size
            ));
        }
        if self.map_fields && (self.map_size == 0 || !self.map_egocentric) {
            return Err(format!(
                "net.map_fields is on with map_size = {} and map_egocentric = {}, expected a map \
                 (map_size >= 8) in the agent's frame (map_egocentric = true)",
                self.map_size, self.map_egocentric
            ));
        }
        if !(self.max_depth_m.is_finite() && self.max_depth_m > 0.0 && self.max_depth_m <= 100.0) {
            return Err(format!(
                "net.max_depth_m is {}, expected a finite number in (0, 100]",
                self.max_depth_m
            ));
        }
        Ok(())
    }
}

/// Spatial size after the three image convolutions (5x5/2, 3x3/2, 3x3/1, no padding).
pub fn conv_output(h: usize, w: usize) -> (usize, usize) {
    let step = |x: usize, k: usize, s: usize| if x < k { 0 } else { (x - k) / s + 1 };
    let f = |x| step(step(step(x, 5, 2), 3, 2), 3, 1);
    (f(h), f(w))
}

/// Spatial size after the two map convolutions (3x3/2, 3x3/2, no padding).
pub fn map_conv_output(m: usize) -> usize {
    let step = |x: usize| if x < 3 { 0 } else { (x - 3) / 2 + 1 };
    step(step(m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_sizes_are_valid() {
        let c = NetConfig::default();
        c.validate().unwrap();
        assert_eq!(conv_output(40, 30), (6, 4));
        assert_eq!(c.image_len(), 3600);
        assert_eq!(map_conv_output(32), 7);
        let fields = NetConfig {
            map_size: 32,
            map_egocentric: true,
            egomotion: true,
            map_fields: true,
            ..NetConfig::default()
        };
        fields.validate().unwrap();
        assert_eq!((fields.map_len(), fields.pose_len()), (7 * 32 * 32, 9));
    }

    #[test]
    fn bad_sizes_name_the_field() {
        let c = NetConfig {
            hidden: 0,
            ..NetConfig::default()
        };
        assert!(c.validate().unwrap_err().contains("net.hidden"));
        let c = NetConfig {
            image_height: 8,
            ..NetConfig::default()
        };
        assert!(c.validate().unwrap_err().contains("image_height"));
        let c = NetConfig {
            map_size: 32,
            map_fields: true,
            ..NetConfig::default()
        };
        assert!(c.validate().unwrap_err().contains("map_egocentric"));
    }
}
