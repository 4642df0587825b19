//! Perception in the simulator: a frame, its ground truth and the goal vocabulary in, detections
//! out. Ground truth reaches a detector only here.

use aprr_perception::{Detections, Detector, DetectorInput, PerceptionResult, Vocabulary};
use aprr_sim::{Env, GroundTruth};
use aprr_types::{DepthImage, RgbImage};

/// A frame in the simulator: what the robot senses and the frame's ground truth (privileged).
#[derive(Clone, Copy, Debug)]
pub struct SimFrame<'a> {
    /// Colour, `[H, W, 3]`.
    pub rgb: &'a RgbImage,
    /// Depth, `[H, W]` metres.
    pub depth: &'a DepthImage,
    /// Ground truth of this frame.
    pub truth: GroundTruth<'a>,
}

impl<'a> SimFrame<'a> {
    /// The current frame of `env`, or `None` before its first reset.
    pub fn of(env: &'a Env) -> Option<Self> {
        let obs = env.observation()?;
        Some(Self {
            rgb: &obs.rgb,
            depth: &obs.depth,
            truth: env.ground_truth()?,
        })
    }

    /// What an image detector sees of the frame.
    pub fn input(&self) -> DetectorInput<'a> {
        DetectorInput {
            rgb: self.rgb,
            depth: self.depth,
        }
    }
}

/// A detector run in the simulator.
pub trait SimPerception: Send {
    /// Detects the vocabulary's categories in `frame`, replacing the contents of `out`.
    fn detect(
        &mut self,
        frame: &SimFrame<'_>,
        vocabulary: &Vocabulary,
        out: &mut Detections,
    ) -> PerceptionResult<()>;

    /// Starts a new episode; seeded detectors restart their random stream from `seed`.
    fn reset(&mut self, seed: u64) {
        let _ = seed;
    }

    /// A copy in the same state (random stream included), which goes on independently: to branch
    /// an episode. `None` when this detector cannot be copied (an image model).
    fn fork(&self) -> Option<Box<dyn SimPerception>> {
        None
    }

    /// Whether `detect` reads the frame's colour (an image model does; the `gt` and simulated
    /// detectors read only the instance ids and depth, so their simulator may skip shading:
    /// `Env::set_rgb`).
    fn reads_rgb(&self) -> bool {
        true
    }
}

/// An image detector (an ONNX model, say) in the simulator: it sees the frame, never the truth.
pub struct ImageDetector(pub Box<dyn Detector>);

impl SimPerception for ImageDetector {
    fn detect(
        &mut self,
        frame: &SimFrame<'_>,
        vocabulary: &Vocabulary,
        out: &mut Detections,
    ) -> PerceptionResult<()> {
        self.0.detect(&frame.input(), vocabulary, out)
    }

    fn reset(&mut self, seed: u64) {
        self.0.reset(seed);
    }
}
