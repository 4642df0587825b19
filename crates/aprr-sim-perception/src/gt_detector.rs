//! The `gt` detector: the simulator's instance masks with confidence 1 (the paper's GT rows).

use crate::sim_perception::{SimFrame, SimPerception};
use aprr_perception::{Category, Detection, Detections, PerceptionResult, Vocabulary, mask_bbox};
use aprr_sim::{GroundTruth, InstanceKind};
use aprr_types::InstanceId;

/// Ground-truth perception.
#[derive(Clone, Debug, Default)]
pub struct GtDetector {
    slots: Vec<u32>,
}

impl GtDetector {
    /// A ground-truth detector.
    pub fn new() -> Self {
        Self::default()
    }
}

/// The category of an instance kind, if it is a detectable thing.
pub(crate) fn category_of(kind: InstanceKind) -> Option<Category> {
    match kind {
        InstanceKind::Object(c) => Some(Category::Object(c)),
        InstanceKind::Receptacle(c) => Some(Category::Receptacle(c)),
        InstanceKind::Floor | InstanceKind::Wall => None,
    }
}

/// Groups the pixels of the instances whose category `wanted` accepts: one detection per visible
/// instance, in instance-id order, with its true category and confidence 1; returns the instance
/// ids in the same order. `slots` is scratch indexed by instance id.
pub(crate) fn instance_masks(
    truth: &GroundTruth<'_>,
    wanted: &dyn Fn(Category) -> bool,
    slots: &mut Vec<u32>,
    out: &mut Detections,
) -> Vec<InstanceId> {
    const UNSEEN: u32 = u32::MAX;
    const IGNORED: u32 = u32::MAX - 1;
    let img = truth.instances;
    out.reset(img.height, img.width);
    slots.clear();
    slots.resize(truth.scene.instances.len(), UNSEEN);
    let mut found: Vec<(InstanceId, Detection)> = Vec::new();
    for (p, id) in img.data.iter().enumerate() {
        let Some(slot) = slots.get_mut(id.0 as usize) else {
            continue;
        };
        if *slot == UNSEEN {
            *slot = match truth.scene.instance(*id).and_then(|i| category_of(i.kind)) {
                Some(c) if wanted(c) => {
                    found.push((
                        *id,
                        Detection {
                            category: c,
                            confidence: 1.0,
                            bbox: [0; 4],
                            mask: Vec::new(),
                        },
                    ));
                    found.len() as u32 - 1
                }
                _ => IGNORED,
            };
        }
        if *slot != IGNORED {
            found[*slot as usize].1.mask.push(p as u32);
        }
    }
    found.sort_by_key(|(id, _)| *id);
    let ids = found.iter().map(|(id, _)| *id).collect();
    out.items.extend(found.into_iter().map(|(_, mut d)| {
        d.bbox = mask_bbox(&d.mask, img.width).unwrap_or([0; 4]);
        d
    }));
    ids
}

impl SimPerception for GtDetector {
    fn detect(
        &mut self,
        frame: &SimFrame<'_>,
        vocabulary: &Vocabulary,
        out: &mut Detections,
    ) -> PerceptionResult<()> {
        instance_masks(
            &frame.truth,
            &|c| vocabulary.contains(c),
            &mut self.slots,
            out,
        );
        Ok(())
    }

    fn fork(&self) -> Option<Box<dyn SimPerception>> {
        Some(Box::new(self.clone()))
    }

    fn reads_rgb(&self) -> bool {
        false
    }
}
