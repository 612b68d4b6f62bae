//! `braidworm converge`: is a scenario's result converged in the substep?
//!
//! Runs the scenario at its substep h and at h/2 and h/4 (the frame length
//! unchanged; one simulation per substep, the three side by side on the
//! CPU's cores, since a batch shares one substep) and prints, for speed,
//! stride, slip, Q, peak cable tension and the largest strand strain, the
//! value at each substep, the Richardson estimate of the limit, the
//! observed order and the relative error at h
//! ([`braidworm::metrics::convergence`]). A figure is a result only when
//! its error at h is small: the docs' rule is to check it at half the
//! substep before quoting it.
//!
//! With `--shared-warmup` (CPU backend, open loop) the warm-up cycles run
//! once, at h, and the three runs continue from that state
//! ([`braidworm::sim::Simulation::refined`]): the warm-up is paid once
//! instead of seven times (1 + 2 + 4), and the runs differ only by the
//! substep of the cycles that are measured.

use super::run::{load_scenario, BackendArg};
use super::UsageError;
use anyhow::Context;
use braidworm::builder::build_batch;
use braidworm::metrics::convergence::{richardson, Richardson, HEADLINE};
use braidworm::metrics::Summary;
use braidworm::output::write_atomic;
use braidworm::scenario::{Scenario, Substep};
use braidworm::sim::{Device, Simulation};
use clap::Args;
use indicatif::ProgressBar;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

/// Run a scenario at its substep h, at h/2 and at h/4, and report each
/// headline figure's Richardson estimate, observed order and error at h.
#[derive(Debug, Args)]
pub struct ConvergeArgs {
    /// Scenario TOML file, or the name of an embedded scenario
    /// (`braidworm scenarios` lists them; default: the embedded prototype).
    pub scenario: Option<PathBuf>,
    /// Simulated duration in s (default: the scenario's `solver.duration`).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Override a scenario value by its dotted key (repeatable); the
    /// coarsest substep is `solver.substep`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Backend (see `braidworm run --help`).
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Also write the table as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
    /// Run the warm-up cycles (`solver.warmup_cycles`) once at h and start
    /// h, h/2 and h/4 from that state (CPU backend, open-loop control).
    #[arg(long)]
    pub shared_warmup: bool,
}

/// One headline figure across the substeps.
#[derive(Debug, Serialize)]
struct Figure {
    name: &'static str,
    unit: &'static str,
    #[serde(flatten)]
    richardson: Richardson,
}

#[derive(Debug, Serialize)]
struct Report {
    scenario: String,
    substeps_s: [f64; 3],
    duration_s: f64,
    /// Simulated time run once at h and shared by the three runs, s (0
    /// without `--shared-warmup`).
    shared_warmup_s: f64,
    /// The f32 precision floor of the substep, s (`substep::precision_floor`;
    /// null without gravity): runs below it carry round-off.
    precision_floor_s: Option<f64>,
    backend: &'static str,
    figures: Vec<Figure>,
}

/// The progress of the three runs on one bar: each moves it by its
/// simulated time times its cost (h/4 steps four times as many substeps
/// per simulated second as h); the message shows each one's time.
struct Progress {
    bar: ProgressBar,
    /// Simulated ms of each run.
    times: [AtomicU64; 3],
    duration: f64,
}

impl Progress {
    const WEIGHTS: [u64; 3] = [1, 2, 4];

    fn new(duration: f64) -> Self {
        let total = super::progress::ms(duration) * Self::WEIGHTS.iter().sum::<u64>();
        Progress {
            bar: super::progress::bar("converge", total, Self::message([0.0; 3], duration)),
            times: Default::default(),
            duration,
        }
    }

    fn message(t: [f64; 3], duration: f64) -> String {
        format!(
            "h {:.2}, h/2 {:.2}, h/4 {:.2} of {duration:.2} s simulated",
            t[0], t[1], t[2]
        )
    }

    fn show(&self) {
        let t = |k: usize| self.times[k].load(Ordering::Relaxed) as f64 / 1000.0;
        self.bar
            .set_message(Self::message([t(0), t(1), t(2)], self.duration));
    }

    /// Run `k` has reached simulated time `time`.
    fn set(&self, k: usize, time: f64) {
        let now = super::progress::ms(time);
        let before = self.times[k].swap(now, Ordering::Relaxed);
        self.bar.inc(now.saturating_sub(before) * Self::WEIGHTS[k]);
        self.show();
    }
}

/// Runs the simulation of substep `k` (h / 2^k): from rest, or on from
/// `warm` (the shared warm-up at h) refined to h / 2^k.
fn simulate(
    device: &Device,
    scenario: &Scenario,
    warm: Option<&Simulation>,
    progress: &Progress,
    k: usize,
) -> anyhow::Result<Summary> {
    let mut sim = match warm {
        Some(warm) => warm
            .refined(1 << k)
            .context("the shared warm-up cannot be refined")?,
        None => {
            let model = build_batch(&[scenario.robot_spec()?]);
            device.simulation(model, scenario.substep(), scenario.substeps_per_frame())?
        }
    };
    sim.threads = 1;
    let rest = scenario.solver.duration - sim.time();
    braidworm::progress::run_for(&mut sim, rest, |s| progress.set(k, s.time()))?;
    let summary = sim
        .summaries(scenario.solver.warmup_cycles)
        .into_iter()
        .next()
        .context("the batch holds one robot")?;
    if let Some(failure) = &summary.failure {
        anyhow::bail!(
            "at substep {} s the robot failed its health check ({} at {:.3} s: {})",
            scenario.substep(),
            failure.check,
            failure.time,
            failure.detail
        );
    }
    Ok(summary)
}

