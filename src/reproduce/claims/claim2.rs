//! Claim 2: friction limits the acceleration, not the speed.

use super::uncertainty::{self, percent, SPEED_RELATIVE_UNCERTAINTY};
use super::{
    failed, failure_reason, failures, healthy, list, mm, points, speeds, Check, ClaimSpec,
    Comparison, Context, Description, HealthFailure, Verdict,
};
use crate::metrics::trajectory::settling_time;
use crate::reproduce::batch::Outcome;
use crate::reproduce::{figures, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Friction coefficients (`mu_static`) from which the speed must be flat.
pub const FRICTION_FLAT_FROM: f64 = 0.3;
/// The steady speeds at `mu_static >= FRICTION_FLAT_FROM` lie within this
/// fraction of their mean.
pub const FRICTION_FLAT_TOLERANCE: f64 = 0.05;
/// The time to steady speed at the lowest friction exceeds every one at
/// `mu_static >= FRICTION_FLAT_FROM` by at least this fraction of the
/// cycle time.
pub const SETTLING_DIFFERENCE_CYCLES: f64 = 0.1;
/// "Steady" = the one-cycle window speed reaches this fraction of the
/// steady speed.
pub const SETTLED_FRACTION: f64 = 0.9;

/// The prototype on grounds of rising friction.
pub struct Claim2;

/// What claim 2 measured, one entry per friction pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// Static friction coefficient `ground.mu_static`, -, rising.
    pub mu_static: Vec<f64>,
    /// Kinetic friction coefficient `ground.mu_kinetic` paired with it, -.
    pub mu_kinetic: Vec<f64>,
    /// Steady speed of the centre of mass, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Time to steady speed: the first time the speed over the last cycle
    /// reaches [`SETTLED_FRACTION`] of the steady speed, s.
    pub t_steady_s: Vec<f64>,
    /// Cycle time, s.
    pub cycle_time_s: f64,
    /// Time the friction-limited acceleration `mu_k g` needs to reach the
    /// steady speed at the lowest friction, s.
    pub friction_limited_time_at_lowest_mu_s: f64,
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

impl Numbers {
    /// The values of `v` at `mu_static >= FRICTION_FLAT_FROM`.
    fn flat_range<'a>(&'a self, v: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        self.mu_static
            .iter()
            .zip(v)
            .filter(|(m, _)| **m >= FRICTION_FLAT_FROM)
            .map(|(_, v)| *v)
    }
}

