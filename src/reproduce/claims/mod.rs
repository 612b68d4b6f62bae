//! The paper's nine claims (issue 8) as data. Each claim is a
//! [`ClaimSpec`]: `measure` runs its batch (the only part that simulates)
//! and returns its typed `Numbers`; `judge` is the explicit criterion on
//! those numbers alone (a [`Verdict`]: holds, does not hold or uncertain,
//! and the parts of the criterion with the numbers they compare, each with
//! the numerical error band of its value, [`uncertainty`]); `describe`
//! turns numbers and
//! verdict into the report's prose; `plot` draws its figures from the
//! numbers. `claims.json` keeps every claim's numbers beside its verdict, so
//! a run can be judged again offline ([`judge_value`]).
//!
//! - [`claim1`] … [`claim9`]: one file per claim, its tolerance constants
//!   beside its criterion.
//! - [`fig12`], [`fig13`]: the figures whose runs feed claims 9 and 6.
//! - [`uncertainty`]: the relative error of the measured quantities and
//!   its propagation into each check's margin.

pub mod claim1;
pub mod claim2;
pub mod claim3;
pub mod claim4;
pub mod claim5;
pub mod claim6;
pub mod claim7;
pub mod claim8;
pub mod claim9;
pub mod fig12;
pub mod fig13;
pub mod uncertainty;

pub use claim1::{Claim1, REVERSAL_TOLERANCE};
pub use claim2::{
    Claim2, FRICTION_FLAT_FROM, FRICTION_FLAT_TOLERANCE, SETTLED_FRACTION,
    SETTLING_DIFFERENCE_CYCLES,
};
pub use claim3::{Claim3, WAVES_SPEEDUP_TOLERANCE};
pub use claim4::Claim4;
pub use claim5::{Claim5, Q_RISE_TOLERANCE};
pub use claim6::{Claim6, EQ12_TOLERANCE, QUILLIN_OVERESTIMATE};
pub use claim7::Claim7;
pub use claim8::{Claim8, SCALE_TOLERANCE};
pub use claim9::{Claim9, TENSION_RISE_TOLERANCE};
pub use uncertainty::{
    SPEED_RELATIVE_UNCERTAINTY, STRAIN_RELATIVE_UNCERTAINTY, TENSION_RELATIVE_UNCERTAINTY,
};

use super::batch::{self, duration_for, Outcome};
use super::quasi_static::StrainPoint;
use super::{figures, Claim, Mode, Options, ReproduceError, Result};
use crate::scenario::{Scenario, PROTOTYPE_TOML};
use crate::sim::Device;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// File name of Fig. 11 in the report folder.
pub const FIG11: &str = "fig11_cam_waveforms.png";

/// One claim: what it measures, how it is judged, how it reads.
pub trait ClaimSpec {
    /// 1 to 9, as numbered in issue 8.
    const ID: u32;
    /// What the progress line says while the claim runs.
    const STEP: &'static str;
    /// What the claim measures (stored in `claims.json`).
    type Numbers: Serialize + DeserializeOwned;
    /// Runs the claim's simulations and collects its numbers.
    fn measure(ctx: &mut Context) -> Result<Self::Numbers>;
    /// The criterion: whether the claim holds by its numbers alone, and the
    /// numbers that decide it.
    fn judge(numbers: &Self::Numbers) -> Verdict;
    /// The report's words on the claim.
    fn describe(numbers: &Self::Numbers, verdict: &Verdict) -> Description;
    /// Draws the claim's figures into `out`; returns their file names.
    fn plot(_numbers: &Self::Numbers, _out: &Path) -> Result<Vec<String>> {
        Ok(Vec::new())
    }
}

/// The outcome of a claim, or of one part of its criterion.
///
/// `claims.json` writes it as `"holds"`, `"does_not_hold"` or
/// `"uncertain"`; files written before the error bands, whose verdict is a
/// boolean, still read (`true` = holds, `false` = does not hold).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", from = "FindingRepr")]
pub enum Finding {
    /// Every part passed by more than its error band.
    Holds,
    /// A part failed by more than its error band.
    DoesNotHold,
    /// No part failed clearly, but one lies within its error band of its
    /// bound: the numbers cannot decide.
    Uncertain,
}

