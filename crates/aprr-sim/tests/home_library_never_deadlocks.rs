//! Two callers asking one `HomeLibrary` for the same homes at once, from rayon tasks, both finish.
//!
//! `aprr reproduce` once hung at its start: two rows drew the val episodes from one library at the
//! same time, and a worker generating a home inside the library's once-cell, while waiting for a
//! parallel loop of that generation, stole the other row's task for the same home and blocked on
//! the cell it was filling. Home generation must not wait on rayon work.

use aprr_sim::{HomeLibrary, SimConfig};
use aprr_types::Split;
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::mpsc;
use std::time::Duration;

/// Homes asked for by each caller (the val split's first ones).
const HOMES: u32 = 4;
/// Far above the few seconds the homes take to generate.
const LIMIT: Duration = Duration::from_secs(300);

#[test]
fn two_callers_drawing_the_same_homes_at_once_both_finish() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let pool = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool of 2 threads"),
    );
    let (done, finished) = mpsc::channel();
    for caller in 0..2 {
        let (library, pool, done) = (library.clone(), pool.clone(), done.clone());
        std::thread::spawn(move || {
            let seeds: Vec<u64> = pool.install(|| {
                (0..HOMES)
                    .into_par_iter()
                    .map(|k| library.get(Split::Val, k).expect("a val home").seed)
                    .collect()
            });
            done.send((caller, seeds)).expect("the test still listens");
        });
    }
    let first = finished.recv_timeout(LIMIT).expect("the first caller hung");
    let second = finished
        .recv_timeout(LIMIT)
        .expect("the second caller hung");
    assert_eq!(first.1, second.1, "both callers got the same homes");
}
