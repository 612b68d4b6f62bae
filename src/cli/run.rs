//! `braidworm run`: simulate one scenario and report its figures.
//!
//! Everything the user gives is checked first (scenario file, overrides,
//! duration, output folder); then the robot is built and simulated, a
//! summary table is printed, and `summary.json` and `timeseries.csv` are
//! written atomically into `--out`.

use super::UsageError;
use anyhow::Context;
use braidworm::builder::build_batch;
use braidworm::metrics::Summary;
use braidworm::output::{ensure_dir, remove_stale_temporaries, write_all_atomic};
use braidworm::scenario::{Scenario, EMBEDDED, PROTOTYPE_TOML};
use braidworm::sim::{Backend, Simulation};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Simulate one robot scenario and report its speed, slip, cost and health.
///
/// Exits with code 3 (outputs still written) when the robot's health check
/// FAILED, 2 for bad input (nothing written).
///
/// With no SCENARIO the embedded prototype runs (the paper's 25 cm robot,
/// 10 cam-driven hoops, 2 waves). Writes DIR/summary.json (every figure of
/// the run, with units in the key names) and DIR/timeseries.csv (centre of
/// mass, tracked point position and velocity, cable tensions, per frame).
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario TOML file, or the name of an embedded scenario
    /// (`prototype`, `continuous`, ...: `braidworm scenarios` lists them;
    /// default: the embedded prototype).
    pub scenario: Option<PathBuf>,
    /// Output folder (created if missing).
    #[arg(long, default_value = "braidworm-out")]
    pub out: PathBuf,
    /// Simulated duration in s (default: the scenario's `solver.duration`).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Override a scenario value by its dotted key, e.g.
    /// `--set geometry.alpha_deg=45` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Worker threads for the CPU backend (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Backend: `gpu` (wgpu compute, any adapter), `cpu` (the reference
    /// solver), or `auto` (a hardware GPU when one exists, else the CPU with
    /// a warning; a software adapter such as lavapipe is slower than the CPU
    /// reference and is used by auto only when WGPU_ADAPTER_NAME names it).
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Also save the final frame as a PNG (iso view, 1280 x 720, time and
    /// speed drawn over it; needs a GPU adapter, lavapipe will do).
    #[arg(long, value_name = "FILE.png")]
    pub snapshot: Option<PathBuf>,
}

/// `--backend` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// The GPU when an adapter exists, else the CPU.
    Auto,
    /// The GPU (an error without an adapter).
    Gpu,
    /// The CPU reference.
    Cpu,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Auto => Backend::Auto,
            BackendArg::Gpu => Backend::Gpu,
            BackendArg::Cpu => Backend::Cpu,
        }
    }
}

/// Parses `KEY=VALUE` overrides.
pub fn parse_overrides(overrides: &[String]) -> Result<Vec<(String, String)>, UsageError> {
    overrides
        .iter()
        .map(|kv| {
            kv.split_once('=')
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
                .ok_or_else(|| {
                    UsageError(format!(
                        "--set {kv}: expected KEY=VALUE, e.g. geometry.alpha_deg=45"
                    ))
                })
        })
        .collect()
}

/// The names of the embedded scenarios, comma-separated (for messages).
pub fn embedded_names() -> String {
    EMBEDDED
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Whether a scenario argument is a bare name (`prototype`): one path
/// component, not ending in `.toml`.
fn is_bare_name(path: &Path) -> bool {
    let mut components = path.components();
    matches!(
        (components.next(), components.next()),
        (Some(std::path::Component::Normal(_)), None)
    ) && path.extension().is_none_or(|e| e != "toml")
}

/// The text of the embedded scenario `name`, or a usage error (exit code
/// 2) that says `name` is `not` one (e.g. "neither a file nor") and lists
/// the embedded names.
pub fn embedded_text(name: &str, not: &str) -> Result<&'static str, UsageError> {
    EMBEDDED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
        .ok_or_else(|| {
            UsageError(format!(
                "{name:?} is {not} an embedded scenario; the embedded scenarios are {} \
                 (`braidworm scenarios` lists them)",
                embedded_names()
            ))
        })
}

