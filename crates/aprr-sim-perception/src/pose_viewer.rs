//! Looks at a home from any pose: renders the frame and runs a detector on it, outside an
//! episode (for calibration and tests of the detectors).

use crate::sim_perception::{SimFrame, SimPerception};
use aprr_perception::{Detections, PerceptionResult, Vocabulary};
use aprr_sim::{Camera, CameraConfig, Frame, GroundTruth, Home, Renderer};
use aprr_types::Pose2;

/// A renderer, its frame and the detections of the last look.
#[derive(Debug, Default)]
pub struct PoseViewer {
    renderer: Renderer,
    frame: Frame,
    detections: Detections,
}

impl PoseViewer {
    /// A viewer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Renders `home` from `pose` with `camera` and runs `detector` for `vocabulary` on the frame.
    pub fn look(
        &mut self,
        home: &Home,
        camera: &CameraConfig,
        pose: Pose2,
        detector: &mut dyn SimPerception,
        vocabulary: &Vocabulary,
    ) -> PerceptionResult<&Detections> {
        let camera = Camera::from_agent(camera, pose);
        if detector.reads_rgb() {
            self.renderer.render(&home.scene, &camera, &mut self.frame);
        } else {
            self.renderer
                .render_without_rgb(&home.scene, &camera, &mut self.frame);
        }
        let truth = GroundTruth {
            instances: &self.frame.instances,
            scene: &home.scene,
            candidates: &[],
            camera,
        };
        let frame = SimFrame {
            rgb: &self.frame.rgb,
            depth: &self.frame.depth,
            truth,
        };
        detector.detect(&frame, vocabulary, &mut self.detections)?;
        Ok(&self.detections)
    }
}