/// What `claims.json` may hold for a [`Finding`].
#[derive(Deserialize)]
#[serde(untagged)]
enum FindingRepr {
    /// A verdict of a file written before the error bands.
    Boolean(bool),
    /// A three-way outcome.
    Named(NamedFinding),
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum NamedFinding {
    Holds,
    DoesNotHold,
    Uncertain,
}

impl From<FindingRepr> for Finding {
    fn from(r: FindingRepr) -> Self {
        match r {
            FindingRepr::Boolean(true) | FindingRepr::Named(NamedFinding::Holds) => Finding::Holds,
            FindingRepr::Boolean(false) | FindingRepr::Named(NamedFinding::DoesNotHold) => {
                Finding::DoesNotHold
            }
            FindingRepr::Named(NamedFinding::Uncertain) => Finding::Uncertain,
        }
    }
}

impl Finding {
    /// `holds`, `does not hold` or `uncertain`.
    pub fn label(self) -> &'static str {
        match self {
            Finding::Holds => "holds",
            Finding::DoesNotHold => "does not hold",
            Finding::Uncertain => "uncertain",
        }
    }
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// The verdict of a claim's criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Does not hold when a check fails by more than its margin; uncertain
    /// when none does but one lies within its margin of its bound; holds
    /// otherwise.
    pub outcome: Finding,
    /// The parts of the criterion, in the order the criterion states them.
    pub checks: Vec<Check>,
}

/// How a check compares its `value` with its `bound`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Comparison {
    /// `value < bound`.
    Below,
    /// `value <= bound`.
    AtMost,
    /// `value > bound`.
    Above,
    /// `value >= bound`.
    AtLeast,
}

impl Comparison {
    /// Whether `value` passes against `bound` (NaN never does).
    pub fn passes(self, value: f64, bound: f64) -> bool {
        match self {
            Comparison::Below => value < bound,
            Comparison::AtMost => value <= bound,
            Comparison::Above => value > bound,
            Comparison::AtLeast => value >= bound,
        }
    }

    /// How far `value` lies on the passing side of `bound` (negative on
    /// the failing side; NaN if either is).
    pub fn slack(self, value: f64, bound: f64) -> f64 {
        match self {
            Comparison::Below | Comparison::AtMost => bound - value,
            Comparison::Above | Comparison::AtLeast => value - bound,
        }
    }

    /// `<`, `<=`, `>`, `>=`.
    pub fn symbol(self) -> &'static str {
        match self {
            Comparison::Below => "<",
            Comparison::AtMost => "<=",
            Comparison::Above => ">",
            Comparison::AtLeast => ">=",
        }
    }
}

/// One part of a criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// Its name (`healthy`, `mirror`, …; unique within the claim).
    pub name: String,
    /// Whether it passed at face value (`value` against `bound`, ignoring
    /// `margin`).
    pub passed: bool,
    /// The measured quantity it compares, where it compares one number
    /// (units as the claim's criterion states them).
    pub value: Option<f64>,
    /// The bound `value` is compared with.
    pub bound: Option<f64>,
    /// How `value` is compared with `bound` (absent in files written before
    /// the error bands).
    #[serde(default)]
    pub comparison: Option<Comparison>,
    /// The numerical uncertainty of `value - bound` (the units of `value`;
    /// where the bound is measured too, its error is in it): the error band
    /// of the claim's settings propagated into this part
    /// ([`uncertainty`]). Absent where the part compares no number or its
    /// error is not known.
    #[serde(default)]
    pub margin: Option<f64>,
    /// Whether `value` lies within `margin` of `bound`: the part could go
    /// either way within the numbers' error.
    #[serde(default)]
    pub uncertain: bool,
}

