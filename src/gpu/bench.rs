//! Throughput of the GPU and CPU backends on prototype-size robots, shared
//! by `braidworm bench` and the `cargo bench` target (benches/step.rs).
//!
//! A case is one backend and one batch size: `variants` copies of the
//! embedded prototype (about 2000 nodes each) whose wave speed and friction
//! differ, so every robot computes its own numbers. Each case runs at the
//! batch's own substep: the prototype's `solver.substep = "auto"`, the
//! accuracy rule's substep for the batch's model (src/substep.rs), so
//! robot-seconds per wall-second is the figure at equal accuracy (it falls
//! when the rule asks for a finer step; node-substeps per second does not).
//! After warm-up frames, `repeats` runs of `frames` frames are timed and
//! the median run is reported. Speed is measured here, never asserted in
//! tests.
//!
//! The cost of closed-loop control ([`BenchConfig::control`], `braidworm
//! bench --control`): the same batches stepped as a run steps them
//! ([`Simulation`]: the wave, the frame samples, and for a sensing robot
//! the sensors measured after every frame, the controllers called before
//! the next and their commands written; docs/control.md), under each of
//! [`CONTROL_CASES`]: the cam (open loop, no sensors), the cam on 2-sector
//! hoops (sensing, the same commands) and the heading controller on
//! 2-sector hoops. Each row's cost is its wall time over the cam's at the
//! same batch size and backend, measured in the same run.

use super::kernels::DisplacementPreference;
use super::{GpuBatch, GpuContext, GpuError, GpuKernels};
use crate::builder::build_batch;
use crate::control::Control;
use crate::cpu;
use crate::model::Model;
use crate::scenario::Scenario;
use crate::sim::Simulation;
use crate::state::State;
use crate::substep::SubstepChoice;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchConfig {
    /// Batch sizes.
    pub variants: Vec<usize>,
    /// Measure the GPU.
    pub gpu: bool,
    /// Measure the CPU.
    pub cpu: bool,
    /// Frames per timed run.
    pub frames: u32,
    /// Timed runs per case (the median is reported).
    pub repeats: u32,
    /// Untimed frames first.
    pub warmup_frames: u32,
    /// CPU worker threads (0 = all cores).
    pub threads: usize,
    /// Also time each of [`CONTROL_CASES`] (the cost of control).
    pub control: bool,
    /// Where the GPU frame kernel keeps the substep's displacements: one
    /// GPU row per entry (src/gpu/kernels.rs `DisplacementStore`).
    pub displacements: Vec<DisplacementPreference>,
}

/// The control bench's cases: a name and the scenario overrides that make
/// it (on top of [`bench_batch`]'s). The first is the baseline.
pub const CONTROL_CASES: [(&str, &[(&str, &str)]); 3] = [
    ("cam", &[]),
    ("cam, 2 sectors", &[("control.sectors", "2")]),
    (
        "heading, 2 sectors",
        &[
            ("control.sectors", "2"),
            ("control.controller", "heading"),
            ("control.goal_heading_deg", "90"),
        ],
    ),
];

impl Default for BenchConfig {
    fn default() -> Self {
        BenchConfig {
            variants: vec![1, 16, 64, 256],
            gpu: true,
            cpu: true,
            frames: 2,
            repeats: 3,
            warmup_frames: 1,
            threads: 0,
            control: false,
            displacements: vec![DisplacementPreference::Auto],
        }
    }
}

