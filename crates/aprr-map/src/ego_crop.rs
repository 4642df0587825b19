//! Heading-up crops of the map around the agent ([`SemanticMap::egocentric_crop_into`]): the
//! crop's shape, and the map cells under its sample points at one pose, found once and then
//! read for every channel (a policy input samples seven channels at the same points).

use crate::semantic_map::SemanticMap;
use aprr_grid::GridGeometry;
use aprr_types::Pose2;
use glam::Vec2;

/// The shape of an egocentric map crop ([`SemanticMap::egocentric_crop_into`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EgoCrop {
    /// Output cells per side.
    pub size: usize,
    /// Edge of one output cell (m).
    pub cell_m: f32,
    /// Sample points per output cell and axis.
    pub samples: usize,
}

/// A sample point off the map.
const OUTSIDE: u32 = u32::MAX;

/// The global map cell under every sample point of a crop at one agent pose, in the order the
/// crop sums them: output row, sample row, output column, sample column.
#[derive(Clone, Debug, Default)]
pub struct EgoSamples {
    /// The crop, the map's geometry and the agent pose the cells were found for.
    found_for: Option<(EgoCrop, GridGeometry, Pose2)>,
    /// Cell index per sample point, [`OUTSIDE`] off the map.
    cells: Vec<u32>,
}

impl EgoSamples {
    /// The sample cells of `crop` around `map`'s agent, in a new buffer.
    pub fn of(map: &SemanticMap, crop: EgoCrop) -> Self {
        let mut samples = Self::default();
        samples.find(map, crop);
        samples
    }

    /// Finds the sample cells of `crop` around `map`'s agent (reusing the buffer).
    pub fn find(&mut self, map: &SemanticMap, crop: EgoCrop) {
        let EgoCrop {
            size,
            cell_m,
            samples,
        } = crop;
        self.cells.clear();
        self.cells.reserve(size * size * samples * samples);
        let g = map.geometry();
        let pose = map.pose();
        // Everything in map-cell units from here on.
        let (s, c) = pose.yaw.sin_cos();
        let scale = cell_m / g.cell;
        let (ahead, left) = (Vec2::new(c, s) * scale, Vec2::new(-s, c) * scale);
        let centre = (Vec2::new(pose.x, pose.y) - g.origin) / g.cell;
        let half = size as f32 / 2.0;
        let sub = |k: usize| (k as f32 + 0.5) / samples as f32;
        let (rows, cols) = (g.rows as f32, g.cols as f32);
        for i in 0..size {
            for a in 0..samples {
                let row_start = centre + ahead * (half - i as f32 - sub(a));
                for j in 0..size {
                    for b in 0..samples {
                        let q = row_start + left * (half - j as f32 - sub(b));
                        let inside = q.x >= 0.0 && q.y >= 0.0 && q.x < cols && q.y < rows;
                        self.cells.push(if inside {
                            g.index(q.y as usize, q.x as usize) as u32
                        } else {
                            OUTSIDE
                        });
                    }
                }
            }
        }
        self.found_for = Some((crop, *g, pose));
    }

    /// Whether these are the sample cells of `crop` at `map`'s current agent pose.
    pub fn are_for(&self, map: &SemanticMap, crop: EgoCrop) -> bool {
        self.found_for == Some((crop, *map.geometry(), map.pose()))
    }

    /// Finds the sample cells unless they are those of `crop` at `map`'s agent pose already.
    pub fn find_unless_found(&mut self, map: &SemanticMap, crop: EgoCrop) {
        if !self.are_for(map, crop) {
            self.find(map, crop);
        }
    }

    /// The crop of a 0 / 1 map layer into `out` (points off the map count 0): each output cell is
    /// the fraction of its points set.
    pub fn crop_layer_into(&self, layer: &[u8], out: &mut Vec<f32>) {
        self.crop_into(out, |k| k.map_or(0.0, |k| f32::from(layer[k])));
    }

    /// The crop of any per-cell value into `out` (`size x size`, row 0 farthest ahead):
    /// `value(Some(global cell))` at points on the map, `value(None)` outside it; each output
    /// cell is the mean over its sample points.
    pub fn crop_into(&self, out: &mut Vec<f32>, value: impl Fn(Option<usize>) -> f32) {
        let Some((crop, ..)) = self.found_for else {
            out.clear();
            return;
        };
        let (size, samples) = (crop.size, crop.samples);
        out.clear();
        out.resize(size * size, 0.0);
        let weight = 1.0 / (samples * samples) as f32;
        let mut cells = self.cells.chunks_exact(samples);
        for i in 0..size {
            for _ in 0..samples {
                for (j, points) in (&mut cells).take(size).enumerate() {
                    let mut sum = 0.0;
                    for &k in points {
                        sum += value((k != OUTSIDE).then_some(k as usize));
                    }
                    out[i * size + j] += sum * weight;
                }
            }
        }
    }
}
