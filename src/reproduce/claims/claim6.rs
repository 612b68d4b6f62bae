//! Claim 6: Quillin's model with the designed stride overestimates the
//! segmented robot; eq. (12) with the fitted Q fits it. Judged on the runs
//! of Fig. 13 (the segmented 2-D robot) and claim 5 (the prototype).

use super::fig13::FIG13;
use super::uncertainty::{self, percent, SPEED_RELATIVE_UNCERTAINTY};
use super::{
    failed, failure_reason, failures, healthy, list, mm, speeds, Check, ClaimSpec, Comparison,
    Context, Description, HealthFailure, Verdict,
};
use crate::reproduce::batch::Outcome;
use crate::reproduce::Result;
use serde::{Deserialize, Serialize};

/// Quillin's no-slip model must exceed the measured speed by at least this fraction.
pub const QUILLIN_OVERESTIMATE: f64 = 0.10;
/// Eq. (12) with the fitted Q matches the measured speed within this fraction.
pub const EQ12_TOLERANCE: f64 = 0.10;

/// The two models against the segmented robots' runs.
pub struct Claim6;

/// What claim 6 measured, one entry per robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// The robots compared.
    pub robot: Vec<String>,
    /// Steady speed of the centre of mass, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Quillin's speed (eq. 1) from the designed stride `lambda <eps>`, m/s.
    pub quillin_speed_m_per_s: Vec<f64>,
    /// Mean speed of eq. (12) with Q fitted to the tracked point, m/s.
    pub eq12_speed_m_per_s: Vec<f64>,
    /// The fitted strain loss Q, -.
    pub fitted_q: Vec<f64>,
    /// RMS error of eq. (12) with the fitted Q on the point's path, m.
    pub rms_eq12_m: Vec<f64>,
    /// RMS error of Q = 0 (best offset) on the point's path, m.
    pub rms_q0_m: Vec<f64>,
    /// Whether each robot failed its health check.
    pub failed: Vec<bool>,
    /// Each robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
}

