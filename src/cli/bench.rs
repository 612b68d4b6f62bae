//! `braidworm bench`: throughput of the GPU and CPU backends on
//! prototype-size robots (see `braidworm::gpu::bench`).

use super::UsageError;
use braidworm::gpu::bench::{run_bench, table_header, table_row, BenchCase, BenchConfig};
use braidworm::gpu::kernels::DisplacementPreference;
use braidworm::gpu::{GpuContext, GpuKernels};
use braidworm::output::write_atomic;
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;

/// Time batches of prototype-size robots (about 2000 nodes each) on the GPU
/// and the CPU at the prototype's auto substep, and print the substep,
/// node-substeps per second, simulated robot-seconds per wall-second (the
/// figure at equal accuracy), device bytes per node and the GPU/CPU ratio.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Batch sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,16,64,256")]
    pub variants: Vec<usize>,
    /// Backends, comma-separated: gpu, cpu.
    #[arg(long, value_delimiter = ',', default_value = "gpu,cpu")]
    pub backend: Vec<String>,
    /// Frames (of 0.01 s, at the auto substep) per timed run.
    #[arg(long, default_value_t = 2)]
    pub frames: u32,
    /// Timed runs per case; the median is reported.
    #[arg(long, default_value_t = 3)]
    pub repeats: u32,
    /// CPU worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Also write the figures as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also time closed-loop control: each batch stepped as a run steps it
    /// under the cam, the cam on 2-sector hoops (sensing) and the heading
    /// controller on 2-sector hoops, with each one's wall time against the
    /// cam's.
    #[arg(long)]
    pub control: bool,
    /// Where the GPU frame kernel keeps the substep's displacements,
    /// comma-separated, one GPU row each: auto (workgroup memory on a
    /// hardware adapter where the batch's robots fit, else device memory),
    /// workgroup (workgroup memory where they fit), nodes (device memory).
    #[arg(long, value_delimiter = ',', default_value = "auto")]
    pub displacements: Vec<String>,
}

fn row(c: &BenchCase) {
    outln!("  {}", table_row(c));
}

/// Runs `braidworm bench`.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let mut gpu = false;
    let mut cpu = false;
    for b in &args.backend {
        match b.trim() {
            "gpu" => gpu = true,
            "cpu" => cpu = true,
            other => {
                return Err(UsageError(format!(
                    "--backend {other}: expected a comma-separated list of gpu, cpu"
                ))
                .into())
            }
        }
    }
    if args.variants.is_empty() || args.variants.iter().any(|&v| v == 0 || v > 1 << 20) {
        return Err(UsageError(format!(
            "--variants {:?}: each batch size must be in 1..=1048576",
            args.variants
        ))
        .into());
    }
    let mut displacements = Vec::new();
    for d in &args.displacements {
        let Some(preference) = DisplacementPreference::from_name(d.trim()) else {
            return Err(UsageError(format!(
                "--displacements {d}: expected a comma-separated list of {}",
                DisplacementPreference::ALLOWED
            ))
            .into());
        };
        displacements.push(preference);
    }
    if args.frames == 0 || args.repeats == 0 {
        return Err(UsageError("--frames and --repeats must be at least 1".into()).into());
    }
    let config = BenchConfig {
        variants: args.variants.clone(),
        gpu,
        cpu,
        frames: args.frames,
        repeats: args.repeats,
        warmup_frames: 1,
        threads: args.threads,
        control: args.control,
        displacements,
    };
    let device = if gpu {
        let ctx = GpuContext::new()?;
        let kernels = GpuKernels::new(&ctx)?;
        Some((Arc::new(ctx), Arc::new(kernels)))
    } else {
        None
    };
    let threads = if args.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        args.threads
    };
    outln!(
        "braidworm bench: prototype-size robots, median of {} runs of {} frames",
        args.repeats,
        args.frames
    );
    if let Some((ctx, _)) = &device {
        outln!("  gpu: {}", ctx.describe());
    }
    if cpu {
        outln!("  cpu: reference solver on {threads} threads");
    }
    outln!("  {}", table_header());
    let cases = run_bench(
        &config,
        device.as_ref().map(|(c, k)| (c, k)),
        |variants, choice| outln!("  ({variants} variants: {})", choice.reason),
        row,
    )?;
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "gpu": device.as_ref().map(|(c, _)| c.describe()),
            "cpu_threads": threads,
            "frames": args.frames,
            "repeats": args.repeats,
            "cases": cases,
        });
        write_atomic(path, serde_json::to_string_pretty(&doc)?.as_bytes())?;
        outln!("wrote {}", path.display());
    }
    Ok(())
}
