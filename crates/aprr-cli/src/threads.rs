//! Worker-thread counts from the command line: at least one, at most the machine's cores.

use anyhow::Result;

/// `requested` threads, capped at the machine's cores with a notice (more only adds contention).
pub fn capped(requested: usize) -> Result<usize> {
    anyhow::ensure!(requested >= 1, "--threads must be at least 1");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if requested > cores {
        eprintln!(
            "notice: --threads {requested} is more than the {cores} cores here; using {cores}"
        );
        return Ok(cores);
    }
    Ok(requested)
}
