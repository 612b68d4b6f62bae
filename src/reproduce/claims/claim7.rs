//! Claim 7: with failed actuators the robot still moves forward, more
//! slowly.

use super::uncertainty::{self, percent, SPEED_RELATIVE_UNCERTAINTY};
use super::{
    failed, failure_reason, failures, healthy, list, mm, points, speeds, Check, ClaimSpec,
    Comparison, Context, Description, HealthFailure, Verdict,
};
use crate::reproduce::{figures, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The prototype with 0 to 3 slack actuators.
pub struct Claim7;

/// What claim 7 measured, one entry per set of failed actuators (the first
/// one empty: the intact robot).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// Actuators of the robot, -.
    #[serde(default)]
    pub actuators: usize,
    /// The slack actuators (0-based, tail to head) of each robot.
    pub failed_actuators: Vec<Vec<usize>>,
    /// Steady speed of the centre of mass, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Whether each robot failed its health check.
    pub failed: Vec<bool>,
    /// Each robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
}

impl ClaimSpec for Claim7 {
    const ID: u32 = 7;
    const STEP: &'static str = "failed actuators";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let n = ctx.base_actuators();
        // the actuators farthest along the body (the paper: "the most distant
        // actuators" slip out of the cam first), taken at the head end
        let sets: Vec<Vec<usize>> = (0..=3).map(|k| ((n - k)..n).collect()).collect();
        let scenarios = sets
            .iter()
            .map(|s| ctx.prototype(&[("actuation.failed_actuators", format!("{s:?}"))]))
            .collect::<Result<Vec<_>>>()?;
        let outcomes = ctx.run(&scenarios)?;
        Ok(Numbers {
            actuators: n,
            failed_actuators: sets,
            speed_m_per_s: speeds(&outcomes),
            failed: failed(&outcomes),
            failures: failures(&outcomes),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let u = SPEED_RELATIVE_UNCERTAINTY;
        let v = &n.speed_m_per_s;
        // each speed against 0: near a standstill the error is the fastest
        // robot's (uncertainty::of_sign)
        let sign_margin = uncertainty::of_sign(v, u);
        let forward = Check::every(
            "forward",
            v.iter()
                .map(|&x| Check::compare("forward", x, Comparison::Above, 0.0, sign_margin))
                .collect(),
        );
        // each damaged robot against the intact one: both errors in quadrature
        let slower = match v.split_first() {
            Some((&intact, rest)) => Check::every(
                "slower",
                rest.iter()
                    .map(|&x| {
                        Check::compare(
                            "slower",
                            x,
                            Comparison::Below,
                            intact,
                            uncertainty::of_difference(x, intact, u),
                        )
                    })
                    .collect(),
            ),
            None => Check::flag("slower", false),
        };
        Verdict::from_checks(vec![healthy(&n.failed), forward, slower])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let v = &n.speed_m_per_s;
        let sets = &n.failed_actuators;
        let labels: Vec<String> = sets.iter().map(|s| format!("failed {s:?}")).collect();
        let reason = failure_reason(&labels, &n.failed, &n.failures).unwrap_or_else(|| {
            match (verdict.passed("forward"), verdict.passed("slower")) {
                (true, true) => format!(
                    "still forward with 1-3 failed, slower: {} mm/s",
                    list(v, mm)
                ),
                (false, _) => "a robot with failed actuators did not move forward".into(),
                (true, false) => {
                    "a robot with failed actuators was not slower than the intact one".into()
                }
            }
        });
        Description {
            title: "With failed actuators the robot still moves forward, more slowly".into(),
            scenario: format!("prototype ({} actuators)", n.actuators),
            parameter: "actuation.failed_actuators".into(),
            values: sets.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>().join(", "),
            method: "steady speed with 0 to 3 slack actuators (0-based, tail to head)".into(),
            criterion: "all robots healthy; every speed > 0; every robot with failed actuators slower than the intact one".into(),
            headline: format!(
                "speed (mm/s, {} each) with 0, 1, 2, 3 failed: {}",
                percent(SPEED_RELATIVE_UNCERTAINTY),
                list(v, mm)
            ),
            error_band: format!(
                "speeds {} each (SPEED_RELATIVE_UNCERTAINTY); each damaged robot against the intact one: both errors in quadrature",
                percent(SPEED_RELATIVE_UNCERTAINTY)
            ),
            reason,
            figures: vec![],
            notes: vec![],
        }
    }

    fn plot(n: &Numbers, out: &Path) -> Result<Vec<String>> {
        let fig = "speed_vs_failed.png";
        let k: Vec<f64> = n.failed_actuators.iter().map(|s| s.len() as f64).collect();
        figures::xy_stacked(
            &out.join(fig),
            "Claim 7: failed actuators (the ones at the head end)",
            "failed actuators (−)",
            &[(
                "steady speed (mm/s)",
                vec![(
                    "simulation".into(),
                    points(&k, &n.speed_m_per_s, 1000.0),
                    false,
                )],
            )],
        )?;
        Ok(vec![fig.into()])
    }
}
