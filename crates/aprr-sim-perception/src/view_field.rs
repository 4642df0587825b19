//! Seeded random fields over the viewpoint: the simulated detector's errors that belong to an
//! instance and to the direction it is seen from, not to a frame (issue 16). A field is a
//! standard normal value at each point of a lattice over (azimuth of the camera around the
//! instance, distance), drawn by hashing (key, lattice point), and interpolated smoothly between
//! lattice points with the weights renormalised so that the value stays N(0, 1) everywhere. Two
//! views from nearby poses therefore get nearly the same value, views from opposite sides
//! independent ones, and the same view always the same value (nothing is drawn from a stream).

use aprr_sim::splitmix64;
use glam::Vec2;

/// Where an instance is seen from: the azimuth of the camera around the instance's centre (rad,
/// world frame) and the horizontal distance (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Azimuth of the camera seen from the instance (rad).
    pub azimuth: f32,
    /// Horizontal distance from the instance to the camera (m).
    pub distance: f32,
}

impl View {
    /// The view of an instance at `center` from a camera at `camera` (both in the floor plane).
    pub fn of(center: Vec2, camera: Vec2) -> Self {
        let d = camera - center;
        Self {
            azimuth: d.y.atan2(d.x),
            distance: d.length(),
        }
    }
}

/// The lattice of a field: `azimuth_bins` around the instance, one row per `distance_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// Lattice points around the instance (8: one per 45 deg).
    pub azimuth_bins: u32,
    /// Distance between lattice rows (m).
    pub distance_m: f32,
}

/// A standard normal value for `(key, i, j)` (Box-Muller on the two halves of a hash).
pub fn hashed_normal(key: u64, i: u32, j: u32) -> f32 {
    let h = splitmix64(key ^ splitmix64(((i as u64) << 32) | j as u64));
    let u1 = ((h >> 32) as f64 + 0.5) / 4_294_967_296.0;
    let u2 = (h & 0xffff_ffff) as f64 / 4_294_967_296.0;
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

/// A uniform value in [0, 1) for `key`.
pub fn hashed_uniform(key: u64) -> f32 {
    (splitmix64(key) >> 40) as f32 / (1u64 << 24) as f32
}

fn smoothstep(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

/// The field `key` at `view`: N(0, 1) at every view, smooth in the view.
pub fn field(key: u64, lattice: Lattice, view: View) -> f32 {
    let n = lattice.azimuth_bins.max(1);
    let a = view.azimuth.rem_euclid(std::f32::consts::TAU) / std::f32::consts::TAU * n as f32;
    let b = (view.distance / lattice.distance_m).max(0.0);
    let (i0, j0) = (a.floor() as u32 % n, b.floor() as u32);
    let (wa, wb) = (smoothstep(a.fract()), smoothstep(b.fract()));
    let corners = [
        (i0, j0, (1.0 - wa) * (1.0 - wb)),
        ((i0 + 1) % n, j0, wa * (1.0 - wb)),
        (i0, j0 + 1, (1.0 - wa) * wb),
        ((i0 + 1) % n, j0 + 1, wa * wb),
    ];
    let (mut sum, mut norm) = (0.0f32, 0.0f32);
    for (i, j, w) in corners {
        sum += w * hashed_normal(key, i, j);
        norm += w * w;
    }
    sum / norm.sqrt()
}

/// The standard normal distribution function (Abramowitz and Stegun 7.1.26, error < 1.5e-7).
pub fn normal_cdf(x: f32) -> f32 {
    let z = (x as f64 / std::f64::consts::SQRT_2).abs();
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-z * z).exp();
    (0.5 * (1.0 + erf.copysign(x as f64))) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    const LATTICE: Lattice = Lattice {
        azimuth_bins: 8,
        distance_m: 1.5,
    };

    fn view(deg: f32, d: f32) -> View {
        View {
            azimuth: deg.to_radians(),
            distance: d,
        }
    }

    fn correlation(pairs: &[(f32, f32)]) -> f32 {
        let n = pairs.len() as f32;
        let (ma, mb) = pairs
            .iter()
            .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
        let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
        for (a, b) in pairs {
            sab += (a - ma) * (b - mb);
            saa += (a - ma) * (a - ma);
            sbb += (b - mb) * (b - mb);
        }
        sab / (saa * sbb).sqrt()
    }

    #[test]
    fn the_field_is_standard_normal_and_smooth() {
        let values: Vec<f32> = (0..4000u64)
            .map(|k| field(k, LATTICE, view(k as f32 * 7.3, 0.5 + (k % 9) as f32 * 0.4)))
            .collect();
        let mean = values.iter().sum::<f32>() / values.len() as f32;
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / values.len() as f32;
        assert!(
            mean.abs() < 0.06 && (var - 1.0).abs() < 0.08,
            "{mean} {var}"
        );
        let near: Vec<(f32, f32)> = (0..2000u64)
            .map(|k| {
                let (a, d) = (k as f32 * 13.7, 1.0 + (k % 7) as f32 * 0.4);
                (
                    field(k, LATTICE, view(a, d)),
                    field(k, LATTICE, view(a + 10.0, d + 0.2)),
                )
            })
            .collect();
        let far: Vec<(f32, f32)> = (0..2000u64)
            .map(|k| {
                let (a, d) = (k as f32 * 13.7, 1.0 + (k % 7) as f32 * 0.4);
                (
                    field(k, LATTICE, view(a, d)),
                    field(k, LATTICE, view(a + 180.0, d)),
                )
            })
            .collect();
        let (cn, cf) = (correlation(&near), correlation(&far));
        assert!(cn > 0.8 && cf.abs() < 0.1, "near {cn} far {cf}");
        let wrapped = field(3, LATTICE, view(20.0, 1.0)) - field(3, LATTICE, view(380.0, 1.0));
        assert!(wrapped.abs() < 1e-4, "{wrapped}");
    }

    #[test]
    fn normal_cdf_matches_known_values() {
        for (x, p) in [
            (0.0, 0.5),
            (1.0, 0.841_344_7),
            (-1.96, 0.024_997_9),
            (2.5, 0.993_79),
        ] {
            assert!((normal_cdf(x) - p).abs() < 1e-5, "{x}: {}", normal_cdf(x));
        }
    }
}
