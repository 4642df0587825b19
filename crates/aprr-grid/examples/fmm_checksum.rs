//! Fast marching on 300 seeded random grids (walls with doors, scattered obstacles, several seeds
//! at random distances, early stops with and without a margin): prints an FNV-1a hash of every
//! output value's bits and the time taken. Two builds that print the same hash march alike bit
//! for bit on these inputs (`cargo run --release -p aprr-grid --example fmm_checksum`). With an
//! argument N the whole set is solved N more times and the fastest pass (solves only) is printed.

use aprr_grid::{FastMarching, GridGeometry, Seed};
use glam::Vec2;

/// xorshift64*: a fixed stream, so every build sees the same grids.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn grid(rng: &mut Rng) -> (GridGeometry, Vec<bool>) {
    let (rows, cols) = (40 + rng.below(300), 40 + rng.below(300));
    let g = GridGeometry {
        origin: Vec2::ZERO,
        cell: 0.05,
        rows,
        cols,
    };
    let mut passable = vec![true; g.len()];
    for _ in 0..rng.below(6) {
        // A wall across the grid with a door.
        let (c, door) = (rng.below(cols), rng.below(rows.saturating_sub(20)));
        for r in 0..rows {
            if r < door || r > door + 16 {
                passable[r * cols + c] = false;
            }
        }
    }
    for _ in 0..rng.below(400) {
        let (r, c, s) = (rng.below(rows), rng.below(cols), 1 + rng.below(8));
        for rr in r..(r + s).min(rows) {
            for cc in c..(c + s).min(cols) {
                passable[rr * cols + cc] = false;
            }
        }
    }
    (g, passable)
}

fn main() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let cases: Vec<_> = (0..300).map(|_| case(&mut rng)).collect();
    let mut fm = FastMarching::new();
    let mut d = Vec::new();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for c in &cases {
        c.solve(&mut fm, &mut d);
        for v in &d {
            for byte in v.to_bits().to_le_bytes() {
                hash = (hash ^ byte as u64).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    println!("hash {hash:016x}");
    let passes: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0);
    let best = (0..passes)
        .map(|_| {
            let t = std::time::Instant::now();
            for c in &cases {
                c.solve(&mut fm, &mut d);
            }
            t.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min);
    if passes > 0 {
        println!("fastest of {passes} passes: {best:.1} ms");
    }
}

/// One solve's inputs.
struct Case {
    g: GridGeometry,
    passable: Vec<bool>,
    seeds: Vec<Seed>,
    kind: usize,
    stop: usize,
    max_distance: f32,
}

fn case(rng: &mut Rng) -> Case {
    let (g, passable) = grid(rng);
    let seeds: Vec<Seed> = (0..1 + rng.below(40))
        .map(|_| Seed {
            cell: rng.below(g.len()),
            distance: (rng.below(100) as f32) * 0.013,
        })
        .collect();
    let stop = rng.below(g.len());
    let kind = rng.below(4);
    let max_distance = 0.5 + rng.below(10) as f32;
    Case {
        g,
        passable,
        seeds,
        kind,
        stop,
        max_distance,
    }
}

impl Case {
    fn solve(&self, fm: &mut FastMarching, d: &mut Vec<f32>) {
        let (g, p, s) = (&self.g, &self.passable, &self.seeds);
        match self.kind {
            0 => fm.solve(g, p, s, f32::INFINITY, d),
            1 => fm.solve(g, p, s, self.max_distance, d),
            2 => fm.solve_until(g, p, s, self.stop, d),
            _ => fm.solve_until_beyond(g, p, s, self.stop, 1.0, d),
        }
    }
}
