//! `braidworm reproduce`: the paper's figures and each of its claims,
//! measured by batch simulation (see [`braidworm::reproduce`]); writes
//! DIR/report.md, DIR/claims.json and the figures as PNGs.

use super::run::BackendArg;
use super::UsageError;
use braidworm::reproduce::{reproduce, Mode, Options};
use clap::Args;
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
    /// steady cycles (under a minute; the test suite runs it) instead of
    /// prototype-size robots and three.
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
    let start = std::time::Instant::now();
    let mut progress = |line: &str| {
        eprintln!("[{:6.1} s] {line}", start.elapsed().as_secs_f64());
    };
    let report = reproduce(&args.out, &options, &mut progress)?;
    for c in &report.claims {
        outln!(
            "claim {}: {} — {}",
            c.id,
            if c.verdict { "holds" } else { "does not hold" },
            c.reason
        );
    }
    outln!(
        "{} of {} claims hold; wall time {:.1} s",
        report.claims.iter().filter(|c| c.verdict).count(),
        report.claims.len(),
        report.wall_time_s
    );
    outln!("wrote {}", args.out.join("report.md").display());
    outln!("wrote {}", args.out.join("claims.json").display());
    Ok(())
}
