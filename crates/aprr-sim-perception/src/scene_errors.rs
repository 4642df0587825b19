//! The simulated detector's persistent errors in one scene (issue 16): per instance, its centre
//! (for the view it is seen from), the seed of its view-correlated confidence error and its
//! confusability towards its look-alike category; and the background spots, points on textured
//! receptacle surfaces that look like a small object, so that the same spot fires again whenever
//! it is seen again. All are hashes of (detector seed, scene seed, instance), so they are the
//! same in every episode of a home and independent of the order frames arrive in.

use crate::view_field::hashed_uniform;
use aprr_sim::{InstanceKind, Scene, splitmix64};
use aprr_types::InstanceId;
use glam::{Vec2, Vec3};

/// A point on a receptacle's surface that the detector takes for a small object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackgroundSpot {
    /// The receptacle it lies on.
    pub receptacle: InstanceId,
    /// The point (world, m).
    pub point: Vec3,
    /// Its confidence before the view error: exponential with the false positives' scale.
    pub peak: f32,
    /// Seed of its view error.
    pub key: u64,
}

/// What the detector's persistent errors need to know about one scene.
#[derive(Clone, Debug, Default)]
pub struct SceneErrors {
    identity: Option<(u64, usize, usize)>,
    /// Centre of each instance (floor plane), indexed by instance id.
    pub centers: Vec<Vec2>,
    /// The background spots.
    pub spots: Vec<BackgroundSpot>,
}

/// Parameters the persistent errors are drawn with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorSeeds {
    /// The detector's seed.
    pub seed: u64,
    /// Mean background spots per receptacle (Poisson).
    pub spots_per_receptacle: f32,
    /// Scale of the exponential confidence of false positives.
    pub confidence_scale: f32,
}

/// The key of instance `id`'s errors, stream `stream`.
pub fn instance_key(seed: u64, scene: &Scene, id: InstanceId, stream: u64) -> u64 {
    splitmix64(seed ^ splitmix64(scene.seed ^ ((id.0 as u64) << 20) ^ stream))
}

/// Inverts the Poisson distribution function of `mean` at `u` in [0, 1).
fn poisson_quantile(mean: f32, u: f32) -> u32 {
    let (mut k, mut p) = (0u32, (-mean).exp());
    let mut cdf = p;
    while u > cdf && k < 100 {
        k += 1;
        p *= mean / k as f32;
        cdf += p;
    }
    k
}

impl SceneErrors {
    /// Rebuilds the table when `scene` is not the one it was built for.
    pub fn update(&mut self, scene: &Scene, seeds: &ErrorSeeds) {
        let identity = (scene.seed, scene.instances.len(), scene.solids.len());
        if self.identity == Some(identity) {
            return;
        }
        self.identity = Some(identity);
        self.centers = centers(scene);
        self.spots = spots(scene, seeds);
    }
}

fn centers(scene: &Scene) -> Vec<Vec2> {
    let mut lo = vec![Vec2::splat(f32::INFINITY); scene.instances.len()];
    let mut hi = vec![Vec2::splat(f32::NEG_INFINITY); scene.instances.len()];
    for s in &scene.solids {
        let b = s.shape.aabb();
        let i = s.instance.0 as usize;
        lo[i] = lo[i].min(b.min.truncate());
        hi[i] = hi[i].max(b.max.truncate());
    }
    lo.iter()
        .zip(&hi)
        .map(|(a, b)| {
            if a.x.is_finite() {
                (*a + *b) / 2.0
            } else {
                Vec2::ZERO
            }
        })
        .collect()
}

fn spots(scene: &Scene, seeds: &ErrorSeeds) -> Vec<BackgroundSpot> {
    let mut out = Vec::new();
    for (i, inst) in scene.instances.iter().enumerate() {
        if !matches!(inst.kind, InstanceKind::Receptacle(_)) {
            continue;
        }
        let id = InstanceId(i as u32);
        let solids: Vec<_> = scene.solids_of(id).map(|s| s.shape.aabb()).collect();
        if solids.is_empty() {
            continue;
        }
        let key = instance_key(seeds.seed, scene, id, 0x5907);
        let n = poisson_quantile(seeds.spots_per_receptacle, hashed_uniform(key));
        for k in 0..n {
            let h = |j: u64| hashed_uniform(key ^ splitmix64(((k as u64) << 8) | j));
            let b = solids[((h(1) * solids.len() as f32) as usize).min(solids.len() - 1)];
            let size = b.max - b.min;
            // A face by its area (top, or one of the four sides), a point on its middle 70%.
            let faces = [
                size.x * size.y,
                size.y * size.z,
                size.y * size.z,
                size.x * size.z,
                size.x * size.z,
            ];
            let total: f32 = faces.iter().sum();
            let mut pick = h(2) * total;
            let face = faces.iter().position(|&a| {
                pick -= a;
                pick < 0.0
            });
            let (u, v) = (0.15 + 0.7 * h(3), 0.15 + 0.7 * h(4));
            let at = |fx: f32, fy: f32, fz: f32| b.min + size * Vec3::new(fx, fy, fz);
            let point = match face.unwrap_or(0) {
                0 => at(u, v, 1.0),
                1 => at(0.0, u, v),
                2 => at(1.0, u, v),
                3 => at(u, 0.0, v),
                _ => at(u, 1.0, v),
            };
            out.push(BackgroundSpot {
                receptacle: id,
                point,
                peak: -seeds.confidence_scale * (1.0 - h(5)).ln(),
                key: key ^ splitmix64(k as u64 + 1),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poisson_quantile_has_the_right_mean() {
        let n = 20_000;
        let mean = (0..n)
            .map(|k| poisson_quantile(0.7, hashed_uniform(k)) as f32)
            .sum::<f32>()
            / n as f32;
        assert!((mean - 0.7).abs() < 0.03, "{mean}");
        assert_eq!(poisson_quantile(0.0, 0.99), 0);
    }
}