/// One measured case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchCase {
    /// `gpu` or `cpu`.
    pub backend: String,
    /// Robots in the batch.
    pub variants: usize,
    /// Nodes in the batch.
    pub nodes: usize,
    /// The substep the case ran at, s (the batch's auto substep).
    pub substep_s: f64,
    /// Substeps per frame.
    pub substeps_per_frame: u32,
    /// Frames per timed run.
    pub frames: u32,
    /// Median wall time of a run, s.
    pub median_wall_s: f64,
    /// Node-substeps per wall second (median run).
    pub node_substeps_per_s: f64,
    /// Simulated robot-seconds per wall second (median run).
    pub robot_seconds_per_wall_s: f64,
    /// Device bytes per node, every buffer included (GPU only).
    pub device_bytes_per_node: Option<f64>,
    /// GPU throughput over CPU throughput at the same batch size, measured
    /// in the same run (GPU rows, when the CPU was measured too).
    pub gpu_over_cpu: Option<f64>,
    /// The control case ([`CONTROL_CASES`]), for the control bench's rows.
    pub control: Option<String>,
    /// The control bench's wall time over its baseline's (the cam) at the
    /// same batch size and backend, minus one.
    pub control_cost: Option<f64>,
    /// GPU rows: where the frame kernel kept the substep's displacements
    /// (`nodes`, or `workgroup (N nodes)`).
    pub displacements: Option<String>,
}

impl BenchCase {
    /// The case of `frames` frames of `batch` on `backend` whose median run
    /// took `wall` s: its throughputs, with no device bytes, GPU ratio or
    /// control fields.
    fn measured(backend: &str, batch: &BenchBatch, frames: u32, wall: f64) -> Self {
        let variants = batch.model.robots.len();
        let nodes = batch.model.node_count();
        let work = nodes as f64 * batch.substeps_per_frame as f64 * frames as f64;
        let simulated = variants as f64 * batch.frame_dt * frames as f64;
        BenchCase {
            backend: backend.to_string(),
            variants,
            nodes,
            substep_s: batch.substep.seconds,
            substeps_per_frame: batch.substeps_per_frame,
            frames,
            median_wall_s: wall,
            node_substeps_per_s: work / wall.max(1e-12),
            robot_seconds_per_wall_s: simulated / wall.max(1e-12),
            device_bytes_per_node: None,
            gpu_over_cpu: None,
            control: None,
            control_cost: None,
            displacements: None,
        }
    }
}

/// The bench's batch and the substep it runs at.
#[derive(Debug, Clone)]
pub struct BenchBatch {
    /// The batch's model.
    pub model: Model,
    /// The substep, its bound and why (`solver.substep = "auto"`: the
    /// accuracy rule's substep for the batch's model, src/substep.rs).
    pub substep: SubstepChoice,
    /// Substeps per frame.
    pub substeps_per_frame: u32,
    /// The frame, s (`substeps_per_frame` substeps).
    pub frame_dt: f64,
}

/// The bench's batch: `variants` prototypes, wave speed 0.10..0.20 m/s and
/// friction 0.6..0.9 spread over the batch, at the prototype's substep
/// (auto: the finest any of them needs).
pub fn bench_batch(variants: usize) -> Result<BenchBatch, crate::Error> {
    bench_batch_with(variants, &[])
}

/// [`bench_batch`] with `extra` scenario overrides on every robot.
pub fn bench_batch_with(
    variants: usize,
    extra: &[(&str, &str)],
) -> Result<BenchBatch, crate::Error> {
    let base = Scenario::prototype();
    let mut specs = Vec::with_capacity(variants);
    for i in 0..variants {
        let f = if variants > 1 {
            i as f64 / (variants - 1) as f64
        } else {
            0.5
        };
        let mut overrides = vec![
            (
                "actuation.wave_speed".to_string(),
                format!("{}", 0.10 + 0.10 * f),
            ),
            ("ground.mu_static".to_string(), format!("{}", 0.7 + 0.2 * f)),
            (
                "ground.mu_kinetic".to_string(),
                format!("{}", 0.6 + 0.1 * f),
            ),
        ];
        overrides.extend(extra.iter().map(|(k, v)| (k.to_string(), v.to_string())));
        let s = Scenario::from_toml_with_overrides(
            crate::scenario::PROTOTYPE_TOML,
            "prototype.toml (bench)",
            &overrides,
        )?;
        specs.push(s.robot_spec()?);
    }
    let model = build_batch(&specs);
    let substep =
        crate::substep::choose(&model, base.solver.frame_dt, base.solver.substep.seconds());
    let substeps_per_frame = (base.solver.frame_dt / substep.seconds).round().max(1.0) as u32;
    let frame_dt = substeps_per_frame as f64 * substep.seconds;
    Ok(BenchBatch {
        model,
        substep,
        substeps_per_frame,
        frame_dt,
    })
}