/// The text of a command's scenario argument and its name for messages:
/// an existing file; a bare name without `.toml` (`prototype`) that is no
/// file: the embedded scenario of that name; none: the embedded prototype.
pub fn scenario_text(path: Option<&Path>) -> Result<(String, String), UsageError> {
    match path {
        Some(p) if !p.exists() && is_bare_name(p) => {
            let name = p.to_string_lossy();
            Ok((
                embedded_text(&name, "neither a file nor")?.to_string(),
                format!("{name}.toml (embedded)"),
            ))
        }
        Some(p) => Ok((
            std::fs::read_to_string(p)
                .map_err(|e| UsageError(format!("{}: cannot read scenario: {e}", p.display())))?,
            p.display().to_string(),
        )),
        None => Ok((
            PROTOTYPE_TOML.to_string(),
            "prototype.toml (embedded)".to_string(),
        )),
    }
}

/// Loads the scenario of a command: a file, an embedded scenario by name,
/// or the embedded prototype (see [`scenario_text`]).
pub fn load_scenario(path: Option<&Path>, overrides: &[String]) -> anyhow::Result<Scenario> {
    let overrides = parse_overrides(overrides)?;
    let (text, origin) = scenario_text(path)?;
    Ok(Scenario::from_toml_with_overrides(
        &text, &origin, &overrides,
    )?)
}

#[derive(Serialize)]
struct SummaryFile<'a> {
    braidworm_version: &'static str,
    /// the commit the binary was built from (`unknown` outside git)
    git_revision: &'static str,
    scenario: &'a Scenario,
    simulated_s: f64,
    wall_s: f64,
    backend: &'static str,
    /// the substep used, s, and why (`"auto"`: the accuracy rule's)
    substep_s: f64,
    substep_reason: &'a str,
    summary: &'a Summary,
    /// heading and turning radius, for a robot whose sensors are recorded
    /// (docs/control.md)
    #[serde(skip_serializing_if = "Option::is_none")]
    steering: Option<braidworm::metrics::steering::Steering>,
}

/// `csv` (from [`timeseries_csv`]) with the robot's sensor and command
/// columns (`names`, one row of `log` per frame) appended.
pub fn with_sensor_columns(csv: &str, names: &[String], log: &[Vec<f64>]) -> String {
    let mut out = String::with_capacity(csv.len() * 3);
    for (i, line) in csv.lines().enumerate() {
        out.push_str(line);
        if i == 0 {
            for n in names {
                out.push(',');
                out.push_str(n);
            }
        } else if let Some(row) = log.get(i - 1) {
            for v in row {
                out.push(',');
                // (sensor and command columns to 1e-9, as the lengths and strains)
                out.push_str(&braidworm::output::table::rounded(*v, 9));
            }
        } else {
            // a frame without sensors (the robot failed in it)
            for _ in names {
                out.push(',');
            }
        }
        out.push('\n');
    }
    out
}

/// Prints the summary as an aligned table.
pub fn print_summary(name: &str, s: &Summary) {
    outln!("braidworm run: {name}");
    let rows: Vec<(&str, String)> = vec![
        ("nodes", format!("{}", s.nodes)),
        ("mass", format!("{:.3} kg", s.mass_kg)),
        ("body length", format!("{:.3} m", s.body_length_m)),
        ("wave speed", format!("{:.4} m/s", s.wave_speed_m_per_s)),
        ("cycle time", format!("{:.3} s", s.cycle_time_s)),
        (
            "cycles (warm-up + steady)",
            format!("{} + {}", s.warmup_cycles, s.steady_cycles),
        ),
        (
            "speed",
            format!(
                "{:.5} m/s = {:.4} m/min = {:.4} body lengths/cycle",
                s.speed_m_per_s, s.speed_m_per_min, s.body_lengths_per_cycle
            ),
        ),
        ("stride per cycle", format!("{:.5} m", s.stride_per_cycle_m)),
        (
            "analytic ideal (Q = 0)",
            format!(
                "{:.5} m/s (<eps> = {:.4})",
                s.ideal_speed_m_per_s, s.mean_strain
            ),
        ),
        ("slip ratio", format!("{:.3}", s.slip_ratio)),
        ("fitted Q (eq. 12)", format!("{:.4}", s.fitted_q)),
        ("cost of transport", format!("{:.2}", s.cost_of_transport)),
        (
            "peak cable tension",
            if s.peak_cable_tension_n < 0.0 {
                format!(
                    "{:.2} N (negative: push-mode hoops push out, {:.2} N of compression)",
                    s.peak_cable_tension_n, -s.peak_cable_tension_n
                )
            } else {
                format!(
                    "{:.2} N (p99 {:.2} N; filtered over a frame of the steady cycles)",
                    s.peak_cable_tension_n, s.p99_cable_tension_n
                )
            },
        ),
        (
            "ground contact",
            format!("{:.2} % of nodes", 100.0 * s.contact_fraction),
        ),
        ("max strand strain", format!("{:.4}", s.max_strand_strain)),
        (
            "health",
            match &s.failure {
                None => "ok".to_string(),
                Some(f) => format!("FAILED ({}) at t = {:.3} s: {}", f.check, f.time, f.detail),
            },
        ),
    ];
    let mut rows = rows;
    if let Some(r) = &s.route {
        rows.extend(route_rows(s, r));
    }
    let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    for (k, v) in rows {
        outln!("  {k:<width$}  {v}");
    }
}