impl ClaimSpec for Claim6 {
    const ID: u32 = 6;
    const STEP: &'static str = "Quillin's model and eq. (12)";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let mut runs = Vec::new();
        let mut names = Vec::new();
        if let Some(o) = ctx.segmented_run.clone() {
            runs.push(o);
            names.push("segmented_2d".to_string());
        }
        if let Some(o) = ctx.prototype_run.clone() {
            runs.push(o);
            names.push(format!("prototype ({} actuators)", ctx.base_actuators()));
        }
        let fits = runs
            .iter()
            .map(Outcome::point_fit)
            .collect::<Result<Vec<_>>>()?;
        Ok(Numbers {
            robot: names,
            speed_m_per_s: speeds(&runs),
            quillin_speed_m_per_s: fits.iter().map(|f| f.quillin_speed).collect(),
            eq12_speed_m_per_s: fits.iter().map(|f| f.eq12_speed).collect(),
            fitted_q: fits.iter().map(|f| f.q).collect(),
            rms_eq12_m: fits.iter().map(|f| f.rms_fit).collect(),
            rms_q0_m: fits.iter().map(|f| f.rms_ideal).collect(),
            failed: failed(&runs),
            failures: failures(&runs),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let v = &n.speed_m_per_s;
        let robots = 0..v.len();
        let complete = [
            &n.quillin_speed_m_per_s,
            &n.eq12_speed_m_per_s,
            &n.rms_eq12_m,
            &n.rms_q0_m,
        ]
        .iter()
        .all(|x| x.len() == v.len());
        let u = SPEED_RELATIVE_UNCERTAINTY;
        // the part `name` for every robot (failed when the lists do not match)
        let all = |name: &str, part: &dyn Fn(usize) -> Check| {
            if complete {
                Check::every(name, robots.clone().map(part).collect())
            } else {
                Check::flag(name, false)
            }
        };
        Verdict::from_checks(vec![
            Check::flag("robots", !v.is_empty()),
            healthy(&n.failed),
            // Quillin's speed is the designed stride over the cycle time
            // (analytic): the bound (1 + m) v carries v's error alone
            all("quillin_overestimates", &|i| {
                let bound = (1.0 + QUILLIN_OVERESTIMATE) * v[i];
                Check::compare(
                    "quillin_overestimates",
                    n.quillin_speed_m_per_s[i],
                    Comparison::AtLeast,
                    bound,
                    uncertainty::of_value(bound, u),
                )
            }),
            // eq. (12)'s mean speed is the fitted path's, as uncertain as the
            // measured one: a ratio of two speeds
            all("eq12_speed", &|i| {
                let (fit, x) = (n.eq12_speed_m_per_s[i], v[i]);
                Check::compare(
                    "eq12_speed",
                    (fit / x - 1.0).abs(),
                    Comparison::AtMost,
                    EQ12_TOLERANCE,
                    uncertainty::of_ratio(fit, x, u),
                )
            }),
            // the residuals are lengths on the path of a point whose travel
            // carries the speed's relative error: taken to carry it too
            all("eq12_path", &|i| {
                Check::compare(
                    "eq12_path",
                    n.rms_eq12_m[i],
                    Comparison::Below,
                    n.rms_q0_m[i],
                    uncertainty::of_difference(n.rms_eq12_m[i], n.rms_q0_m[i], u),
                )
            }),
        ])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let v = &n.speed_m_per_s;
        let (quillin, eq12) = (&n.quillin_speed_m_per_s, &n.eq12_speed_m_per_s);
        let reason = failure_reason(&n.robot, &n.failed, &n.failures).unwrap_or_else(|| {
            if verdict.all_passed() {
                format!(
                    "Quillin's no-slip model gives {} mm/s against measured {} mm/s; eq. (12) with the fitted Q gives {} mm/s",
                    list(quillin, mm),
                    list(v, mm),
                    list(eq12, mm)
                )
            } else if !verdict.passed("quillin_overestimates") {
                "Quillin's no-slip model did not overestimate the speed by the margin".into()
            } else if !verdict.passed("eq12_speed") {
                "eq. (12) with Q fitted to the tracked point missed the centre of mass's speed"
                    .into()
            } else {
                "eq. (12) with the fitted Q did not follow the point's path better than Q = 0"
                    .into()
            }
        });
        Description {
            title: "Quillin's model with the designed stride overestimates the segmented robot; eq. (12) with the fitted Q fits it".into(),
            scenario: n.robot.join("; "),
            parameter: "(model compared)".into(),
            values: "Quillin (eq. 1) with stride lambda <eps>; eq. (12) with Q fitted to the tracked point".into(),
            method: "the tracked point's path over the steady cycles fitted by least squares with eq. (12) (Q and an offset); Quillin's speed = designed stride / cycle time; both against the centre of mass's measured speed".into(),
            criterion: format!(
                "all robots healthy; for every robot: v_Quillin >= (1 + {QUILLIN_OVERESTIMATE}) v; |v_eq12 / v - 1| <= {EQ12_TOLERANCE}; RMS path error of eq. (12) < that of Q = 0"
            ),
            headline: format!(
                "measured {} mm/s ({band} each); Quillin {} mm/s (analytic); eq. (12) {} mm/s ({band} each) (Q {})",
                list(v, mm),
                list(quillin, mm),
                list(eq12, mm),
                list(&n.fitted_q, |x| format!("{x:.3}")),
                band = percent(SPEED_RELATIVE_UNCERTAINTY)
            ),
            error_band: format!(
                "measured and fitted speeds and the path residuals {} each (SPEED_RELATIVE_UNCERTAINTY); Quillin's speed analytic; ratios and comparisons of two of them: their errors in quadrature",
                percent(SPEED_RELATIVE_UNCERTAINTY)
            ),
            reason,
            figures: vec![FIG13.into()],
            notes: vec![],
        }
    }
}