/// [`bench_batch`] as (model, substep in s, substeps per frame, frame in s).
pub fn bench_model(variants: usize) -> Result<(Model, f64, u32, f64), crate::Error> {
    let b = bench_batch(variants)?;
    Ok((b.model, b.substep.seconds, b.substeps_per_frame, b.frame_dt))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        0.0
    } else {
        v[v.len() / 2]
    }
}

/// Times the GPU on one batch with the displacements where `preference`
/// puts them; returns the median wall time, the device bytes per node and
/// the store used.
fn time_gpu(
    ctx: &Arc<GpuContext>,
    kernels: &Arc<GpuKernels>,
    model: &Model,
    (h, substeps): (f64, u32),
    preference: DisplacementPreference,
    config: &BenchConfig,
) -> Result<(f64, f64, String), GpuError> {
    let state = State::at_rest(model);
    let mut batch = GpuBatch::with_displacements(
        ctx.clone(),
        kernels.clone(),
        model,
        &state,
        h,
        substeps,
        preference,
    )?;
    batch.step_frames(config.warmup_frames as u64, |_| {})?;
    let mut walls = Vec::new();
    for _ in 0..config.repeats.max(1) {
        let start = Instant::now();
        batch.step_frames(config.frames as u64, |_| {})?;
        walls.push(start.elapsed().as_secs_f64());
    }
    Ok((
        median(walls),
        batch.device_bytes() as f64 / model.node_count().max(1) as f64,
        batch.displacements().name(),
    ))
}

/// Times the CPU reference on one batch.
fn time_cpu(model: &Model, h: f64, substeps: u32, config: &BenchConfig) -> f64 {
    let mut state = State::at_rest(model);
    let mut control = Control::slack(model);
    for _ in 0..config.warmup_frames {
        cpu::step_frame(model, &mut state, &mut control, substeps, h, config.threads);
    }
    let mut walls = Vec::new();
    for _ in 0..config.repeats.max(1) {
        let start = Instant::now();
        for _ in 0..config.frames {
            cpu::step_frame(model, &mut state, &mut control, substeps, h, config.threads);
        }
        walls.push(start.elapsed().as_secs_f64());
    }
    median(walls)
}

/// Times [`Simulation`] on one batch (the control bench): warm-up frames,
/// then the median of the timed runs. `gpu`: on that device, else the CPU.
#[inline(never)] // a symbol for instruction counts (valgrind --dump-before/after)
fn time_simulation(
    batch: &BenchBatch,
    gpu: Option<(&Arc<GpuContext>, &Arc<GpuKernels>)>,
    config: &BenchConfig,
) -> Result<f64, GpuError> {
    let (model, h, substeps) = (
        batch.model.clone(),
        batch.substep.seconds,
        batch.substeps_per_frame,
    );
    let mut sim = match gpu {
        Some((ctx, kernels)) => {
            Simulation::on_gpu(model, h, substeps, ctx.clone(), kernels.clone())?
        }
        None => {
            let mut sim = Simulation::new(model, h, substeps);
            sim.threads = config.threads;
            sim
        }
    };
    sim.try_step_frames(config.warmup_frames as u64)?;
    let mut walls = Vec::new();
    for _ in 0..config.repeats.max(1) {
        let start = Instant::now();
        sim.try_step_frames(config.frames as u64)?;
        walls.push(start.elapsed().as_secs_f64());
    }
    Ok(median(walls))
}

