//! Times stepping a batch from Rust as the Python package's `Batch.step`
//! does (`python/src/lib.rs`): the bench's batch of prototype variants
//! (`braidworm::gpu::bench::bench_model`) in a `Simulation` on the CPU,
//! `frames` frames per timed run, after one warm-up frame. Prints one JSON
//! line: variants, frames, the wall time of each run (s). The Python side
//! of the comparison is `python/bench/step_overhead.py`.
//!
//! `cargo run --release --example step_batch -- VARIANTS FRAMES REPEATS`

use braidworm::gpu::bench::bench_model;
use braidworm::sim::Device;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, default: u64| -> Result<u64, Box<dyn std::error::Error>> {
        Ok(match std::env::args().nth(i) {
            Some(a) => a.parse()?,
            None => default,
        })
    };
    let (variants, frames, repeats) = (arg(1, 64)?, arg(2, 2)?, arg(3, 3)?);
    let (model, h, substeps, _) = bench_model(variants as usize)?;
    let mut sim = Device::cpu().simulation(model, h, substeps)?;
    sim.try_step_frames(1)?;
    let mut walls = Vec::new();
    for _ in 0..repeats {
        let start = Instant::now();
        sim.try_step_frames(frames)?;
        walls.push(start.elapsed().as_secs_f64());
    }
    println!(
        "{{\"variants\": {variants}, \"frames\": {frames}, \"walls_s\": {walls:?}, \"time_s\": {}}}",
        sim.time()
    );
    Ok(())
}
