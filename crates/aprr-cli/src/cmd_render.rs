//! `aprr render`: a top-down picture of a home and the egocentric views of its first episode.

use crate::cmd_episodes::{load_config, split_episodes};
use crate::png::{save_depth, save_rgb};
use anyhow::{Context, Result, bail};
use aprr_sim::{Env, HomeLibrary, TopDown, parse_resolution};
use aprr_types::{RgbImage, Split};
use clap::Parser;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `aprr render`.
#[derive(Parser)]
pub struct Args {
    /// Split.
    #[arg(long, value_enum, default_value = "val")]
    split: Split,
    /// Home index in the split.
    #[arg(long, default_value_t = 0)]
    home: u32,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Egocentric resolution, HEIGHTxWIDTH.
    #[arg(long, default_value = "640x480")]
    resolution: String,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let split = a.split;
    let (h, w) = parse_resolution(&a.resolution)?;
    let config = load_config(&a.config)?;
    let library = Arc::new(HomeLibrary::new(config.clone()));
    let home = library.get(split, a.home)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    // The home's first episode: of the fixed val set, or of the train stream in this home.
    let episodes = split_episodes(&library, split, 0, 0)?;
    let episode = match split {
        Split::Val => episodes.into_iter().find(|e| e.home == home.index),
        Split::Train => {
            let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
            aprr_sim::sample_episode(&home, aprr_types::EpisodeId(0), &config, &mut rng)
        }
    };
    let Some(episode) = episode else {
        bail!("home {} of {split} has no episode", a.home)
    };
    let mut top = TopDown::new(&home, 20.0);
    let geometry = aprr_sim::EpisodeGeometry::for_episode(&home, &episode)?;
    for v in &geometry.viewpoints {
        top.dot(v.viewpoint.position, 1, [0, 170, 0]);
    }
    for &o in &geometry.candidates {
        top.fill_rect(home.objects[o].footprint.grown(0.08), [230, 0, 200]);
    }
    top.pose(episode.start, [220, 30, 30]);
    save_rgb(&a.out.join("topdown.png"), &top.image)?;
    let mut cfg = config;
    (cfg.camera.height, cfg.camera.width) = (h, w);
    let mut env = Env::with_config(library, cfg);
    let obs = env.reset(&episode)?.clone();
    save_rgb(&a.out.join("rgb.png"), &obs.rgb)?;
    save_depth(&a.out.join("depth.png"), &obs.depth)?;
    let gt = env.ground_truth().context("ground truth after reset")?;
    save_rgb(&a.out.join("instance.png"), &instance_colors(gt.instances))?;
    println!(
        "home {} of {split}: episode {} '{}', start ({:.2}, {:.2}); wrote topdown.png, rgb.png, depth.png (16-bit mm), instance.png to {}",
        a.home,
        episode.id,
        episode.goal,
        episode.start.x,
        episode.start.y,
        a.out.display()
    );
    Ok(())
}

/// A distinct colour per instance id.
fn instance_colors(img: &aprr_sim::InstanceImage) -> RgbImage {
    let mut out = RgbImage::new(img.height, img.width);
    for (i, id) in img.data.iter().enumerate() {
        let h = id.0.wrapping_mul(2_654_435_761);
        let c = if id.0 == 0 {
            [0, 0, 0]
        } else {
            [(h >> 24) as u8, (h >> 16) as u8, (h >> 8) as u8]
        };
        out.data[3 * i..3 * i + 3].copy_from_slice(&c);
    }
    out
}