/// Runs every case of `config`; `gpu` is the device and kernels (needed
/// when `config.gpu`). `substep` is told each batch's substep choice before
/// its cases run, `progress` about each case as it finishes.
pub fn run_bench(
    config: &BenchConfig,
    gpu: Option<(&Arc<GpuContext>, &Arc<GpuKernels>)>,
    mut substep: impl FnMut(usize, &SubstepChoice),
    mut progress: impl FnMut(&BenchCase),
) -> Result<Vec<BenchCase>, BenchError> {
    let mut cases = Vec::new();
    for &variants in &config.variants {
        let batch = bench_batch(variants)?;
        substep(variants, &batch.substep);
        let (model, h, substeps) = (
            &batch.model,
            batch.substep.seconds,
            batch.substeps_per_frame,
        );
        let case = |backend: &str, wall: f64, bytes: Option<f64>| BenchCase {
            device_bytes_per_node: bytes,
            ..BenchCase::measured(backend, &batch, config.frames, wall)
        };
        let mut cpu_rate = None;
        if config.cpu {
            let c = case("cpu", time_cpu(model, h, substeps, config), None);
            progress(&c);
            cpu_rate = Some(c.node_substeps_per_s);
            cases.push(c);
        }
        if config.gpu {
            let (ctx, kernels) = gpu.ok_or(BenchError::NoGpu)?;
            for &preference in &config.displacements {
                let (wall, bytes, store) =
                    time_gpu(ctx, kernels, model, (h, substeps), preference, config)?;
                let mut g = case("gpu", wall, Some(bytes));
                g.displacements = Some(store);
                g.gpu_over_cpu = cpu_rate.map(|r| g.node_substeps_per_s / r);
                progress(&g);
                cases.push(g);
            }
        }
        if config.control {
            control_cases(config, variants, gpu, &mut progress, &mut cases)?;
        }
    }
    Ok(cases)
}

/// The control bench's rows at one batch size ([`CONTROL_CASES`] on each
/// backend of `config`).
fn control_cases(
    config: &BenchConfig,
    variants: usize,
    gpu: Option<(&Arc<GpuContext>, &Arc<GpuKernels>)>,
    progress: &mut impl FnMut(&BenchCase),
    cases: &mut Vec<BenchCase>,
) -> Result<(), BenchError> {
    let mut backends = Vec::new();
    if config.cpu {
        backends.push(("cpu", None));
    }
    if config.gpu {
        backends.push(("gpu", Some(gpu.ok_or(BenchError::NoGpu)?)));
    }
    for (backend, device) in backends {
        let mut baseline = None;
        for (name, extra) in CONTROL_CASES {
            let batch = bench_batch_with(variants, extra)?;
            let wall = time_simulation(&batch, device, config)?;
            let baseline_wall = *baseline.get_or_insert(wall);
            let c = BenchCase {
                control: Some(name.to_string()),
                control_cost: Some(wall / baseline_wall.max(1e-12) - 1.0),
                ..BenchCase::measured(backend, &batch, config.frames, wall)
            };
            progress(&c);
            cases.push(c);
        }
    }
    Ok(())
}

/// Why a bench could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// Building the bench robots failed.
    #[error(transparent)]
    Model(#[from] crate::Error),
    /// The GPU failed.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// GPU cases were asked for without a device.
    #[error("GPU cases need a device")]
    NoGpu,
}

/// The header of the results table (`braidworm bench`, `cargo bench`).
pub fn table_header() -> String {
    format!(
        "{:<4} {:>8} {:>9} {:>11} {:>14} {:>12} {:>10} {:>9}",
        "", "variants", "nodes", "substep s", "node-substep/s", "robot-s/s", "B/node", "gpu/cpu"
    )
}

/// One row of the results table (a control bench row also names its case
/// and its cost over the cam's).
pub fn table_row(c: &BenchCase) -> String {
    let row = format!(
        "{:<4} {:>8} {:>9} {:>11.4e} {:>14.3e} {:>12.2} {:>10} {:>9}",
        c.backend,
        c.variants,
        c.nodes,
        c.substep_s,
        c.node_substeps_per_s,
        c.robot_seconds_per_wall_s,
        c.device_bytes_per_node
            .map_or("-".to_string(), |b| format!("{b:.1}")),
        c.gpu_over_cpu
            .map_or("-".to_string(), |r| format!("{r:.2}")),
    );
    let row = match &c.displacements {
        Some(store) => format!("{row}  displacements: {store}"),
        None => row,
    };
    match (&c.control, c.control_cost) {
        (Some(name), Some(cost)) => format!(
            "{row}  control: {name} ({:+.1} % wall vs cam)",
            100.0 * cost
        ),
        _ => row,
    }
}
