//! Claim 3: more waves on the body at the same wave speed shorten the
//! stride but do not speed the robot up.

use super::uncertainty::{self, percent, SPEED_RELATIVE_UNCERTAINTY};
use super::{
    failed, failure_reason, failures, healthy, list, mm, monotone, points, speeds, Check,
    ClaimSpec, Comparison, Context, Description, HealthFailure, Verdict,
};
use crate::reproduce::batch::Outcome;
use crate::reproduce::{figures, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// No wave count may be faster than one wave by more than this fraction.
pub const WAVES_SPEEDUP_TOLERANCE: f64 = 0.05;

/// The prototype with one, two and three waves on its body.
pub struct Claim3;

/// What claim 3 measured, one entry per wave count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// Waves on the body (`actuation.waves`), -, the first one.
    pub waves: Vec<f64>,
    /// Steady speed of the centre of mass, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Stride per cycle of the centre of mass, m.
    pub stride_per_cycle_m: Vec<f64>,
    /// Fitted strain loss Q (eq. 12), -.
    pub fitted_q: Vec<f64>,
    /// Hoop actuators per wave, -.
    pub actuators_per_wave: Vec<f64>,
    /// Analytic ideal speed `V_wave <eps>` (Q = 0), m/s.
    #[serde(default)]
    pub ideal_speed_m_per_s: Vec<f64>,
    /// The designed (no-slip) stride `lambda <eps>`, m.
    pub designed_stride_m: Vec<f64>,
    /// The tracked point's forward travel per steady cycle, m.
    pub point_forward_per_cycle_m: Vec<f64>,
    /// The tracked point's backward travel (slip) per steady cycle, m.
    pub point_backward_per_cycle_m: Vec<f64>,
    /// Whether each robot failed its health check.
    pub failed: Vec<bool>,
    /// Each robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
}

