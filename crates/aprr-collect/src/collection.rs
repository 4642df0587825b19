//! Runs the exploration agent on `train` episodes and keeps every `every`-th frame with the
//! simulator's instance labels (paper Sec. 3.3: YOLO-World is fine-tuned on frames gathered by
//! frontier-based exploration with Habitat's labels). Episodes run in parallel; frames are
//! numbered in (episode, step) order, so the output does not depend on the thread count.

use crate::error::{CollectError, CollectResult, io_error};
use crate::label::Label;
use crate::label_format::{
    LabelFormat, coco_annotations, coco_categories, write_png, write_text, yolo_data_yaml,
    yolo_seg_lines,
};
use aprr_agent::{AgentKind, RuleAgent, RuleConfig};
use aprr_eval::run_episode_observed;
use aprr_perception::{Category, Detections, Vocabulary};
use aprr_sim::{Env, HomeLibrary, homes_in_split, train_episode};
use aprr_sim_perception::{GtDetector, SimFrame, SimPerception};
use aprr_types::{ObjectCategory, ReceptacleCategory, RgbImage, Split};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What to collect.
#[derive(Clone, Debug)]
pub struct CollectConfig {
    /// The exploration agent (`fbe`, the paper's choice, or `rule`).
    pub agent: AgentKind,
    /// Frames to write.
    pub frames: u32,
    /// Keep every `every`-th frame of an episode.
    pub every: u32,
    /// Instances with fewer visible pixels are not labelled.
    pub min_pixels: u32,
    /// Seed of the train episode stream.
    pub seed: u64,
    /// The last `holdout_homes` train homes go to the `holdout` subset (the detector's own
    /// validation frames; the benchmark's val homes are never used).
    pub holdout_homes: u32,
    /// Label format.
    pub format: LabelFormat,
    /// Output folder.
    pub out: PathBuf,
}

impl CollectConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> CollectResult<()> {
        let bad = |m: String| Err(CollectError::Invalid(m));
        if self.agent == AgentKind::Rl {
            return bad(
                "collect runs a map-based explorer: --agent fbe (the paper's) or rule".into(),
            );
        }
        if self.frames == 0 || self.frames > 1_000_000 {
            return bad(format!("frames is {}, expected 1..=1000000", self.frames));
        }
        if self.every == 0 || self.every > 800 {
            return bad(format!("every is {}, expected 1..=800", self.every));
        }
        if self.min_pixels == 0 || self.min_pixels > 10_000 {
            return bad(format!(
                "min_pixels is {}, expected 1..=10000",
                self.min_pixels
            ));
        }
        let homes = homes_in_split(Split::Train);
        if self.holdout_homes >= homes {
            return bad(format!(
                "holdout_homes is {}, expected 0..={}",
                self.holdout_homes,
                homes - 1
            ));
        }
        Ok(())
    }
}

/// A kept frame.
#[derive(Clone, Debug)]
pub struct CollectedFrame {
    /// Train home index.
    pub home: u32,
    /// Train episode index in the stream.
    pub episode: u64,
    /// Step within the episode.
    pub step: u32,
    /// The colour frame.
    pub rgb: RgbImage,
    /// Labelled instances, in instance-id order.
    pub labels: Vec<Label>,
}

/// A vocabulary of every object and receptacle category (labels name everything visible).
fn everything(goal: aprr_types::Goal) -> Vocabulary {
    Vocabulary {
        goal,
        categories: ObjectCategory::all()
            .map(Category::Object)
            .chain(ReceptacleCategory::all().map(Category::Receptacle))
            .collect(),
    }
}

/// The kept frames of train episode `k`.
pub fn episode_frames(
    library: &Arc<HomeLibrary>,
    config: &CollectConfig,
    k: u64,
) -> CollectResult<Vec<CollectedFrame>> {
    let episode = train_episode(library, config.seed, k)?;
    let mut env = Env::new(library.clone());
    let rule = match config.agent {
        AgentKind::Rule => RuleConfig::default(),
        _ => RuleConfig::fbe(),
    };
    let mut agent = RuleAgent::new(rule).map_err(|e| CollectError::Invalid(e.to_string()))?;
    let vocab = everything(episode.goal);
    let (mut labeller, mut seen) = (GtDetector::new(), Detections::default());
    let mut frames = Vec::new();
    let mut observe = |env: &Env, step: u32| {
        if !step.is_multiple_of(config.every) {
            return Ok(());
        }
        let frame = SimFrame::of(env).expect("observed frames exist");
        labeller
            .detect(&frame, &vocab, &mut seen)
            .map_err(|e| aprr_eval::EvalError::Invalid(e.to_string()))?;
        let labels: Vec<Label> = seen
            .items
            .iter()
            .filter(|d| d.mask.len() >= config.min_pixels as usize)
            .map(Label::of)
            .collect();
        if !labels.is_empty() {
            frames.push(CollectedFrame {
                home: episode.home.0,
                episode: k,
                step,
                rgb: frame.rgb.clone(),
                labels,
            });
        }
        Ok(())
    };
    run_episode_observed(
        &mut env,
        &mut GtDetector::new(),
        &mut agent,
        None,
        &episode,
        0,
        &mut observe,
    )?;
    Ok(frames)
}

