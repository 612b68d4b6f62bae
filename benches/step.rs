//! `cargo bench`: throughput of the GPU and CPU backends on prototype-size
//! robots (the cases of `braidworm bench`; see `braidworm::gpu::bench`).
//!
//! Plain `harness = false` bench with std::time. Environment:
//! `BRAIDWORM_BENCH_VARIANTS` (default `1,16,64,256`),
//! `BRAIDWORM_BENCH_FRAMES` (default 2), `BRAIDWORM_BENCH_REPEATS` (default 3),
//! `BRAIDWORM_BENCH_CONTROL` (set: also the cost of closed-loop control).
//! Without a GPU adapter only the CPU cases run.

use braidworm::gpu::bench::{run_bench, table_header, table_row, BenchConfig};
use braidworm::gpu::{GpuContext, GpuKernels};
use std::sync::Arc;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    // single-threaded here: keep Mesa's display probe off stderr
    braidworm::gpu::context::quiet_headless_vulkan();
    let variants: Vec<usize> = std::env::var("BRAIDWORM_BENCH_VARIANTS")
        .ok()
        .map(|v| v.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .filter(|v: &Vec<usize>| !v.is_empty())
        .unwrap_or_else(|| vec![1, 16, 64, 256]);
    let gpu = match GpuContext::new().and_then(|ctx| {
        let kernels = GpuKernels::new(&ctx)?;
        Ok((Arc::new(ctx), Arc::new(kernels)))
    }) {
        Ok(pair) => Some(pair),
        Err(e) => {
            eprintln!("no GPU ({e}); CPU cases only");
            None
        }
    };
    let config = BenchConfig {
        variants,
        gpu: gpu.is_some(),
        cpu: true,
        frames: env_or("BRAIDWORM_BENCH_FRAMES", 2),
        repeats: env_or("BRAIDWORM_BENCH_REPEATS", 3),
        warmup_frames: 1,
        threads: 0,
        control: std::env::var_os("BRAIDWORM_BENCH_CONTROL").is_some(),
        // the displacements in workgroup memory where they fit, and in
        // device memory, one GPU row each
        displacements: vec![
            braidworm::gpu::kernels::DisplacementPreference::Workgroup,
            braidworm::gpu::kernels::DisplacementPreference::Nodes,
        ],
    };
    if let Some((ctx, _)) = &gpu {
        println!("gpu: {}", ctx.describe());
    }
    println!("{}", table_header());
    let result = run_bench(
        &config,
        gpu.as_ref().map(|(c, k)| (c, k)),
        |variants, choice| println!("({variants} variants: {})", choice.reason),
        |c| println!("{}", table_row(c)),
    );
    if let Err(e) = result {
        eprintln!("bench failed: {e}");
        std::process::exit(1);
    }
}
