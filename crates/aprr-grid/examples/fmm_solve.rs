//! Three fast-marching solves of a free 480 x 480 field from one corner: a fixed workload for
//! instruction counts (`valgrind --tool=callgrind target/release/examples/fmm_solve`). With an
//! argument N it then times N more solves and prints their median (ms), for paired timings.

use aprr_grid::{FastMarching, GridGeometry, Seed};
use glam::Vec2;

fn main() {
    let g = GridGeometry {
        origin: Vec2::ZERO,
        cell: 0.05,
        rows: 480,
        cols: 480,
    };
    let passable = vec![true; g.len()];
    let mut fm = FastMarching::new();
    let mut d = Vec::new();
    let mut total = 0.0f64;
    for k in 0..3 {
        let seed = Seed {
            cell: k * 7,
            distance: 0.0,
        };
        fm.solve(&g, &passable, &[seed], f32::INFINITY, &mut d);
        total += d[g.len() - 1] as f64;
    }
    println!("far corner distance, summed over 3 solves: {total:.3} m");
    let timed: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0);
    if timed > 0 {
        let seed = Seed {
            cell: 0,
            distance: 0.0,
        };
        let mut ms: Vec<f64> = (0..timed)
            .map(|_| {
                let t = std::time::Instant::now();
                fm.solve(&g, &passable, &[seed], f32::INFINITY, &mut d);
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        ms.sort_by(f64::total_cmp);
        println!("median of {timed} solves: {:.3} ms", ms[timed / 2]);
    }
}
