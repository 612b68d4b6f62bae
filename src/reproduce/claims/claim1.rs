//! Claim 1: the waves travel opposite to the robot, and reversing the cam
//! reverses the robot.

use super::uncertainty::{self, percent};
use super::{
    failed, failure_reason, failures, healthy, mm, mm_pm, speeds, Check, ClaimSpec, Comparison,
    Context, Description, HealthFailure, Verdict,
};
use crate::reproduce::Result;
use serde::{Deserialize, Serialize};

/// The reversed robot's speed mirrors the forward one within this fraction.
pub const REVERSAL_TOLERANCE: f64 = 0.10;

/// The prototype with its wave running either way.
pub struct Claim1;

/// What claim 1 measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// `actuation.direction` of each robot: `head_to_tail` (the forward
    /// robot), `tail_to_head`.
    pub direction: Vec<String>,
    /// Sign of each wave's travel along x (-1: toward -x), -.
    pub wave_travel_sign_x: Vec<f64>,
    /// Steady speed of each robot's centre of mass along +x, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Whether each robot failed its health check.
    pub failed: Vec<bool>,
    /// Each robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
    /// Substep of the robots, s.
    pub substep_s: f64,
    /// The forward robot's steady speed at half the substep (a convergence
    /// check beside the claim), m/s.
    pub half_substep_speed_m_per_s: f64,
}

impl Numbers {
    /// The forward robot's relative change when the substep halves (NaN
    /// without a twin).
    fn half_substep_change(&self) -> f64 {
        match self.speed_m_per_s.first() {
            Some(&fwd) => self.half_substep_speed_m_per_s / fwd - 1.0,
            None => f64::NAN,
        }
    }

    /// The speeds' relative uncertainty: the constant, or the half-substep
    /// twin's difference where that is larger.
    fn band(&self) -> f64 {
        uncertainty::speed_band(self.half_substep_change())
    }
}

impl ClaimSpec for Claim1 {
    const ID: u32 = 1;
    const STEP: &'static str = "direction of the wave and of the robot";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let directions = ["head_to_tail", "tail_to_head"];
        let mut scenarios = directions
            .iter()
            .map(|d| ctx.prototype(&[("actuation.direction", d.to_string())]))
            .collect::<Result<Vec<_>>>()?;
        // a convergence check beside the claim: the forward robot at half the substep
        let h = scenarios[0].substep();
        scenarios.push(ctx.prototype(&[("solver.substep", (0.5 * h).to_string())])?);
        let mut outcomes = ctx.run(&scenarios)?;
        let half = outcomes
            .pop()
            .map(|o| o.summary.speed_m_per_s)
            .unwrap_or(f64::NAN);
        Ok(Numbers {
            direction: directions.iter().map(|d| d.to_string()).collect(),
            // the wave of `head_to_tail` travels toward -x
            wave_travel_sign_x: outcomes
                .iter()
                .map(|o| -o.robot.params.wave.direction.sign())
                .collect(),
            speed_m_per_s: speeds(&outcomes),
            failed: failed(&outcomes),
            failures: failures(&outcomes),
            substep_s: h,
            half_substep_speed_m_per_s: half,
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let v = &n.speed_m_per_s;
        let u = n.band();
        let complete = v.len() == 2 && n.wave_travel_sign_x.len() == 2;
        // each speed times its wave's sign must be negative; near a standstill
        // its error is the faster speed's (uncertainty::of_sign)
        let sign_margin = uncertainty::of_sign(v, u);
        let opposite = if complete {
            Check::every(
                "opposite",
                v.iter()
                    .zip(&n.wave_travel_sign_x)
                    .map(|(v, t)| {
                        Check::compare("opposite", v * t, Comparison::Below, 0.0, sign_margin)
                    })
                    .collect(),
            )
        } else {
            Check::flag("opposite", false)
        };
        // gap = |v_fwd + v_rev| against 0.1 |v_fwd|: the two speeds' errors in
        // quadrature, and the bound's (0.1 of v_fwd's) beside them
        let (gap, bound, margin) = match v[..] {
            [fwd, rev] => (
                (fwd + rev).abs(),
                REVERSAL_TOLERANCE * fwd.abs(),
                u * fwd.hypot(rev).hypot(REVERSAL_TOLERANCE * fwd),
            ),
            _ => (f64::NAN, f64::NAN, f64::NAN),
        };
        Verdict::from_checks(vec![
            healthy(&n.failed),
            opposite,
            Check::compare("mirror", gap, Comparison::AtMost, bound, margin),
        ])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let v = &n.speed_m_per_s;
        let reason = failure_reason(&n.direction, &n.failed, &n.failures).unwrap_or_else(|| {
            if verdict.all_passed() {
                format!(
                    "each robot moves against its wave; reversing the cam reverses the speed ({} vs {} mm/s)",
                    mm(v[0]),
                    mm(v[1])
                )
            } else if !verdict.passed("opposite") {
                "a robot moved with its wave, not against it".to_string()
            } else {
                format!(
                    "the reversed speed differs from the mirror image by {:.1} %",
                    100.0 * (v[0] + v[1]).abs() / v[0].abs()
                )
            }
        });
        let h = n.substep_s;
        let half = n.half_substep_speed_m_per_s;
        Description {
            title: "Waves travel opposite to the robot; reversing the cam reverses the robot".into(),
            scenario: "prototype".into(),
            parameter: "actuation.direction".into(),
            values: n.direction.join(", "),
            method: "centre-of-mass speed along +x over the steady cycles, for the wave running head to tail (toward -x) and tail to head (toward +x)".into(),
            criterion: format!(
                "all robots healthy; every speed has the sign opposite to its wave's travel; |v_fwd + v_rev| <= {REVERSAL_TOLERANCE} |v_fwd|"
            ),
            headline: format!(
                "wave toward -x: {} mm/s; wave toward +x: {} mm/s",
                mm_pm(v[0], n.band()),
                mm_pm(v[1], n.band())
            ),
            error_band: format!(
                "speeds {}: the larger of the speed's numerical uncertainty ({}, src/reproduce/claims/uncertainty.rs) and its change when the substep halves ({:+.1} %, {} -> {} mm/s); mirror gap ± {} mm/s (both speeds in quadrature)",
                percent(n.band()),
                percent(uncertainty::SPEED_RELATIVE_UNCERTAINTY),
                100.0 * n.half_substep_change(),
                mm(v[0]),
                mm(half),
                verdict.check("mirror").margin.map_or("-".into(), mm)
            ),
            reason,
            figures: vec![],
            notes: vec![format!(
                "convergence: the prototype's speed is {} mm/s at substep {h} s and {} mm/s at {} s ({:+.1} %); differences between variants smaller than that are within the discretisation error",
                mm(v[0]),
                mm(half),
                0.5 * h,
                100.0 * (half / v[0] - 1.0)
            )],
        }
    }
}
