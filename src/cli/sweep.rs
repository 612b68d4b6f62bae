//! `braidworm sweep`: run every variant of a sweep file and write
//! `results.csv` and `results.json` (see [`braidworm::sweep`]).
//!
//! Order: the sweep file is parsed and every variant validated, the shard
//! resolved and any results already in `--out` checked; only then is the
//! backend opened and anything written. After each batch both files are
//! rewritten whole through a temporary file and a rename, so a reader (or
//! a killed run: Ctrl-C) always leaves valid files holding the finished
//! variants, and rerunning the same command skips them.

use super::run::{parse_overrides, BackendArg};
use super::UsageError;
use braidworm::output::{ensure_dir, remove_stale_temporaries};
use braidworm::plot::ImageFormat;
use braidworm::sweep::results::{read_existing, write_results, RESULTS_CSV, RESULTS_JSON};
use braidworm::sweep::{
    plot::write_plots_as, Observer, Override, ResultRow, RunOptions, Runner, Shard, Sweep,
    SweepError,
};
use clap::Args;
use indicatif::ProgressBar;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Run every variant of a sweep file in batches; write DIR/results.csv and
/// DIR/results.json.
///
/// A sweep file names a base scenario and lists of parameter values
/// (`[sweep] alpha_deg = [45, 60]`, any scenario key by its dotted name).
/// Rerunning the same command resumes: variants already in
/// DIR/results.csv are skipped. For clusters, `--shard K/N` runs every
/// N-th variant from K (or K from SLURM_ARRAY_TASK_ID / JOB_COMPLETION_INDEX
/// and N from SLURM_ARRAY_TASK_COUNT / BRAIDWORM_SHARD_COUNT); join the
/// shard folders with `braidworm merge`.
///
/// Exits with code 3 (files still written) when a variant's robot FAILED its
/// health check, 2 for bad input (nothing written).
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The sweep file (TOML).
    pub sweep: PathBuf,
    /// Output folder (created if missing; resumed if it holds this sweep's results).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write DIR/plots/METRIC_vs_PARAMETER.png (or .svg: --plot-format).
    #[arg(long)]
    pub plot: bool,
    /// Image format of the plots (implies --plot): `png` (960 x 600 px) or
    /// `svg` (vector graphics).
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub plot_format: Option<PlotFormat>,
    /// Backend: `gpu`, `cpu`, or `auto` (a hardware GPU when one exists; the
    /// CPU reference instead of a software adapter such as lavapipe).
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Run shard K of N (0-based): every N-th variant starting at K. `N`
    /// alone takes K from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Most variants per batch (default: as many as the GPU's limits allow;
    /// 32 on the CPU).
    #[arg(long, value_name = "N")]
    pub batch_size: Option<usize>,
    /// Worker threads for the CPU backend (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Stop after N more variants have finished (e.g. to fit a job's time
    /// limit; rerun to go on).
    #[arg(long, value_name = "N")]
    pub max_variants: Option<usize>,
    /// Only parse and validate the sweep, print its size, write nothing.
    #[arg(long)]
    pub check: bool,
    /// Override a base scenario value by its dotted key or alias, e.g.
    /// `--set geometry.length=0.3` (repeatable): applied after the sweep
    /// file's [set], before its swept values (a swept key is refused).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Also run every variant at half its substep and write the relative
    /// error at h of each headline figure (speed, stride, slip, Q, cable
    /// tension, strand strain) as `<metric>_rel_error` columns: the
    /// Richardson estimate of a first-order error, `2 f(h/2) - f(h)`
    /// (docs/physics.md "Choosing the substep"). Doubles the cost or more.
    #[arg(long)]
    pub error_estimate: bool,
    /// Simulated duration of every variant in s (`--set
    /// solver.duration=S`; default: the sweep file's, else the base's).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
}

/// `--plot-format` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlotFormat {
    /// PNG images.
    Png,
    /// SVG vector graphics.
    Svg,
}

impl From<PlotFormat> for ImageFormat {
    fn from(f: PlotFormat) -> Self {
        match f {
            PlotFormat::Png => ImageFormat::Png,
            PlotFormat::Svg => ImageFormat::Svg,
        }
    }
}