/// The warm-up of `scenario` at its substep, on the CPU
/// ([`Scenario::shared_warmup_time`]).
fn shared_warmup(
    device: &Device,
    scenario: &Scenario,
    progress: &Progress,
) -> anyhow::Result<Simulation> {
    if device.backend_name() != "cpu" {
        return Err(UsageError(format!(
            "--shared-warmup runs on the CPU backend only (this run's is {}): add --backend cpu",
            device.backend_name()
        ))
        .into());
    }
    let model = build_batch(&[scenario.robot_spec()?]);
    let mut sim = Simulation::new(model, scenario.substep(), scenario.substeps_per_frame());
    if sim.senses() {
        return Err(UsageError(
            "--shared-warmup needs open-loop control (a controller that reads no sensors): \
             a closed-loop controller's own state is not shared"
                .to_string(),
        )
        .into());
    }
    sim.threads = 1;
    let shared = scenario.shared_warmup_time()?;
    braidworm::progress::run_for(&mut sim, shared, |s| progress.set(0, s.time()))?;
    Ok(sim)
}

/// Runs `braidworm converge`.
pub fn run(args: ConvergeArgs) -> anyhow::Result<()> {
    let mut base = load_scenario(args.scenario.as_deref(), &args.overrides)?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0 && d <= 1e5) {
            return Err(UsageError(format!(
                "--duration = {d} is out of range: 0 < duration <= 1e5 s"
            ))
            .into());
        }
        base.solver.duration = d;
    }
    if let Some(path) = &args.json {
        if path.is_dir() {
            return Err(UsageError(format!("--json {}: is a folder", path.display())).into());
        }
    }
    let choice = base.substep_choice();
    let h = choice.seconds;
    if let Some(warning) = choice.warning() {
        eprintln!("{warning}");
    }
    if let Some(floor) = choice.floor.filter(|&f| h / 4.0 < f) {
        eprintln!(
            "warning: h/4 = {:e} s is below the f32 precision floor {floor:.3e} s: what the finer \
             runs change there includes round-off (light contacts slip on it and the speed drifts \
             low), not only a smaller discretisation error (docs/physics.md \"The precision floor\")",
            h / 4.0
        );
    }
    let scenarios: Vec<Scenario> = (0..3)
        .map(|k| {
            let mut s = base.clone();
            s.solver.substep = Substep::Seconds(h / f64::from(1u32 << k));
            s
        })
        .collect();
    for s in &scenarios {
        s.validate()?;
        s.check_run_duration()?;
    }
    let device = Device::open(args.backend.into())?;
    if let Some(warning) = device.fallback_warning() {
        eprintln!("warning: {warning}");
    }
    let progress = &Progress::new(base.solver.duration);
    let warm = if args.shared_warmup {
        Some(shared_warmup(&device, &base, progress)?)
    } else {
        None
    };
    let warm = warm.as_ref();
    let summaries: Vec<anyhow::Result<Summary>> = if device.backend_name() == "cpu" {
        std::thread::scope(|scope| {
            let handles: Vec<_> = scenarios
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    let device = &device;
                    scope.spawn(move || simulate(device, s, warm, progress, k))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(anyhow::anyhow!("a run panicked")))
                })
                .collect()
        })
    } else {
        scenarios
            .iter()
            .enumerate()
            .map(|(k, s)| simulate(&device, s, warm, progress, k))
            .collect()
    };
    progress.bar.finish_and_clear();
    let summaries = summaries.into_iter().collect::<anyhow::Result<Vec<_>>>()?;
    let figures: Vec<Figure> = HEADLINE
        .iter()
        .map(|f| Figure {
            name: f.name,
            unit: f.unit,
            richardson: richardson([0, 1, 2].map(|k| (f.value)(&summaries[k]))),
        })
        .collect();
    let name = if base.name.is_empty() {
        "scenario".to_string()
    } else {
        base.name.clone()
    };
    let shared = warm.map_or(0.0, Simulation::time);
    println!(
        "braidworm converge: {name}, {:.2} s at h = {h:e}, h/2, h/4 s ({} backend){}",
        base.solver.duration,
        device.backend_name(),
        if shared > 0.0 {
            format!("; the first {shared:.2} s (the warm-up) run once at h")
        } else {
            String::new()
        }
    );
    println!("  {}", choice.reason);
    println!(
        "  {:<20} {:>13} {:>13} {:>13} {:>13} {:>6} {:>9}",
        "figure", "h", "h/2", "h/4", "estimate", "order", "error(h)"
    );
    for f in &figures {
        let r = &f.richardson;
        println!(
            "  {:<20} {:>13.6e} {:>13.6e} {:>13.6e} {:>13.6e} {:>6} {:>8.2}%  {}",
            f.name,
            r.values[0],
            r.values[1],
            r.values[2],
            r.estimate,
            r.order.map_or("-".to_string(), |p| format!("{p:.2}")),
            100.0 * r.relative_error,
            f.unit
        );
    }
    if let Some(path) = &args.json {
        let report = Report {
            scenario: name,
            substeps_s: [h, h / 2.0, h / 4.0],
            duration_s: base.solver.duration,
            shared_warmup_s: shared,
            precision_floor_s: choice.floor,
            backend: device.backend_name(),
            figures,
        };
        let text = serde_json::to_string_pretty(&report)?;
        write_atomic(path, text.as_bytes())
            .with_context(|| format!("--json {}", path.display()))?;
    }
    Ok(())
}
