//! `braidworm reproduce`: the paper's figures and each of its claims,
//! measured by batch simulation (see [`braidworm::reproduce`]); writes
//! DIR/report.md, DIR/claims.json and the figures as PNGs.

use super::run::BackendArg;
use super::UsageError;
use braidworm::reproduce::{reproduce, Mode, Options, QUICK_CAVEAT};
use clap::Args;
use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use std::path::PathBuf;

/// Reproduce the paper: Figs. 11-13, the sweeps behind its claims, and a
/// table of which claims the simulator confirms (DIR/report.md,
/// DIR/claims.json, PNGs).
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Coarse meshes (8 strands per family, twice the substep) and two
    /// steady cycles (about 140 s of CPU time, 160 s of wall time on 2 cores
    /// in December 2026; the test suite runs it) instead
    /// of prototype-size robots and three; a verdict can differ from the
    /// full run's.
    #[arg(long)]
    pub quick: bool,
    /// Backend: `gpu`, `cpu`, or `auto` (a hardware GPU when one exists;
    /// the CPU reference instead of a software adapter such as lavapipe).
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Worker threads for the CPU backend (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// The steps of a run, as its progress lines name them (Fig. 11, Fig. 12,
/// claims 1-5, Fig. 13, claims 6-9), weighted by their share of a quick
/// run's wall time (per mille, measured on 2 cores), so that the bar's ETA
/// means something.
const STEP_WEIGHTS: [u64; 12] = [2, 95, 47, 120, 69, 114, 80, 55, 9, 60, 267, 82];

/// The bar of a run (hidden unless stderr is a terminal): the step and
/// the robot-seconds simulated so far.
fn progress_bar() -> ProgressBar {
    let bar = super::progress::bar(
        "reproduce",
        STEP_WEIGHTS.iter().sum(),
        "starting".to_string(),
    );
    if bar.is_hidden() {
        return bar;
    }
    let style = ProgressStyle::with_template(
        &super::progress::TEMPLATE.replace("{wide_msg}", "{wide_msg} {robot_s} robot-s simulated"),
    )
    .map(|s| {
        s.progress_chars("=> ").with_key(
            "robot_s",
            |_: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.1}", braidworm::progress::simulated_robot_seconds());
            },
        )
    });
    if let Ok(style) = style {
        bar.set_style(style);
    }
    bar
}

/// Runs `braidworm reproduce`.
pub fn run(args: ReproduceArgs) -> anyhow::Result<()> {
    if args.out.as_os_str().is_empty() {
        return Err(UsageError(
            "--out = \"\" is not a folder: give the path of an output folder".into(),
        )
        .into());
    }
    braidworm::output::ensure_dir(&args.out).map_err(|e| {
        UsageError(format!(
            "--out = {} is not a writable folder ({e})",
            args.out.display()
        ))
    })?;
    let options = Options {
        mode: if args.quick { Mode::Quick } else { Mode::Full },
        backend: args.backend.into(),
        threads: args.threads,
    };
    let bar = progress_bar();
    let mut step = 0;
    let mut progress = |line: &str| {
        if line.starts_with("warning:") {
            bar.suspend(|| eprintln!("{line}"));
            return;
        }
        bar.set_position(STEP_WEIGHTS[..step.min(STEP_WEIGHTS.len())].iter().sum());
        bar.set_message(line.to_string());
        step += 1;
    };
    let report = reproduce(&args.out, &options, &mut progress);
    bar.finish_and_clear();
    let report = report?;
    for c in &report.claims {
        outln!("claim {}: {} — {}", c.id, c.verdict, c.reason);
    }
    // a claim that does not hold, or is uncertain, is a finding, not a
    // failure of the run: the exit code is 0 either way
    outln!(
        "of {} claims: {}; wall time {:.1} s",
        report.claims.len(),
        braidworm::reproduce::report::tally(&report),
        report.wall_time_s
    );
    if args.quick {
        outln!("note: {QUICK_CAVEAT}");
    }
    outln!("wrote {}", args.out.join("report.md").display());
    outln!("wrote {}", args.out.join("claims.json").display());
    Ok(())
}