/// The summary rows of a robot in a pipe route.
fn route_rows(
    s: &Summary,
    r: &braidworm::metrics::route::RouteSummary,
) -> Vec<(&'static str, String)> {
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    let mut rows = vec![
        (
            "route",
            format!(
                "{:.3} m; tail / com / head at s = {:.3} / {:.3} / {:.3} m",
                r.route_length_m, r.final_tail_s_m, r.final_com_s_m, r.final_head_s_m
            ),
        ),
        (
            "speed along route",
            format!("{:.5} m/s (steady cycles)", s.route_speed_m_per_s),
        ),
        (
            "traversed",
            if s.traverse_time_s.is_nan() {
                "no (the tail did not pass the last bend or radius change)".to_string()
            } else {
                format!("at t = {:.2} s", s.traverse_time_s)
            },
        ),
        (
            "stuck",
            match &r.stuck {
                None => "no".to_string(),
                Some(k) => format!(
                    "at t = {:.2} s, com at s = {:.3} m, head at s = {:.3} m (section {})",
                    k.time_s,
                    k.com_s_m,
                    k.head_s_m,
                    k.head_section.map_or("-".to_string(), |i| i.to_string())
                ),
            },
        ),
        (
            "wall force",
            format!(
                "{:.2} N on a ring (frame mean; p99 {:.2} N), one-substep peak {:.2} N on a node",
                r.peak_ring_wall_force_n, r.p99_ring_wall_force_n, r.peak_wall_force_n
            ),
        ),
    ];
    for (i, sec) in r.sections.iter().enumerate() {
        rows.push((
            "section",
            format!(
                "{i} {:?} s [{:.3}, {:.3}] m: head in {} s, com in {} / out {} s, tail out {} s, com speed {} m/s",
                sec.kind,
                sec.s_start_m,
                sec.s_end_m,
                opt(sec.head_in_s),
                opt(sec.com_in_s),
                opt(sec.com_out_s),
                opt(sec.tail_out_s),
                sec.com_speed_m_per_s
                    .map_or("-".to_string(), |v| format!("{v:.5}"))
            ),
        ));
    }
    rows
}

