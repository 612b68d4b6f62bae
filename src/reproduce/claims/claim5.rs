//! Claim 5: the continuous mesh (every ring actuated) is faster than the
//! segmented prototype and closer to the analytic ideal; the fitted Q falls
//! as the actuators get denser.

use super::uncertainty::{self, percent, SPEED_RELATIVE_UNCERTAINTY};
use super::{
    failed, failure_reason, failures, healthy, list, mm, points, speeds, Check, ClaimSpec,
    Comparison, Context, Description, HealthFailure, Verdict,
};
use crate::reproduce::{figures, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The fitted Q may rise by at most this much from one actuator count to
/// the next denser one.
pub const Q_RISE_TOLERANCE: f64 = 0.005;

/// The prototype's mesh with ever more hoop actuators.
pub struct Claim5;

/// What claim 5 measured, one entry per actuator count (rising; the last is
/// every ring).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// `actuation.actuators` of each robot.
    pub actuators: Vec<String>,
    /// Actuated hoops, -.
    pub hoops: Vec<f64>,
    /// Index of the segmented prototype (its own actuator count).
    pub segmented_index: usize,
    /// Steady speed of the centre of mass, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Analytic ideal speed `V_wave <eps>` (Q = 0), m/s.
    pub ideal_speed_m_per_s: Vec<f64>,
    /// Fitted strain loss `Q = <eps> - v / V_wave` (eq. 12), -.
    pub fitted_q: Vec<f64>,
    /// Wave speed `V_wave` of each robot, m/s (absent in files written
    /// before the error bands: Q then has no band).
    #[serde(default)]
    pub wave_speed_m_per_s: Vec<f64>,
    /// Whether each robot failed its health check.
    pub failed: Vec<bool>,
    /// Each robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
}