/// The `--set` and `--duration` values of a sweep, checked.
fn overrides(args: &SweepArgs) -> anyhow::Result<Vec<Override>> {
    let mut out: Vec<Override> = parse_overrides(&args.overrides)?
        .into_iter()
        .map(|(key, value)| Override {
            option: format!("--set {key}={value}"),
            key,
            value,
        })
        .collect();
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0 && d <= 1e5) {
            return Err(UsageError(format!(
                "--duration = {d} is out of range: 0 < duration <= 1e5 s"
            ))
            .into());
        }
        out.push(Override {
            key: "solver.duration".into(),
            value: format!("{d:?}"),
            option: format!("--duration {d}"),
        });
    }
    Ok(out)
}

/// A sweep error as the CLI reports it: user input exits with code 2.
pub fn cli_error(e: SweepError) -> anyhow::Error {
    if e.is_user_input() {
        UsageError(e.to_string()).into()
    } else {
        anyhow::Error::new(e)
    }
}

/// Progress on stderr and the results written after every batch.
struct Progress<'a> {
    sweep: &'a Sweep,
    dir: &'a Path,
    shard: Option<Shard>,
    rows: BTreeMap<usize, ResultRow>,
    bar: ProgressBar,
    total_variants: usize,
    done_variants: usize,
    failed: usize,
    total_seconds: f64,
    done_seconds: f64,
    started: Instant,
}

impl Progress<'_> {
    fn message(&self) -> String {
        format!(
            "{}/{} variants, {:.1}/{:.1} robot-s simulated",
            self.done_variants, self.total_variants, self.done_seconds, self.total_seconds
        )
    }

    fn position(&self) -> u64 {
        (self.done_seconds * 1000.0).round() as u64
    }
}

impl Observer for Progress<'_> {
    fn simulated(&mut self, robot_seconds: f64) {
        self.done_seconds += robot_seconds;
        self.bar.set_position(self.position());
        self.bar.set_message(self.message());
    }

    fn skipped(&mut self, robot_seconds: f64) {
        self.total_seconds = (self.total_seconds - robot_seconds).max(self.done_seconds);
        self.bar.set_length(
            self.position()
                .max((self.total_seconds * 1000.0).round() as u64),
        );
        self.bar.set_message(self.message());
    }

    fn batch_done(&mut self, rows: Vec<ResultRow>) -> Result<(), SweepError> {
        self.done_variants += rows.len();
        self.failed += rows.iter().filter(|r| r.failure.is_some()).count();
        for row in rows {
            self.rows.insert(row.id, row);
        }
        let rows: Vec<ResultRow> = self.rows.values().cloned().collect();
        write_results(self.dir, self.sweep, &rows, self.shard)?;
        self.bar.set_message(self.message());
        Ok(())
    }
}