/// What a collection wrote (`collection.json`).
#[derive(Clone, Debug, Serialize)]
pub struct CollectSummary {
    /// Frames written.
    pub frames: u32,
    /// Of them in the `holdout` subset.
    pub holdout_frames: u32,
    /// Labelled instances.
    pub instances: u64,
    /// Episodes run.
    pub episodes: u64,
    /// Train homes the frames come from.
    pub homes: Vec<u32>,
    /// The agent.
    pub agent: String,
    /// The format.
    pub format: String,
    /// Every `every`-th frame.
    pub every: u32,
    /// Smallest labelled instance (pixels).
    pub min_pixels: u32,
    /// Episode stream seed.
    pub seed: u64,
    /// Holdout homes (train indices).
    pub holdout_homes: Vec<u32>,
}

/// The writer of one output folder.
struct Writer {
    root: PathBuf,
    format: LabelFormat,
    coco: [(Vec<serde_json::Value>, Vec<serde_json::Value>); 2],
    next_annotation: u64,
}

impl Writer {
    fn new(root: &Path, format: LabelFormat) -> CollectResult<Self> {
        for subset in ["train", "holdout"] {
            let mut dirs = vec![root.join("images").join(subset)];
            match format {
                LabelFormat::YoloSeg => dirs.push(root.join("labels").join(subset)),
                LabelFormat::Coco => dirs.push(root.join("annotations")),
            }
            for d in dirs {
                std::fs::create_dir_all(&d).map_err(io_error(&d))?;
            }
        }
        Ok(Self {
            root: root.to_path_buf(),
            format,
            coco: Default::default(),
            next_annotation: 1,
        })
    }

    fn write(&mut self, index: u32, holdout: bool, f: &CollectedFrame) -> CollectResult<()> {
        let subset = if holdout { "holdout" } else { "train" };
        let name = format!("{index:06}");
        let image = self
            .root
            .join("images")
            .join(subset)
            .join(format!("{name}.png"));
        write_png(&image, &f.rgb)?;
        let (w, h) = (f.rgb.width, f.rgb.height);
        match self.format {
            LabelFormat::YoloSeg => {
                let path = self
                    .root
                    .join("labels")
                    .join(subset)
                    .join(format!("{name}.txt"));
                write_text(&path, &yolo_seg_lines(&f.labels, w, h))?;
            }
            LabelFormat::Coco => {
                let (images, annotations) = &mut self.coco[usize::from(holdout)];
                images.push(serde_json::json!({
                    "id": index, "file_name": format!("{name}.png"), "width": w, "height": h,
                    "home": f.home, "episode": f.episode, "step": f.step,
                }));
                let a = coco_annotations(&f.labels, w, index as u64, self.next_annotation);
                self.next_annotation += a.len() as u64;
                annotations.extend(a);
            }
        }
        Ok(())
    }

    fn finish(&self) -> CollectResult<()> {
        let names = crate::label::class_names().join("\n") + "\n";
        write_text(&self.root.join("classes.txt"), &names)?;
        match self.format {
            LabelFormat::YoloSeg => {
                let root = std::fs::canonicalize(&self.root).map_err(io_error(&self.root))?;
                write_text(&self.root.join("data.yaml"), &yolo_data_yaml(&root))
            }
            LabelFormat::Coco => {
                for (k, subset) in ["train", "holdout"].iter().enumerate() {
                    let (images, annotations) = &self.coco[k];
                    let doc = serde_json::json!({
                        "info": {"description": "aprr collect: frames of the benchmark's train homes"},
                        "images": images,
                        "annotations": annotations,
                        "categories": coco_categories(),
                    });
                    let path = self
                        .root
                        .join("annotations")
                        .join(format!("instances_{subset}.json"));
                    write_text(&path, &doc.to_string())?;
                }
                Ok(())
            }
        }
    }
}

/// Collects `config.frames` frames into `config.out`; `progress(frames_so_far)` after each batch.
pub fn collect(
    library: &Arc<HomeLibrary>,
    config: &CollectConfig,
    progress: &mut dyn FnMut(u32),
) -> CollectResult<CollectSummary> {
    config.validate()?;
    let first_holdout = homes_in_split(Split::Train) - config.holdout_homes;
    let mut writer = Writer::new(&config.out, config.format)?;
    let batch = (rayon::current_num_threads() * 2) as u64;
    let (mut written, mut holdout, mut instances, mut k) = (0u32, 0u32, 0u64, 0u64);
    let mut homes = std::collections::BTreeSet::new();
    while written < config.frames {
        let frames: Vec<Vec<CollectedFrame>> = (k..k + batch)
            .into_par_iter()
            .map(|e| episode_frames(library, config, e))
            .collect::<CollectResult<_>>()?;
        k += batch;
        for f in frames.iter().flatten() {
            if written == config.frames {
                break;
            }
            let is_holdout = f.home >= first_holdout;
            writer.write(written, is_holdout, f)?;
            written += 1;
            holdout += u32::from(is_holdout);
            instances += f.labels.len() as u64;
            homes.insert(f.home);
        }
        progress(written);
    }
    writer.finish()?;
    let summary = CollectSummary {
        frames: written,
        holdout_frames: holdout,
        instances,
        episodes: k,
        homes: homes.into_iter().collect(),
        agent: config.agent.name().into(),
        format: config.format.name().into(),
        every: config.every,
        min_pixels: config.min_pixels,
        seed: config.seed,
        holdout_homes: (first_holdout..homes_in_split(Split::Train)).collect(),
    };
    let text = serde_json::to_string_pretty(&summary).expect("summaries serialise");
    write_text(&config.out.join("collection.json"), &text)?;
    Ok(summary)
}