impl Check {
    /// A part that compares no single number (health, say): never
    /// uncertain.
    pub fn flag(name: &str, passed: bool) -> Self {
        Check {
            name: name.to_string(),
            passed,
            value: None,
            bound: None,
            comparison: None,
            margin: None,
            uncertain: false,
        }
    }

    /// A part that compares `value` with `bound` by `comparison`, where
    /// `value - bound` is known to within `margin` (a margin that is not a
    /// positive finite number is no band: the part is never uncertain).
    pub fn compare(
        name: &str,
        value: f64,
        comparison: Comparison,
        bound: f64,
        margin: f64,
    ) -> Self {
        let margin = (margin.is_finite() && margin > 0.0).then_some(margin);
        let slack = comparison.slack(value, bound);
        Check {
            name: name.to_string(),
            passed: comparison.passes(value, bound),
            value: Some(value),
            bound: Some(bound),
            comparison: Some(comparison),
            margin,
            uncertain: margin.is_some_and(|m| slack.abs() <= m),
        }
    }

    /// A part that asks every one of `parts` to pass (a sequence that must
    /// rise at every step, say): it passed if every part did, and it
    /// reports the part nearest to failing — one that fails clearly, else
    /// one within its band, else the one with the least slack in units of
    /// its margin — so it is uncertain exactly when no part fails clearly
    /// and one is within its band. No parts: passed, comparing nothing.
    pub fn every(name: &str, parts: Vec<Check>) -> Self {
        let rank = |c: &Check| match c.outcome() {
            Finding::DoesNotHold => 0,
            Finding::Uncertain => 1,
            Finding::Holds => 2,
        };
        let score = |c: &Check| {
            let slack = match (c.comparison, c.value, c.bound) {
                (Some(k), Some(v), Some(b)) => k.slack(v, b),
                _ => f64::NAN,
            };
            let s = slack / c.margin.unwrap_or(1.0);
            if s.is_nan() {
                f64::NEG_INFINITY
            } else {
                s
            }
        };
        let passed = parts.iter().all(|c| c.passed);
        let worst = parts
            .into_iter()
            .min_by(|a, b| rank(a).cmp(&rank(b)).then(score(a).total_cmp(&score(b))));
        match worst {
            Some(w) => Check {
                name: name.to_string(),
                passed,
                ..w
            },
            None => Check::flag(name, true),
        }
    }

    /// Holds (passed beyond its band), does not hold (failed beyond it) or
    /// uncertain (within it).
    pub fn outcome(&self) -> Finding {
        if self.uncertain {
            Finding::Uncertain
        } else if self.passed {
            Finding::Holds
        } else {
            Finding::DoesNotHold
        }
    }

    /// `name: value ± margin (>= bound)` in words, with `f` formatting the
    /// numbers (a flag: its name and whether it passed).
    pub fn describe(&self, f: impl Fn(f64) -> String) -> String {
        match (self.value, self.bound) {
            (Some(v), Some(b)) => {
                let band = self
                    .margin
                    .map_or(String::new(), |m| format!(" ± {}", f(m)));
                let cmp = self.comparison.map_or("vs", Comparison::symbol);
                format!(
                    "{}: {}{band}, {cmp} {} ({})",
                    self.name,
                    f(v),
                    f(b),
                    self.outcome()
                )
            }
            _ => format!("{}: {}", self.name, self.outcome()),
        }
    }
}

impl Verdict {
    /// Does not hold when a check fails clearly, uncertain when none does
    /// but one is within its band, holds otherwise.
    pub fn from_checks(checks: Vec<Check>) -> Self {
        let outcomes: Vec<Finding> = checks.iter().map(Check::outcome).collect();
        let outcome = if outcomes.contains(&Finding::DoesNotHold) {
            Finding::DoesNotHold
        } else if outcomes.contains(&Finding::Uncertain) {
            Finding::Uncertain
        } else {
            Finding::Holds
        };
        Verdict { outcome, checks }
    }