impl ClaimSpec for Claim5 {
    const ID: u32 = 5;
    const STEP: &'static str = "actuator count";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let counts: Vec<&str> = if ctx.quick() {
            vec!["4", "6", "10", "14", "every_ring"]
        } else {
            vec!["4", "6", "8", "10", "14", "20", "every_ring"]
        };
        let base = ctx.base_actuators().to_string();
        let segmented = counts.iter().position(|c| *c == base).unwrap_or(0);
        let scenarios = counts
            .iter()
            .map(|c| ctx.prototype(&[("actuation.actuators", c.to_string())]))
            .collect::<Result<Vec<_>>>()?;
        let outcomes = ctx.run(&scenarios)?;
        ctx.prototype_run = Some(outcomes[segmented].clone());
        Ok(Numbers {
            actuators: counts.iter().map(|c| c.to_string()).collect(),
            hoops: outcomes
                .iter()
                .map(|o| (o.robot.hoops.end - o.robot.hoops.start) as f64)
                .collect(),
            segmented_index: segmented,
            speed_m_per_s: speeds(&outcomes),
            ideal_speed_m_per_s: outcomes
                .iter()
                .map(|o| o.summary.ideal_speed_m_per_s)
                .collect(),
            fitted_q: outcomes.iter().map(|o| o.summary.fitted_q).collect(),
            wave_speed_m_per_s: outcomes
                .iter()
                .map(|o| o.summary.wave_speed_m_per_s)
                .collect(),
            failed: failed(&outcomes),
            failures: failures(&outcomes),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let (v, ideal, q) = (&n.speed_m_per_s, &n.ideal_speed_m_per_s, &n.fitted_q);
        let (s, last) = (n.segmented_index, v.len().saturating_sub(1));
        let complete = !v.is_empty() && s < v.len() && ideal.len() == v.len() && q.len() == v.len();
        if !complete {
            return Verdict::from_checks(vec![healthy(&n.failed), Check::flag("complete", false)]);
        }
        let u = SPEED_RELATIVE_UNCERTAINTY;
        // the ideal speed is analytic: |1 - v / v_ideal| carries v's error alone
        let slip = |i: usize| (1.0 - v[i] / ideal[i]).abs();
        let slip_error = |i: usize| uncertainty::of_value(v[i] / ideal[i], u);
        // Q = <eps> - v / V_wave with <eps> and V_wave exact: its error is
        // u v / V_wave (none without the wave speeds)
        let q_error = |i: usize| match n.wave_speed_m_per_s.get(i) {
            Some(&w) if n.wave_speed_m_per_s.len() == v.len() => uncertainty::of_value(v[i] / w, u),
            _ => f64::NAN,
        };
        let mut q_parts = vec![Check::compare(
            "q_falls",
            q[last],
            Comparison::Below,
            q[0],
            q_error(last).hypot(q_error(0)),
        )];
        q_parts.extend((1..q.len()).map(|i| {
            Check::compare(
                "q_falls",
                q[i],
                Comparison::AtMost,
                q[i - 1] + Q_RISE_TOLERANCE,
                q_error(i).hypot(q_error(i - 1)),
            )
        }));
        Verdict::from_checks(vec![
            healthy(&n.failed),
            Check::compare(
                "faster",
                v[last],
                Comparison::Above,
                v[s],
                uncertainty::of_difference(v[last], v[s], u),
            ),
            Check::compare(
                "closer",
                slip(last),
                Comparison::Below,
                slip(s),
                slip_error(last).hypot(slip_error(s)),
            ),
            Check::every("q_falls", q_parts),
        ])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let (v, ideal, q) = (&n.speed_m_per_s, &n.ideal_speed_m_per_s, &n.fitted_q);
        let (segmented, last) = (n.segmented_index, v.len() - 1);
        let base = &n.actuators[segmented];
        let labels: Vec<String> = n
            .actuators
            .iter()
            .map(|c| format!("{c} actuators"))
            .collect();
        let reason = failure_reason(&labels, &n.failed, &n.failures).unwrap_or_else(|| {
            if verdict.all_passed() {
                format!(
                    "continuous mesh {} mm/s ({:.0} % of ideal) vs segmented {} mm/s ({:.0} %); Q falls from {:.3} to {:.3}",
                    mm(v[last]),
                    100.0 * v[last] / ideal[last],
                    mm(v[segmented]),
                    100.0 * v[segmented] / ideal[segmented],
                    q[0],
                    q[last]
                )
            } else if !verdict.passed("faster") {
                "the continuous mesh was not faster than the segmented prototype".into()
            } else if !verdict.passed("closer") {
                "the continuous mesh was not closer to the analytic ideal".into()
            } else {
                format!(
                    "the fitted Q did not fall with actuator density: {}",
                    list(q, |x| format!("{x:.3}"))
                )
            }
        });
        Description {
            title: "The continuous mesh is faster and closer to the ideal; Q falls as actuators get denser".into(),
            scenario: "prototype mesh".into(),
            parameter: "actuation.actuators".into(),
            values: n.actuators.join(", "),
            method: format!(
                "steady speed, analytic ideal V_wave <eps> and fitted Q = <eps> - v / V_wave at each actuator count; segmented = the prototype's {base} actuators, continuous = every ring ({} hoops)",
                n.hoops[last]
            ),
            criterion: format!(
                "all robots healthy; v(every ring) > v(segmented); |1 - v/v_ideal| smaller for every ring; Q(every ring) < Q(fewest) and Q never rises by more than {Q_RISE_TOLERANCE} from one count to the next"
            ),
            headline: format!(
                "speed (mm/s, {} each) {} for {} hoops (ideal {}); Q {}",
                percent(SPEED_RELATIVE_UNCERTAINTY),
                list(v, mm),
                list(&n.hoops, |h| h.to_string()),
                mm(ideal[last]),
                (0..q.len())
                    .map(|i| match n.wave_speed_m_per_s.get(i) {
                        Some(w) => format!(
                            "{:.3} ± {:.3}",
                            q[i],
                            uncertainty::of_value(v[i] / w, SPEED_RELATIVE_UNCERTAINTY)
                        ),
                        None => format!("{:.3}", q[i]),
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            error_band: format!(
                "speeds {} each (SPEED_RELATIVE_UNCERTAINTY); the analytic ideal and <eps> exact, so |1 - v/v_ideal| carries {} of v/v_ideal and Q = <eps> - v/V_wave carries {} of v/V_wave; comparisons of two robots: their errors in quadrature",
                percent(SPEED_RELATIVE_UNCERTAINTY),
                percent(SPEED_RELATIVE_UNCERTAINTY),
                percent(SPEED_RELATIVE_UNCERTAINTY)
            ),
            reason,
            figures: vec![],
            notes: vec![],
        }
    }

    fn plot(n: &Numbers, out: &Path) -> Result<Vec<String>> {
        let fig = "speed_vs_actuators.png";
        let hoops = &n.hoops;
        figures::xy_stacked(
            &out.join(fig),
            "Claim 5: hoop actuators on the prototype mesh (the last point: every ring)",
            "hoop actuators (−)",
            &[
                (
                    "steady speed (mm/s)",
                    vec![
                        (
                            "simulation".into(),
                            points(hoops, &n.speed_m_per_s, 1000.0),
                            false,
                        ),
                        (
                            "analytic ideal (Q = 0)".into(),
                            points(hoops, &n.ideal_speed_m_per_s, 1000.0),
                            true,
                        ),
                    ],
                ),
                (
                    "fitted Q (eq. 12) (−)",
                    vec![(
                        "simulation".into(),
                        hoops
                            .iter()
                            .zip(&n.fitted_q)
                            .map(|(h, q)| (*h, *q))
                            .collect(),
                        false,
                    )],
                ),
            ],
        )?;
        Ok(vec![fig.into()])
    }
}
