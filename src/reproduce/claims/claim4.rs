//! Claim 4: the speed grows with the wave speed (and with the strain of
//! the waveform).

use super::uncertainty::{percent, SPEED_RELATIVE_UNCERTAINTY};
use super::{
    failed, failure_reason, failures, healthy, list, mm, monotone, points, speeds, ClaimSpec,
    Comparison, Context, Description, HealthFailure, Verdict,
};
use crate::reproduce::{figures, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The prototype at three wave speeds and three peak contractions.
pub struct Claim4;

/// What claim 4 measured. The robots ran in the order: the three wave
/// speeds (at `c_max` 0.15), then `c_max` = the first and the last value
/// (at 0.15 m/s); the middle `c_max` robot is the middle wave speed's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// Wave speeds `actuation.wave_speed`, m/s.
    pub wave_speed_m_per_s: Vec<f64>,
    /// Steady speed at each wave speed, m/s.
    pub speed_vs_wave_speed_m_per_s: Vec<f64>,
    /// Analytic ideal speed (Q = 0) at each wave speed, m/s.
    pub ideal_vs_wave_speed_m_per_s: Vec<f64>,
    /// Peak contractions `actuation.c_max`, c / d.
    pub c_max: Vec<f64>,
    /// Steady speed at each peak contraction, m/s.
    pub speed_vs_c_max_m_per_s: Vec<f64>,
    /// Analytic ideal speed (Q = 0) at each peak contraction, m/s.
    pub ideal_vs_c_max_m_per_s: Vec<f64>,
    /// Whether each robot failed its health check (in the order they ran).
    pub failed: Vec<bool>,
    /// Each robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
}

impl ClaimSpec for Claim4 {
    const ID: u32 = 4;
    const STEP: &'static str = "wave speed and strain";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let wave_speeds = [0.075, 0.15, 0.3];
        let c_max = [0.10, 0.15, 0.20];
        let mut scenarios = wave_speeds
            .iter()
            .map(|v| ctx.prototype(&[("actuation.wave_speed", v.to_string())]))
            .collect::<Result<Vec<_>>>()?;
        for c in [c_max[0], c_max[2]] {
            scenarios.push(ctx.prototype(&[("actuation.c_max", c.to_string())])?);
        }
        let outcomes = ctx.run(&scenarios)?;
        let v = speeds(&outcomes);
        let ideal = |i: usize| outcomes[i].summary.ideal_speed_m_per_s;
        Ok(Numbers {
            wave_speed_m_per_s: wave_speeds.to_vec(),
            speed_vs_wave_speed_m_per_s: v[0..3].to_vec(),
            ideal_vs_wave_speed_m_per_s: (0..3).map(ideal).collect(),
            c_max: c_max.to_vec(),
            speed_vs_c_max_m_per_s: vec![v[3], v[1], v[4]],
            ideal_vs_c_max_m_per_s: vec![ideal(3), ideal(1), ideal(4)],
            failed: failed(&outcomes),
            failures: failures(&outcomes),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let u = SPEED_RELATIVE_UNCERTAINTY;
        // every step of the speed against 0, the two speeds' errors in quadrature
        Verdict::from_checks(vec![
            healthy(&n.failed),
            monotone(
                "grows_with_wave_speed",
                &n.speed_vs_wave_speed_m_per_s,
                Comparison::Above,
                u,
            ),
            monotone(
                "grows_with_c_max",
                &n.speed_vs_c_max_m_per_s,
                Comparison::Above,
                u,
            ),
        ])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let (wave_speeds, c_max) = (&n.wave_speed_m_per_s, &n.c_max);
        let (by_speed, by_c) = (&n.speed_vs_wave_speed_m_per_s, &n.speed_vs_c_max_m_per_s);
        let mut labels: Vec<String> = wave_speeds
            .iter()
            .map(|v| format!("wave speed {v} m/s"))
            .collect();
        labels.push(format!("c_max {}", c_max[0]));
        labels.push(format!("c_max {}", c_max[2]));
        let grows = (
            verdict.passed("grows_with_wave_speed"),
            verdict.passed("grows_with_c_max"),
        );
        let reason =
            failure_reason(&labels, &n.failed, &n.failures).unwrap_or_else(|| match grows {
                (true, true) => format!(
                    "speed rises with wave speed ({} mm/s) and with c_max ({} mm/s)",
                    list(by_speed, mm),
                    list(by_c, mm)
                ),
                (false, _) => "speed did not rise with every step of the wave speed".into(),
                (true, false) => "speed did not rise with every step of c_max".into(),
            });
        Description {
            title: "Speed grows with wave speed (and with the strain of the waveform)".into(),
            scenario: "prototype".into(),
            parameter: "actuation.wave_speed; actuation.c_max".into(),
            values: format!(
                "wave speed {} m/s (c_max 0.15); c_max {} (0.15 m/s)",
                list(wave_speeds, |v| v.to_string()),
                list(c_max, |c| c.to_string())
            ),
            method: "steady speed at each wave speed, and at each peak contraction (more contraction = more strain per cycle, eq. 8)".into(),
            criterion: "all robots healthy; speed strictly increasing in wave speed and in c_max".into(),
            headline: format!(
                "speed (mm/s, {} each) at V_wave {} m/s: {}; at c_max {}: {}",
                percent(SPEED_RELATIVE_UNCERTAINTY),
                list(wave_speeds, |v| v.to_string()),
                list(by_speed, mm),
                list(c_max, |c| c.to_string()),
                list(by_c, mm)
            ),
            error_band: format!(
                "speeds {} each (SPEED_RELATIVE_UNCERTAINTY); each step between two speeds: their errors in quadrature",
                percent(SPEED_RELATIVE_UNCERTAINTY)
            ),
            reason,
            figures: vec![],
            notes: vec![],
        }
    }

    fn plot(n: &Numbers, out: &Path) -> Result<Vec<String>> {
        let fig = "speed_vs_wave_speed.png";
        let (ws, c) = (&n.wave_speed_m_per_s, &n.c_max);
        figures::xy_stacked(
            &out.join(fig),
            "Claim 4: wave speed and waveform strain",
            "",
            &[
                (
                    "speed (mm/s) vs wave speed V_wave (m/s)",
                    vec![
                        (
                            "simulation".into(),
                            points(ws, &n.speed_vs_wave_speed_m_per_s, 1000.0),
                            false,
                        ),
                        (
                            "analytic ideal (Q = 0)".into(),
                            points(ws, &n.ideal_vs_wave_speed_m_per_s, 1000.0),
                            true,
                        ),
                    ],
                ),
                (
                    "speed (mm/s) vs contraction c_max (c/d)",
                    vec![
                        (
                            "simulation".into(),
                            points(c, &n.speed_vs_c_max_m_per_s, 1000.0),
                            false,
                        ),
                        (
                            "analytic ideal (Q = 0)".into(),
                            points(c, &n.ideal_vs_c_max_m_per_s, 1000.0),
                            true,
                        ),
                    ],
                ),
            ],
        )?;
        Ok(vec![fig.into()])
    }
}