    /// Whether the claim holds beyond its error band.
    pub fn holds(&self) -> bool {
        self.outcome == Finding::Holds
    }

    /// Whether every check passed at face value (ignoring the error band).
    pub fn all_passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }

    /// The check called `name`.
    ///
    /// # Panics
    /// If the claim has no such check (a programming error).
    pub fn check(&self, name: &str) -> &Check {
        self.checks
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("no check {name}"))
    }

    /// Whether the check called `name` passed at face value (false if
    /// there is none).
    pub fn passed(&self, name: &str) -> bool {
        self.checks.iter().any(|c| c.name == name && c.passed)
    }

    /// One line on the checks within their error band (`None` if none):
    /// what `reason` says of an uncertain claim.
    pub fn uncertain_reason(&self, f: impl Fn(f64) -> String) -> Option<String> {
        let within: Vec<String> = self
            .checks
            .iter()
            .filter(|c| c.uncertain)
            .map(|c| c.describe(&f))
            .collect();
        (!within.is_empty()).then(|| {
            format!(
                "within the numerical error band, so undecided: {}",
                within.join("; ")
            )
        })
    }
}

/// The report's words on one claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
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
    /// The criterion in words.
    pub criterion: String,
    /// The measured numbers in words, for the table, each with its ± band.
    pub headline: String,
    /// The numerical error band of the numbers and where it comes from
    /// (one line).
    pub error_band: String,
    /// Why it holds or does not (one line).
    pub reason: String,
    /// Figures of other steps that belong to this claim (file names).
    pub figures: Vec<String>,
    /// Notes for the report, one line each.
    pub notes: Vec<String>,
}

/// A robot's failed health check, as `claims.json` records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthFailure {
    /// Which check failed: `non-finite` or `overstretch`.
    pub check: String,
    /// Simulated time of the first failing frame, s.
    pub time_s: f64,
}

/// State shared by the claims of one run.
pub struct Context {
    /// Output folder.
    pub out: PathBuf,
    /// Options.
    pub options: Options,
    /// The backend, opened once (device and compiled kernels shared by
    /// every batch).
    pub backend: Device,
    /// Device that stepped the last batch.
    pub device: String,
    /// Figures written so far.
    pub figures: Vec<String>,
    /// Notes for the report.
    pub notes: Vec<String>,
    /// Fig. 12 points (also claim 9's strain).
    strain_points: Vec<StrainPoint>,
    /// The segmented prototype's run (claim 5), reused by claim 6.
    prototype_run: Option<Outcome>,
    /// The 2-D segmented robot's run (Fig. 13), reused by claim 6.
    segmented_run: Option<Outcome>,
}

impl Context {
    /// A context writing into `out`, with the backend of `options` opened.
    pub fn new(out: &Path, options: Options) -> Result<Self> {
        let backend = Device::open(options.backend)?;
        let mut notes = Vec::new();
        if let Some(w) = backend.fallback_warning() {
            notes.push(w.to_string());
        }
        Ok(Context {
            out: out.to_path_buf(),
            options,
            backend,
            device: String::new(),
            figures: Vec::new(),
            notes,
            strain_points: Vec::new(),
            prototype_run: None,
            segmented_run: None,
        })
    }

    fn quick(&self) -> bool {
        self.options.mode == Mode::Quick
    }

    /// Steady cycles measured after the one warm-up cycle.
    fn steady_cycles(&self) -> u32 {
        if self.quick() {
            2
        } else {
            3
        }
    }

    /// Actuators of the prototype.
    pub fn base_actuators(&self) -> usize {
        10
    }

    /// Overrides that shrink the prototype in quick mode.
    fn prototype_size(&self) -> Vec<(String, String)> {
        let mut v = vec![("solver.warmup_cycles".to_string(), "1".to_string())];
        if self.quick() {
            for (k, val) in [
                ("geometry.strands_per_family", "8"),
                ("solver.substep", "2.5e-4"),
            ] {
                v.push((k.to_string(), val.to_string()));
            }
        }
        v
    }