impl ClaimSpec for Claim2 {
    const ID: u32 = 2;
    const STEP: &'static str = "friction";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let mu_s = [0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2];
        let mu_k = [0.015, 0.04, 0.08, 0.15, 0.25, 0.4, 0.6, 1.0];
        let scenarios = mu_s
            .iter()
            .zip(&mu_k)
            .map(|(s, k)| {
                ctx.prototype(&[
                    ("ground.mu_static", s.to_string()),
                    ("ground.mu_kinetic", k.to_string()),
                ])
            })
            .collect::<Result<Vec<_>>>()?;
        let outcomes = ctx.run(&scenarios)?;
        let v = speeds(&outcomes);
        let t_steady: Vec<f64> = outcomes
            .iter()
            .map(|o| {
                settling_time(
                    &o.samples,
                    o.summary.cycle_time_s,
                    o.summary.speed_m_per_s,
                    SETTLED_FRACTION,
                )
            })
            .collect();
        let travel: Vec<(f64, f64)> = outcomes.iter().map(Outcome::point_travel).collect();
        // the time the friction-limited acceleration mu_k g needs to reach the
        // steady speed at the lowest friction of the sweep
        let g = scenarios[0].ground.gravity;
        let t_friction = v[0].abs() / (mu_k[0] * g).max(1e-12);
        Ok(Numbers {
            mu_static: mu_s.to_vec(),
            mu_kinetic: mu_k.to_vec(),
            speed_m_per_s: v,
            t_steady_s: t_steady,
            cycle_time_s: outcomes[0].summary.cycle_time_s,
            friction_limited_time_at_lowest_mu_s: t_friction,
            point_forward_per_cycle_m: travel.iter().map(|t| t.0).collect(),
            point_backward_per_cycle_m: travel.iter().map(|t| t.1).collect(),
            failed: failed(&outcomes),
            failures: failures(&outcomes),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let u = SPEED_RELATIVE_UNCERTAINTY;
        let flat: Vec<f64> = n.flat_range(&n.speed_m_per_s).collect();
        let mean = flat.iter().sum::<f64>() / flat.len() as f64;
        // every |v_i / mean - 1| within the tolerance, each with its error, the
        // mean's share of the errors included (uncertainty::of_deviation_from_mean);
        // the check reports the one nearest to failing (the spread)
        let speed_flat = if mean > 0.0 {
            Check::every(
                "speed_flat",
                (0..flat.len())
                    .map(|i| {
                        Check::compare(
                            "speed_flat",
                            (flat[i] / mean - 1.0).abs(),
                            Comparison::AtMost,
                            FRICTION_FLAT_TOLERANCE,
                            uncertainty::of_deviation_from_mean(&flat, i, u),
                        )
                    })
                    .collect(),
            )
        } else {
            // no flat range, or speeds that do not move forward on average
            Check::compare(
                "speed_flat",
                f64::NAN,
                Comparison::AtMost,
                FRICTION_FLAT_TOLERANCE,
                f64::NAN,
            )
        };
        // the lowest friction against the slowest-settling robot of the flat
        // range. A settling time is where the one-cycle speed crosses 90 % of
        // the steady speed; with that speed off by u, and the one-cycle speed
        // rising from rest roughly in proportion to time, the crossing moves by
        // about u t: the two times' errors in quadrature
        let flat_settle = n
            .flat_range(&n.t_steady_s)
            .fold(f64::NEG_INFINITY, f64::max);
        let first = n.t_steady_s.first().copied().unwrap_or(f64::NAN);
        let settle_gap = first - flat_settle;
        let gap_bound = SETTLING_DIFFERENCE_CYCLES * n.cycle_time_s;
        Verdict::from_checks(vec![
            healthy(&n.failed),
            speed_flat,
            Check::compare(
                "settling_depends",
                settle_gap,
                Comparison::AtLeast,
                gap_bound,
                uncertainty::of_difference(first, flat_settle, u),
            ),
        ])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let (mu_s, mu_k, v) = (&n.mu_static, &n.mu_kinetic, &n.speed_m_per_s);
        let period = n.cycle_time_s;
        let labels: Vec<String> = mu_s.iter().map(|m| format!("mu_s = {m}")).collect();
        let (flat_min, flat_max) = n
            .flat_range(v)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let flat = verdict.check("speed_flat");
        let flat_speeds: Vec<f64> = n.flat_range(v).collect();
        let mean = flat_speeds.iter().sum::<f64>() / flat_speeds.len() as f64;
        let spread = flat_speeds
            .iter()
            .map(|x| (x / mean - 1.0).abs())
            .fold(f64::NAN, f64::max);
        let settling = verdict.check("settling_depends");
        let settle_gap = settling.value.unwrap_or(f64::NAN);
        let reason = failure_reason(&labels, &n.failed, &n.failures).unwrap_or_else(|| {
            let speed_part = if flat.passed {
                format!(
                    "speed flat within {:.1} % from mu_s = {FRICTION_FLAT_FROM}",
                    100.0 * spread
                )
            } else {
                format!(
                    "speeds at mu_s >= {FRICTION_FLAT_FROM} range {}-{} mm/s, {:.1} % from their mean (more than {:.0} %); per cycle the tracked point advances {} mm and slides back {} mm at mu_s {}",
                    mm(flat_min),
                    mm(flat_max),
                    100.0 * spread,
                    100.0 * FRICTION_FLAT_TOLERANCE,
                    list(&n.point_forward_per_cycle_m, |x| format!("{:.1}", 1000.0 * x)),
                    list(&n.point_backward_per_cycle_m, |x| format!("{:.1}", 1000.0 * x)),
                    list(mu_s, |m| m.to_string())
                )
            };
            let settle_part = if settling.passed {
                format!(
                    "steady {:.2} s later at mu_s = {} than at any mu_s >= {FRICTION_FLAT_FROM}",
                    settle_gap, mu_s[0]
                )
            } else {
                format!(
                    "the time to steady speed at mu_s = {} exceeds the flat range's by only {:.2} s ({:.2} cycles): even at mu_k = {} the friction-limited acceleration mu_k g reaches the steady speed in {:.3} s, far less than the half-cycle actuation ramp",
                    mu_s[0],
                    settle_gap,
                    settle_gap / period,
                    mu_k[0],
                    n.friction_limited_time_at_lowest_mu_s
                )
            };
            format!("{speed_part}; {settle_part}")
        });
        Description {
            title: "Friction limits acceleration, not speed".into(),
            scenario: "prototype".into(),
            parameter: "ground.mu_static / ground.mu_kinetic (paired)".into(),
            values: mu_s
                .iter()
                .zip(mu_k)
                .map(|(s, k)| format!("{s}/{k}"))
                .collect::<Vec<_>>()
                .join(", "),
            method: format!(
                "steady speed over the steady cycles; time to steady speed = first time the centre of mass's speed over the last cycle reaches {:.0} % of the steady speed",
                100.0 * SETTLED_FRACTION
            ),
            criterion: format!(
                "all robots healthy; the speeds at mu_s >= {FRICTION_FLAT_FROM} lie within {:.0} % of their mean; the time to steady speed at the lowest mu_s exceeds every one at mu_s >= {FRICTION_FLAT_FROM} by >= {SETTLING_DIFFERENCE_CYCLES} cycle",
                100.0 * FRICTION_FLAT_TOLERANCE
            ),
            headline: format!(
                "speed (mm/s, {} each) at mu_s {}: {}; time to steady (s, {} each): {}",
                percent(SPEED_RELATIVE_UNCERTAINTY),
                list(mu_s, |m| m.to_string()),
                list(v, mm),
                percent(SPEED_RELATIVE_UNCERTAINTY),
                list(&n.t_steady_s, |t| format!("{t:.2}"))
            ),
            error_band: format!(
                "speeds {} each (SPEED_RELATIVE_UNCERTAINTY); spread {} (the widest speed's deviation from the mean, the mean's share included); times to steady speed {} each (the 90 % threshold moves with the steady speed), their gap {} s",
                percent(SPEED_RELATIVE_UNCERTAINTY),
                flat.margin.map_or("-".into(), |m| format!("± {:.1} points", 100.0 * m)),
                percent(SPEED_RELATIVE_UNCERTAINTY),
                settling.margin.map_or("-".into(), |m| format!("± {m:.3}"))
            ),
            reason,
            figures: vec![],
            notes: vec![],
        }
    }

    fn plot(n: &Numbers, out: &Path) -> Result<Vec<String>> {
        let fig = "speed_vs_friction.png";
        figures::xy_stacked(
            &out.join(fig),
            "Claim 2: friction",
            "static friction coefficient μ_s (−); μ_k paired",
            &[
                (
                    "steady speed (mm/s)",
                    vec![(
                        "simulation".into(),
                        points(&n.mu_static, &n.speed_m_per_s, 1000.0),
                        false,
                    )],
                ),
                (
                    "time to 90 % of steady speed (s)",
                    vec![(
                        "simulation".into(),
                        n.mu_static
                            .iter()
                            .zip(&n.t_steady_s)
                            .map(|(m, t)| (*m, *t))
                            .collect(),
                        false,
                    )],
                ),
            ],
        )?;
        Ok(vec![fig.into()])
    }
}
