//! Reproduces the paper (Boxerbaum, Chiel & Quinn): its figures and each of
//! its testable claims, measured by batch simulation (`braidworm reproduce`).
//!
//! Every claim is one small batch of robots ([`batch`]) whose summaries
//! ([`crate::metrics::Summary`]) and frame samples give the claim's typed
//! numbers; a criterion written in the code (a pure function of those
//! numbers, quoted in the report) turns them into a verdict, and
//! `claims.json` keeps the numbers beside it so that a run can be judged
//! again offline ([`claims::judge_value`]). Nothing is forced to hold: a
//! claim the physics does not bear out is reported as not holding, with its
//! numbers and a one-line reason; one whose verdict would flip within the
//! numerical error band of its numbers ([`claims::uncertainty`]) is
//! reported as uncertain.
//!
//! - [`batch`]: runs a list of scenarios, grouped by substep, on a backend.
//! - [`quasi_static`]: the axial strain of a free mesh contracted slowly
//!   (the simulated points of Fig. 12, compared with eq. 8).
//! - [`scale`]: a scenario scaled by a geometric factor (claim 8).
//! - [`claims`]: the nine claims (one file each: measure, judge, describe,
//!   plot) and the runs of Figs. 12 and 13.
//! - [`figures`]: Figs. 11–13 and the sweep plots.
//! - [`report`]: `report.md` and `claims.json`.
//!
//! `Mode::Quick` coarsens the meshes (8 strands per family instead of 16,
//! twice the substep) and runs two steady cycles after the warm-up;
//! `Mode::Full` runs the prototype-size robots for three steady cycles.

pub mod batch;
pub mod claims;
pub mod figures;
pub mod quasi_static;
pub mod report;
pub mod scale;

use crate::gpu::GpuError;
use crate::sim::Backend;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// The 1 cm SMA worm of the paper's section IV.A (claim 8), embedded at
/// compile time.
pub const SMA_1CM_TOML: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/scenarios/sma_1cm.toml"
));

/// What a quick run's verdicts are worth, in one line (the CLI prints it
/// after a quick run; `report.md` says it too).
pub const QUICK_CAVEAT: &str = "--quick runs coarse meshes (8 strands per family, twice the \
     substep, two steady cycles): a verdict can differ from the full run's (`braidworm \
     reproduce` without --quick decides)";

/// Errors of a reproduction run.
#[derive(Debug, Error)]
pub enum ReproduceError {
    /// A scenario of a claim is invalid, or a file could not be written.
    #[error(transparent)]
    Library(#[from] crate::Error),
    /// The GPU failed.
    #[error("GPU: {0}")]
    Gpu(#[from] GpuError),
    /// JSON encoding or decoding failed.
    #[error("claims.json: {0}")]
    Json(#[from] serde_json::Error),
    /// A claim number outside 1 to 9.
    #[error("there is no claim {0} (the claims are numbered 1 to 9)")]
    UnknownClaim(u32),
}

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, ReproduceError>;

/// Quick (small meshes, short runs) or full (prototype-size robots).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Small meshes and one steady cycle (the test suite runs it).
    Quick,
    /// Prototype-size robots, three steady cycles.
    Full,
}

/// Options of a run.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Quick or full.
    pub mode: Mode,
    /// Backend of every batch.
    pub backend: Backend,
    /// CPU worker threads (0 = all cores).
    pub threads: usize,
}

/// One claim of the paper, tested (an entry of `claims.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Claim {
    /// 1 to 9, as numbered in issue 8.
    pub id: u32,
    /// The claim in a few words.
    pub title: String,
    /// Scenario(s) the batch is made of.
    pub scenario: String,
    /// The swept parameter.
    pub parameter: String,
    /// Its values.
    pub values: String,
    /// How the numbers are obtained (one or two sentences).
    pub method: String,
    /// The criterion that decides the verdict from `numbers`.
    pub criterion: String,
    /// The measured numbers: the claim's `Numbers` (e.g.
    /// [`claims::claim1::Numbers`]; named scalars and arrays, SI units in
    /// the names).
    pub numbers: serde_json::Value,
    /// The measured numbers in words, for the table, each with its ± band.
    pub headline: String,
    /// The numerical error band of the numbers and where it comes from
    /// (absent in files written before the error bands).
    #[serde(default)]
    pub error_band: String,
    /// Holds, does not hold or uncertain by the criterion and the error
    /// band (a boolean in files written before the error bands, read as
    /// holds or does not hold).
    pub verdict: claims::Finding,
    /// The parts of the criterion, each passed or not, with the numbers
    /// they compare and their margins.
    pub checks: Vec<claims::Check>,
    /// Why it holds, does not or is uncertain (one line).
    pub reason: String,
    /// PNGs of this claim (file names in the report folder).
    pub figures: Vec<String>,
}

/// Everything a run produced (`claims.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    /// Quick or full.
    pub mode: Mode,
    /// Backend that stepped the batches (`cpu` or `gpu`) and device.
    pub device: String,
    /// Wall time of the run, s.
    pub wall_time_s: f64,
    /// The claims, in order.
    pub claims: Vec<Claim>,
    /// Every figure written (file names).
    pub figures: Vec<String>,
    /// Notes on the run (fallbacks, scaled keys), one line each.
    pub notes: Vec<String>,
}

/// Runs every claim, draws every figure and writes `out/report.md`,
/// `out/claims.json` and the PNGs. `progress` receives one line per step.
pub fn reproduce(out: &Path, options: &Options, progress: &mut dyn FnMut(&str)) -> Result<Report> {
    let start = std::time::Instant::now();
    crate::output::ensure_dir(out)?;
    let mut context = claims::Context::new(out, *options)?;
    if let Some(w) = context.backend.fallback_warning() {
        progress(&format!("warning: {w}"));
    }
    let claims = claims::run_all(&mut context, progress)?;
    let report = Report {
        mode: options.mode,
        device: context.device.clone(),
        wall_time_s: start.elapsed().as_secs_f64(),
        claims,
        figures: context.figures.clone(),
        notes: context.notes.clone(),
    };
    report::write(out, &report)?;
    Ok(report)
}