impl ClaimSpec for Claim3 {
    const ID: u32 = 3;
    const STEP: &'static str = "number of waves";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let waves = [1.0, 2.0, 3.0];
        let scenarios = waves
            .iter()
            .map(|w| ctx.prototype(&[("actuation.waves", w.to_string())]))
            .collect::<Result<Vec<_>>>()?;
        let outcomes = ctx.run(&scenarios)?;
        // where the stride goes: the tracked point's forward and backward travel
        // per cycle against the designed (no-slip) stride lambda <eps>
        let travel: Vec<(f64, f64)> = outcomes.iter().map(Outcome::point_travel).collect();
        Ok(Numbers {
            waves: waves.to_vec(),
            speed_m_per_s: speeds(&outcomes),
            stride_per_cycle_m: outcomes
                .iter()
                .map(|o| o.summary.stride_per_cycle_m)
                .collect(),
            fitted_q: outcomes.iter().map(|o| o.summary.fitted_q).collect(),
            actuators_per_wave: outcomes
                .iter()
                .zip(&waves)
                .map(|(o, w)| (o.robot.hoops.end - o.robot.hoops.start) as f64 / w)
                .collect(),
            ideal_speed_m_per_s: outcomes
                .iter()
                .map(|o| o.summary.ideal_speed_m_per_s)
                .collect(),
            designed_stride_m: outcomes
                .iter()
                .map(|o| o.summary.ideal_speed_m_per_s * o.summary.cycle_time_s)
                .collect(),
            point_forward_per_cycle_m: travel.iter().map(|t| t.0).collect(),
            point_backward_per_cycle_m: travel.iter().map(|t| t.1).collect(),
            failed: failed(&outcomes),
            failures: failures(&outcomes),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let u = SPEED_RELATIVE_UNCERTAINTY;
        let v = &n.speed_m_per_s;
        let bound = (1.0 + WAVES_SPEEDUP_TOLERANCE) * v.first().copied().unwrap_or(f64::NAN);
        // every other wave count's speed against (1 + tol) v_1: the two speeds'
        // errors in quadrature (the stride is speed x cycle time: the same u)
        let no_speedup = if v.is_empty() {
            Check::compare("no_speedup", f64::NAN, Comparison::AtMost, bound, f64::NAN)
        } else {
            Check::every(
                "no_speedup",
                v[1..]
                    .iter()
                    .map(|&x| {
                        Check::compare(
                            "no_speedup",
                            x,
                            Comparison::AtMost,
                            bound,
                            uncertainty::of_difference(x, bound, u),
                        )
                    })
                    .collect(),
            )
        };
        Verdict::from_checks(vec![
            healthy(&n.failed),
            monotone(
                "stride_shorter",
                &n.stride_per_cycle_m,
                Comparison::Below,
                u,
            ),
            no_speedup,
        ])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let (waves, v) = (&n.waves, &n.speed_m_per_s);
        let stride = &n.stride_per_cycle_m;
        let labels: Vec<String> = waves.iter().map(|w| format!("{w} waves")).collect();
        let fastest = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let share = |travel: &[f64]| {
            let shares: Vec<f64> = travel
                .iter()
                .zip(&n.designed_stride_m)
                .map(|(t, d)| t / d)
                .collect();
            list(&shares, |x| format!("{:.0}", 100.0 * x))
        };
        let reason = failure_reason(&labels, &n.failed, &n.failures).unwrap_or_else(|| {
            match (verdict.passed("stride_shorter"), verdict.passed("no_speedup")) {
                (true, true) => "stride shortens with more waves and the speed does not rise".into(),
                (_, false) => format!(
                    "more waves made the robot faster: {} mm/s with {} waves against {} mm/s with 1 (+{:.0} %); fitted Q {} with {} actuators per wave; per cycle the tracked point advances {} % of the designed stride and slides back {} %",
                    mm(fastest),
                    waves[v.iter().position(|&x| x == fastest).unwrap_or(0)],
                    mm(v[0]),
                    100.0 * (fastest / v[0] - 1.0),
                    list(&n.fitted_q, |x| format!("{x:.3}")),
                    list(&n.actuators_per_wave, |x| format!("{x:.1}")),
                    share(&n.point_forward_per_cycle_m),
                    share(&n.point_backward_per_cycle_m)
                ),
                (false, true) => "the stride did not shorten with every added wave".into(),
            }
        });
        Description {
            title: "More waves at the same wave speed shorten the stride but do not speed the robot up".into(),
            scenario: "prototype, wave speed 0.15 m/s".into(),
            parameter: "actuation.waves".into(),
            values: list(waves, |w| w.to_string()),
            method: "stride per cycle and steady speed of the centre of mass at each wave count".into(),
            criterion: format!(
                "all robots healthy; stride strictly decreasing with waves; no speed above (1 + {WAVES_SPEEDUP_TOLERANCE}) x the one-wave speed"
            ),
            headline: format!(
                "stride (mm, {band} each) {}; speed (mm/s, {band} each) {}",
                list(stride, |s| format!("{:.1}", 1000.0 * s)),
                list(v, mm),
                band = percent(SPEED_RELATIVE_UNCERTAINTY)
            ),
            error_band: format!(
                "speeds and strides {} each (SPEED_RELATIVE_UNCERTAINTY); each comparison of two of them: their errors in quadrature",
                percent(SPEED_RELATIVE_UNCERTAINTY)
            ),
            reason,
            figures: vec![],
            notes: vec![],
        }
    }

    fn plot(n: &Numbers, out: &Path) -> Result<Vec<String>> {
        let fig = "waves.png";
        figures::xy_stacked(
            &out.join(fig),
            "Claim 3: waves on the body at a fixed wave speed",
            "waves on the body (−)",
            &[
                (
                    "stride per cycle (mm)",
                    vec![(
                        "simulation".into(),
                        points(&n.waves, &n.stride_per_cycle_m, 1000.0),
                        false,
                    )],
                ),
                (
                    "steady speed (mm/s)",
                    vec![
                        (
                            "simulation".into(),
                            points(&n.waves, &n.speed_m_per_s, 1000.0),
                            false,
                        ),
                        (
                            "analytic ideal (Q = 0)".into(),
                            points(&n.waves, &n.ideal_speed_m_per_s, 1000.0),
                            true,
                        ),
                    ],
                ),
            ],
        )?;
        Ok(vec![fig.into()])
    }
}