    /// The prototype (shrunk in quick mode) with `extra` overrides.
    fn prototype(&self, extra: &[(&str, String)]) -> Result<Scenario> {
        let mut overrides = self.prototype_size();
        overrides.extend(extra.iter().map(|(k, v)| (k.to_string(), v.clone())));
        Ok(Scenario::from_toml_with_overrides(
            PROTOTYPE_TOML,
            "prototype.toml",
            &overrides,
        )?)
    }

    /// Runs `scenarios` for warm-up + steady cycles of the slowest one.
    fn run(&mut self, scenarios: &[Scenario]) -> Result<Vec<Outcome>> {
        let duration = duration_for(scenarios, 1 + self.steady_cycles())?;
        self.run_for(scenarios, duration)
    }

    fn run_for(&mut self, scenarios: &[Scenario], duration: f64) -> Result<Vec<Outcome>> {
        let (outcomes, device) = batch::run(scenarios, duration, &self.backend, &self.options)?;
        self.device = device;
        Ok(outcomes)
    }

    /// Records a figure written into the output folder.
    fn figure(&mut self, name: &str) {
        self.figures.push(name.to_string());
    }

    fn path(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }
}

/// `health check failed` per outcome.
fn failed(outcomes: &[Outcome]) -> Vec<bool> {
    outcomes
        .iter()
        .map(|o| o.summary.failure.is_some())
        .collect()
}

/// The failed health check per outcome (`None` where healthy).
fn failures(outcomes: &[Outcome]) -> Vec<Option<HealthFailure>> {
    outcomes
        .iter()
        .map(|o| {
            o.summary.failure.as_ref().map(|f| HealthFailure {
                check: f.check.clone(),
                time_s: f.time,
            })
        })
        .collect()
}

/// The criterion's first part: no robot failed its health check.
fn healthy(failed: &[bool]) -> Check {
    Check::flag("healthy", !failed.iter().any(|&f| f))
}

/// A one-line note on failed robots, if any: `labels`, `failed` and
/// `failures` run in step (a missing detail reads as no detail).
fn failure_reason(
    labels: &[String],
    failed: &[bool],
    failures: &[Option<HealthFailure>],
) -> Option<String> {
    let bad: Vec<String> = labels
        .iter()
        .zip(failed)
        .enumerate()
        .filter(|(_, (_, &f))| f)
        .map(
            |(i, (l, _))| match failures.get(i).and_then(Option::as_ref) {
                Some(f) => format!(
                    "{l} failed its health check ({}) at t = {:.2} s",
                    f.check, f.time_s
                ),
                None => format!("{l} failed its health check"),
            },
        )
        .collect();
    (!bad.is_empty()).then(|| bad.join("; "))
}

fn speeds(outcomes: &[Outcome]) -> Vec<f64> {
    outcomes.iter().map(|o| o.summary.speed_m_per_s).collect()
}

/// mm/s with 2 decimals.
fn mm(v: f64) -> String {
    format!("{:.2}", 1000.0 * v)
}

/// `v ± rel |v|` in mm/s with 2 decimals.
fn mm_pm(v: f64, rel: f64) -> String {
    format!("{} ± {}", mm(v), mm(uncertainty::of_value(v, rel)))
}

/// Three significant digits (a check's numbers, in the criterion's units).
pub(crate) fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

fn list(values: &[f64], f: impl Fn(f64) -> String) -> String {
    values.iter().map(|&v| f(v)).collect::<Vec<_>>().join(", ")
}

/// The check `name` that `v` rises (`Comparison::Above`) or falls
/// (`Comparison::Below`) strictly at every step, each value with relative
/// uncertainty `rel`: every step `v[i+1] - v[i]` against 0, its margin the
/// two values' errors in quadrature.
fn monotone(name: &str, v: &[f64], direction: Comparison, rel: f64) -> Check {
    Check::every(
        name,
        v.windows(2)
            .map(|w| {
                Check::compare(
                    name,
                    w[1] - w[0],
                    direction,
                    0.0,
                    uncertainty::of_difference(w[0], w[1], rel),
                )
            })
            .collect(),
    )
}