/// Runs `braidworm sweep`.
pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    let sweep = Sweep::load_with_overrides(&args.sweep, &overrides(&args)?).map_err(cli_error)?;
    let sweep = if args.error_estimate {
        sweep.with_error_estimate()
    } else {
        sweep
    };
    let shard =
        Shard::resolve(args.shard.as_deref(), |k| std::env::var(k).ok()).map_err(cli_error)?;
    if args.batch_size == Some(0) {
        return Err(UsageError("--batch-size 0: at least 1 variant per batch".into()).into());
    }
    let mine: Vec<usize> = (0..sweep.variants.len())
        .filter(|&id| shard.is_none_or(|s| s.contains(id)))
        .collect();
    let shard_text = shard.map_or(String::new(), |s| format!(" (shard {})", s.label()));
    if args.check {
        outln!(
            "sweep {}: {} parameters, {} combinations x repeat {} = {} variants{shard_text}: {} \
             to run here, {:.1} robot-s{}; base: {}; fingerprint {}",
            sweep.name,
            sweep.parameters.len(),
            sweep.combinations(),
            sweep.repeat,
            sweep.variants.len(),
            mine.len(),
            sweep.simulated_seconds(&mine),
            if sweep.error_estimate {
                " (each variant at h and h/2)"
            } else {
                ""
            },
            sweep.base_description(),
            sweep.fingerprint
        );
        return Ok(());
    }
    // The folder first: it is bad input, reported before anything the
    // backend says (a folder holding other results is refused before
    // anything is made). Then it is locked, so that no other sweep (or
    // shard) writes it while this one runs, and its results are read.
    read_existing(&args.out, &sweep, shard).map_err(cli_error)?;
    ensure_dir(&args.out).map_err(|e| UsageError(format!("--out: {e}")))?;
    let _lock = super::lock_out(&args.out)?;
    let existing = read_existing(&args.out, &sweep, shard).map_err(cli_error)?;
    let done: std::collections::BTreeSet<usize> = existing.iter().map(|r| r.id).collect();
    let mut pending: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|id| !done.contains(id))
        .collect();
    if let Some(n) = args.max_variants {
        pending.truncate(n);
    }
    let runner = Runner::open(args.backend.into()).map_err(cli_error)?;
    if let Some(warning) = runner.fallback_warning() {
        eprintln!("warning: {warning}");
    }
    // one line for every variant set to a substep coarser than its mesh's
    // accuracy bound (src/substep.rs), naming the first
    let coarse: Vec<(usize, braidworm::substep::SubstepChoice)> = pending
        .iter()
        .filter_map(|&id| sweep.scenario(id).ok().map(|s| (id, s)))
        .filter(|(_, s)| s.solver.substep.seconds().is_some())
        .map(|(id, s)| (id, s.substep_choice()))
        .filter(|(_, c)| c.warning().is_some())
        .collect();
    if let Some((id, choice)) = coarse.first() {
        eprintln!(
            "{} [{} of {} variants; the first is variant {id}]",
            choice.warning().unwrap_or_default(),
            coarse.len(),
            pending.len()
        );
    }
    remove_stale_temporaries(&args.out);
    remove_stale_temporaries(&args.out.join("plots"));
    write_results(&args.out, &sweep, &existing, shard).map_err(cli_error)?;
    eprintln!(
        "sweep {}: {} variants{shard_text}, {} already done, {} to run on {} ({})",
        sweep.name,
        mine.len(),
        done.len(),
        pending.len(),
        runner.backend_name(),
        runner.device()
    );
    let total_seconds = sweep.simulated_seconds(&pending);
    // on a terminal only (the line above is the log's record)
    let bar = super::progress::bar(
        "sweep",
        super::progress::ms(total_seconds),
        format!(
            "0/{} variants, 0.0/{total_seconds:.1} robot-s simulated",
            pending.len()
        ),
    );
    let mut progress = Progress {
        sweep: &sweep,
        dir: &args.out,
        shard,
        rows: existing.into_iter().map(|r| (r.id, r)).collect(),
        bar,
        total_variants: pending.len(),
        done_variants: 0,
        failed: 0,
        total_seconds,
        done_seconds: 0.0,
        started: Instant::now(),
    };
    progress.bar.set_message(progress.message());
    let options = RunOptions {
        batch_size: args.batch_size,
        threads: args.threads,
    };
    let outcome = runner.run(&sweep, &pending, &options, &mut progress);
    progress.bar.finish_and_clear();
    outcome.map_err(cli_error)?;
    let wall = progress.started.elapsed().as_secs_f64();
    let all_failed = progress
        .rows
        .values()
        .filter(|r| r.failure.is_some())
        .count();
    outln!(
        "sweep {}: ran {} variants ({} failed) in {:.1} s wall on {}: {:.2} variants/s, \
         {:.2} robot-s per wall-s; {} of {} variants{shard_text} done",
        sweep.name,
        progress.done_variants,
        progress.failed,
        wall,
        runner.backend_name(),
        progress.done_variants as f64 / wall.max(1e-9),
        progress.done_seconds / wall.max(1e-9),
        progress.rows.len(),
        mine.len(),
    );
    if all_failed > 0 {
        for row in progress
            .rows
            .values()
            .filter(|r| r.failure.is_some())
            .take(10)
        {
            if let Some(f) = &row.failure {
                outln!(
                    "  variant {} ({}) failed: {} at t = {:.3} s: {}",
                    row.id,
                    sweep.describe(row.id),
                    f.check,
                    f.time,
                    f.detail
                );
            }
        }
    }
    outln!(
        "wrote {}/{RESULTS_CSV} and {RESULTS_JSON}",
        args.out.display()
    );
    let progress_rows = progress.rows.len();
    if args.plot || args.plot_format.is_some() {
        let rows: Vec<ResultRow> = progress.rows.into_values().collect();
        let format = args.plot_format.map_or(ImageFormat::Png, ImageFormat::from);
        let plots = write_plots_as(&sweep, &rows, &args.out, format).map_err(cli_error)?;
        outln!(
            "wrote {} plots to {}/plots/",
            plots.len(),
            args.out.display()
        );
    }
    if all_failed > 0 {
        return Err(super::RobotFailed(format!(
            "{all_failed} of {} variants{shard_text} in {}/{RESULTS_CSV} FAILED their health \
             check (outputs written; exit code 3)",
            progress_rows,
            args.out.display()
        ))
        .into());
    }
    Ok(())
}