/// Runs `braidworm run`.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    let mut scenario = load_scenario(args.scenario.as_deref(), &args.overrides)?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0 && d <= 1e5) {
            return Err(UsageError(format!(
                "--duration = {d} is out of range: 0 < duration <= 1e5 s"
            ))
            .into());
        }
        scenario.solver.duration = d;
    }
    // Too short for one steady cycle after the warm-up: the figures would
    // be zeros, so refuse before anything is written.
    scenario.check_run_duration().map_err(|e| match e {
        braidworm::Error::InvalidScenario { value, reason, .. } if args.duration.is_some() => {
            UsageError(format!("--duration = {value} is out of range: {reason}")).into()
        }
        other => anyhow::Error::new(other),
    })?;
    // every check before the output folder is made, so a refused run
    // leaves nothing (a snapshot inside --out is checked once it exists)
    let snapshot_check = |path: &Path| {
        braidworm::render::check_png_path(path).map_err(|e| UsageError(format!("--snapshot: {e}")))
    };
    let inside_out = |path: &Path| path.parent().is_some_and(|p| p.starts_with(&args.out));
    if let Some(path) = &args.snapshot {
        if inside_out(path) {
            braidworm::render::check_png_name(path)
                .map_err(|e| UsageError(format!("--snapshot: {e}")))?;
        } else {
            snapshot_check(path)?;
        }
    }
    ensure_dir(&args.out).map_err(|e| UsageError(format!("--out: {e}")))?;
    // one command at a time writes a folder; held until the end
    let _lock = super::lock_out(&args.out)?;
    remove_stale_temporaries(&args.out);
    if let Some(path) = &args.snapshot {
        snapshot_check(path)?;
    }
    let model = build_batch(&[scenario.robot_spec()?]);
    let choice = braidworm::substep::choose(
        &model,
        scenario.solver.frame_dt,
        scenario.solver.substep.seconds(),
    );
    if let Some(warning) = choice.warning() {
        eprintln!("{warning}");
    }
    let mut sim = Simulation::with_backend(
        model,
        choice.seconds,
        choice.substeps_per_frame(scenario.solver.frame_dt),
        args.backend.into(),
    )?;
    if let Some(warning) = sim.fallback_warning() {
        eprintln!("warning: {warning}");
    }
    sim.threads = args.threads;
    let duration = scenario.solver.duration;
    let bar = super::progress::simulated("run", duration);
    let started = std::time::Instant::now();
    let stepped = braidworm::progress::run_for(&mut sim, duration, |s| {
        super::progress::set_time(&bar, s.time(), duration)
    });
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    stepped?;
    let summary = sim
        .summaries(scenario.solver.warmup_cycles)
        .into_iter()
        .next()
        .context("the batch holds one robot")?;
    let name = if scenario.name.is_empty() {
        "scenario"
    } else {
        &scenario.name
    };
    print_summary(name, &summary);
    let stopped = if summary.failure.is_some() && sim.time() < scenario.solver.duration - 1e-9 {
        format!(
            " of {:.2} s (stopped: the robot failed)",
            scenario.solver.duration
        )
    } else {
        String::new()
    };
    outln!(
        "  {:<width$}  {:.2} s simulated{stopped} in {:.2} s wall ({} backend: {})",
        "time",
        sim.time(),
        wall,
        sim.backend_name(),
        sim.device(),
        width = 25
    );
    outln!("  {:<width$}  {}", "substep", choice.reason, width = 25);
    let file = SummaryFile {
        braidworm_version: braidworm::VERSION,
        git_revision: braidworm::GIT_REVISION,
        scenario: &scenario,
        simulated_s: sim.time(),
        wall_s: wall,
        backend: sim.backend_name(),
        substep_s: choice.seconds,
        substep_reason: &choice.reason,
        summary: &summary,
        steering: sim.steering(0, summary.warmup_cycles as f64 * summary.cycle_time_s),
    };
    let json = serde_json::to_string_pretty(&file)?;
    let mut csv = braidworm::metrics::timeseries::timeseries_csv(&sim.samples[0]);
    if !sim.sensor_log[0].is_empty() {
        let names = braidworm::sensors::BatchSensors::names(&sim.model, &sim.sensor_map, 0);
        csv = with_sensor_columns(&csv, &names, &sim.sensor_log[0]);
    }
    if let Some(s) = &file.steering {
        outln!(
            "  {:<width$}  {:.1} deg at the end ({:+.1} deg turned), turning radius {:.3} m",
            "heading",
            s.final_heading_rad.to_degrees(),
            s.heading_change_rad.to_degrees(),
            s.turning_radius_m,
            width = 25
        );
    }
    // both written before either is renamed, the summary last: a failed
    // write leaves the folder's earlier pair as it was
    write_all_atomic(&[
        (&args.out.join("timeseries.csv"), csv.as_bytes()),
        (&args.out.join("summary.json"), json.as_bytes()),
    ])?;
    outln!(
        "wrote {}/summary.json and timeseries.csv",
        args.out.display()
    );
    if let Some(path) = &args.snapshot {
        braidworm::render::snapshot_png(&sim, path)?;
        outln!("wrote {}", path.display());
    }
    if let Some(f) = &summary.failure {
        return Err(super::RobotFailed(format!(
            "robot health FAILED ({}) at t = {:.3} s: {} (outputs written to {}; exit code 3)",
            f.check,
            f.time,
            f.detail,
            args.out.display()
        ))
        .into());
    }
    Ok(())
}