/// `(x, scale * y)` points of two series in step.
fn points(x: &[f64], y: &[f64], scale: f64) -> Vec<(f64, f64)> {
    x.iter().zip(y).map(|(x, y)| (*x, scale * y)).collect()
}

/// Runs, judges, plots and describes claim `C`.
fn run_claim<C: ClaimSpec>(ctx: &mut Context, progress: &mut dyn FnMut(&str)) -> Result<Claim> {
    progress(&format!("claim {}: {}", C::ID, C::STEP));
    let numbers = C::measure(ctx)?;
    let verdict = C::judge(&numbers);
    let mut figures = C::plot(&numbers, &ctx.out)?;
    for f in &figures {
        ctx.figure(f);
    }
    let d = C::describe(&numbers, &verdict);
    ctx.notes.extend(d.notes);
    figures.extend(d.figures);
    let reason = match verdict.uncertain_reason(sig) {
        Some(why) if verdict.outcome == Finding::Uncertain => format!("{why}; {}", d.reason),
        _ => d.reason,
    };
    Ok(Claim {
        id: C::ID,
        title: d.title,
        scenario: d.scenario,
        parameter: d.parameter,
        values: d.values,
        method: d.method,
        criterion: d.criterion,
        numbers: serde_json::to_value(&numbers)?,
        headline: d.headline,
        error_band: d.error_band,
        verdict: verdict.outcome,
        checks: verdict.checks,
        reason,
        figures,
    })
}

/// Runs every claim and figure; the claims in order 1 to 9.
pub fn run_all(ctx: &mut Context, progress: &mut dyn FnMut(&str)) -> Result<Vec<Claim>> {
    progress("Fig. 11: cam waveforms");
    figures::fig11(&ctx.path(FIG11))?;
    ctx.figure(FIG11);
    progress("Fig. 12: quasi-static strain of simulated meshes");
    fig12::run(ctx)?;
    let mut claims = vec![
        run_claim::<Claim1>(ctx, progress)?,
        run_claim::<Claim2>(ctx, progress)?,
        run_claim::<Claim3>(ctx, progress)?,
        run_claim::<Claim4>(ctx, progress)?,
        run_claim::<Claim5>(ctx, progress)?,
    ];
    progress("Fig. 13: a point of the segmented robot and of the continuous mesh");
    fig13::run(ctx)?;
    claims.push(run_claim::<Claim6>(ctx, progress)?);
    claims.push(run_claim::<Claim7>(ctx, progress)?);
    claims.push(run_claim::<Claim8>(ctx, progress)?);
    claims.push(run_claim::<Claim9>(ctx, progress)?);
    Ok(claims)
}

/// Judges claim `C` on numbers read back from `claims.json`.
fn judge_as<C: ClaimSpec>(numbers: &serde_json::Value) -> Result<Verdict> {
    Ok(C::judge(&C::Numbers::deserialize(numbers)?))
}

/// Judges claim `id` again from its `numbers` as `claims.json` stores them
/// (no simulation): the verdict the run reported, unless the criterion or
/// its error band changed since.
pub fn judge_value(id: u32, numbers: &serde_json::Value) -> Result<Verdict> {
    match id {
        1 => judge_as::<Claim1>(numbers),
        2 => judge_as::<Claim2>(numbers),
        3 => judge_as::<Claim3>(numbers),
        4 => judge_as::<Claim4>(numbers),
        5 => judge_as::<Claim5>(numbers),
        6 => judge_as::<Claim6>(numbers),
        7 => judge_as::<Claim7>(numbers),
        8 => judge_as::<Claim8>(numbers),
        9 => judge_as::<Claim9>(numbers),
        other => Err(ReproduceError::UnknownClaim(other)),
    }
}
