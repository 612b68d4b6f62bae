//! Subcommands of the `braidworm` binary. Each lives in its own file with a
//! clap `Args` struct and a `run` function.

/// `println!` for the commands' standard output, tolerant of a closed pipe
/// (`braidworm run | head -1`): see [`write_stdout`].
macro_rules! outln {
    () => {
        $crate::cli::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub mod analytic;
pub mod bench;
pub mod converge;
pub mod info;
pub mod merge;
pub mod progress;
pub mod render;
pub mod reproduce;
pub mod run;
pub mod scenarios;
pub mod sweep;

use clap::{Parser, Subcommand};
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Exit codes, as `--help` lists them (and README.md, "Exit codes").
pub const EXIT_CODES: &str = "Exit codes:
  0  success (reproduce: whatever its verdicts; a claim that does not hold
     or is uncertain is a finding, not a failure)
  1  an error that is not the input's (I/O, GPU, a failed write)
  2  bad input: a value out of range or of the wrong type, an unknown key,
     an --out folder another braidworm is writing (one line on stderr;
     nothing written)
  3  run, sweep: the simulation completed but a robot's health FAILED
     (non-finite state or overstretch); all outputs are written";

/// Simulator of peristaltic worm robots with a continuous braided-mesh body.
///
/// All quantities are SI (m, s, kg, N, rad); options that take degrees end in
/// `-deg`.
#[derive(Debug, Parser)]
#[command(
    name = "braidworm",
    version,
    long_version = braidworm::LONG_VERSION,
    about,
    long_about = None,
    after_help = EXIT_CODES
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The paper's analytic model: four-bar strain, cam waveforms, kinematics.
    Analytic(analytic::AnalyticArgs),
    /// Simulate one scenario (default: the embedded prototype) and report
    /// speed, slip, fitted Q, cost of transport, cable tension and health.
    Run(run::RunArgs),
    /// List the GPU adapters wgpu finds and their limits.
    Info(info::InfoArgs),
    /// Measure throughput of the GPU and CPU backends on prototype-size
    /// robots (node-substeps per second, robot-seconds per wall-second,
    /// device bytes per node).
    Bench(bench::BenchArgs),
    /// Run a scenario at its substep h, at h/2 and h/4 and report each
    /// headline figure's Richardson estimate, observed order and error at h.
    Converge(converge::ConvergeArgs),
    /// Run every variant of a sweep file in batches and write results.csv
    /// and results.json (resumable, shardable for clusters).
    Sweep(sweep::SweepArgs),
    /// Join the output folders of a sweep's shards into one results.csv.
    Merge(merge::MergeArgs),
    /// Render a scenario headless to PNG frames and a video (MP4 through
    /// ffmpeg, or GIF) of the peristaltic wave.
    Render(render::RenderArgs),
    /// Reproduce the paper: its figures and each of its claims, measured by
    /// batch simulation (DIR/report.md, DIR/claims.json, PNGs).
    Reproduce(reproduce::ReproduceArgs),
    /// List the embedded scenarios (usable by name: `braidworm run
    /// continuous`), or print one's TOML (`scenarios show NAME`).
    Scenarios(scenarios::ScenariosArgs),
}

/// Runs the chosen subcommand.
pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    // before any thread starts: keep Mesa's display probe off stderr
    braidworm::gpu::context::quiet_headless_vulkan();
    // progress bars on a terminal only: pipes and CI logs stay quiet
    braidworm::progress::enable(std::io::stderr().is_terminal());
    match cli.command {
        Command::Analytic(args) => analytic::run(args),
        Command::Run(args) => run::run(args),
        Command::Info(args) => info::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Converge(args) => converge::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Render(args) => render::run(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Scenarios(args) => scenarios::run(args),
    }
}

/// Exit code for an error: 2 for bad user input (the same as clap's usage
/// errors), 3 for a completed simulation whose robot failed
/// ([`RobotFailed`]), 1 for everything else (see [`EXIT_CODES`]).
pub fn exit_code(error: &anyhow::Error) -> u8 {
    for cause in error.chain() {
        if cause.downcast_ref::<RobotFailed>().is_some() {
            return 3;
        }
        if let Some(e) = cause.downcast_ref::<braidworm::Error>() {
            if e.is_user_input() {
                return 2;
            }
        }
        if cause.downcast_ref::<UsageError>().is_some() {
            return 2;
        }
    }
    1
}

/// Locks an output folder for this command ([`braidworm::output::lock_dir`]):
/// another command writing it is bad input (exit code 2), naming the
/// folder and the other process.
pub fn lock_out(dir: &std::path::Path) -> anyhow::Result<braidworm::output::DirLock> {
    braidworm::output::lock_dir(dir).map_err(|e| match e {
        held @ braidworm::output::LockError::Held { .. } => {
            UsageError(format!("--out: {held}")).into()
        }
        braidworm::output::LockError::Io(e) => anyhow::Error::new(e),
    })
}

/// The one line an error is reported in: its whole cause chain, joined by
/// `": "`, each cause once (an I/O error's message, `path: No space left
/// on device`, already holds its source's text, which would otherwise be
/// printed again).
pub fn error_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if line.ends_with(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// A simulation that completed, its outputs written, with a robot whose
/// health check failed: exit code 3, so that scripts can tell it from
/// success (0) and from an error (1, 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct RobotFailed(pub String);

/// A bad command-line value that clap's parser cannot see (checked after
/// parsing), reported with exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Set once a write to standard output failed: later output is dropped.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
/// The first failure of standard output other than a closed pipe.
static STDOUT_ERROR: Mutex<Option<String>> = Mutex::new(None);

/// Writes to standard output (what [`outln!`] expands to). A reader that
/// went away (`| head -1`: EPIPE, Rust ignores SIGPIPE) is no error: the
/// rest of the output is dropped and the command goes on, so that its
/// files are still written completely. Any other failure is kept for
/// [`stdout_error`].
pub fn write_stdout(args: std::fmt::Arguments) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let result = std::io::stdout().lock().write_fmt(args);
    if let Err(e) = result {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            if let Ok(mut first) = STDOUT_ERROR.lock() {
                first.get_or_insert_with(|| e.to_string());
            }
        }
    }
}

/// The first failure to write standard output that was not a closed pipe
/// (a full disk behind `> file`), if any.
pub fn stdout_error() -> Option<String> {
    STDOUT_ERROR.lock().ok().and_then(|e| e.clone())
}
