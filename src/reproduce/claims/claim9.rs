//! Claim 9: small initial angles give more strain but need more hoop
//! tension. The strain is Fig. 12's (a free mesh, quasi-static), the
//! tension the crawling prototype's.

use super::fig12::FIG12;
use super::uncertainty::{
    self, percent, STRAIN_RELATIVE_UNCERTAINTY, TENSION_RELATIVE_UNCERTAINTY,
};
use super::{
    failed, failure_reason, failures, healthy, list, monotone, Check, ClaimSpec, Comparison,
    Context, Description, HealthFailure, Verdict,
};
use crate::reproduce::quasi_static::StrainPoint;
use crate::reproduce::{figures, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The peak tension may rise by at most this fraction from one angle to the next wider one.
pub const TENSION_RISE_TOLERANCE: f64 = 0.05;

/// The prototype at five initial angles, and Fig. 12's strain at them.
pub struct Claim9;

/// What claim 9 measured, one entry per angle (rising).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// Initial vertex angle `geometry.alpha_deg`, degrees.
    pub alpha_deg: Vec<f64>,
    /// Quasi-static axial strain of a free mesh contracted to c/d = 0.15
    /// (Fig. 12's points at these angles), -.
    pub strain_simulated: Vec<f64>,
    /// Eq. (8) at the same angles and contraction, -.
    pub strain_eq8: Vec<f64>,
    /// Peak cable tension of the crawling prototype over its run, N.
    pub peak_tension_n: Vec<f64>,
    /// Whether each crawling robot failed its health check.
    pub failed: Vec<bool>,
    /// Each crawling robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
}

impl ClaimSpec for Claim9 {
    const ID: u32 = 9;
    const STEP: &'static str = "initial angle, strain and tension";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        let alphas = [40.0, 50.0, 60.0, 70.0, 80.0];
        let scenarios = alphas
            .iter()
            .map(|a| ctx.prototype(&[("geometry.alpha_deg", a.to_string())]))
            .collect::<Result<Vec<_>>>()?;
        let outcomes = ctx.run(&scenarios)?;
        let pick = |a: f64| ctx.strain_points.iter().find(|p| p.alpha_deg == a).copied();
        let points: Vec<StrainPoint> = alphas.iter().filter_map(|&a| pick(a)).collect();
        Ok(Numbers {
            alpha_deg: alphas.to_vec(),
            strain_simulated: points.iter().map(|p| p.simulated).collect(),
            strain_eq8: points.iter().map(|p| p.analytic).collect(),
            peak_tension_n: outcomes
                .iter()
                .map(|o| o.summary.peak_cable_tension_n)
                .collect(),
            failed: failed(&outcomes),
            failures: failures(&outcomes),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        let strain = &n.strain_simulated;
        let tension = &n.peak_tension_n;
        // every step of the strain against 0, the two strains' errors in
        // quadrature (a missing Fig. 12 point fails)
        let strain_falls = if strain.len() == n.alpha_deg.len() {
            monotone(
                "strain_falls",
                strain,
                Comparison::Below,
                STRAIN_RELATIVE_UNCERTAINTY,
            )
        } else {
            Check::flag("strain_falls", false)
        };
        let ut = TENSION_RELATIVE_UNCERTAINTY;
        // the widest angle's tension below the narrowest's, and no step rising
        // by more than the tolerance: each pair's errors in quadrature
        let tension_falls = match (tension.first(), tension.last()) {
            (Some(&narrow), Some(&wide)) => {
                let mut parts = vec![Check::compare(
                    "tension_falls",
                    wide,
                    Comparison::Below,
                    narrow,
                    uncertainty::of_difference(wide, narrow, ut),
                )];
                parts.extend(tension.windows(2).map(|w| {
                    let bound = (1.0 + TENSION_RISE_TOLERANCE) * w[0];
                    Check::compare(
                        "tension_falls",
                        w[1],
                        Comparison::AtMost,
                        bound,
                        uncertainty::of_difference(w[1], bound, ut),
                    )
                }));
                Check::every("tension_falls", parts)
            }
            _ => Check::flag("tension_falls", false),
        };
        Verdict::from_checks(vec![healthy(&n.failed), strain_falls, tension_falls])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let (alphas, strain_sim, tension) = (&n.alpha_deg, &n.strain_simulated, &n.peak_tension_n);
        let labels: Vec<String> = alphas.iter().map(|a| format!("alpha {a} deg")).collect();
        let falls = (
            verdict.passed("strain_falls"),
            verdict.passed("tension_falls"),
        );
        let reason =
            failure_reason(&labels, &n.failed, &n.failures).unwrap_or_else(|| match falls {
                (true, true) => format!(
                    "alpha {} -> {} deg: strain {:.3} -> {:.3}, peak tension {:.1} -> {:.1} N",
                    alphas[0], alphas[4], strain_sim[0], strain_sim[4], tension[0], tension[4]
                ),
                (false, _) => "the simulated strain did not fall with every wider angle".into(),
                (true, false) => format!(
                    "strain falls with alpha but the peak cable tension does not ({} N)",
                    list(tension, |t| format!("{t:.1}"))
                ),
            });
        Description {
            title: "Small initial angles give more strain but need more hoop tension".into(),
            scenario: "prototype (tension); free mesh at c/d = 0.15 (strain, Fig. 12)".into(),
            parameter: "geometry.alpha_deg".into(),
            values: list(alphas, |a| a.to_string()),
            method: "quasi-static strain of a free mesh contracted to c/d = 0.15 (Fig. 12's points) and the peak cable tension of the crawling prototype at each angle".into(),
            criterion: format!(
                "all robots healthy; simulated strain strictly decreasing in alpha; peak tension at the smallest angle > at the widest, never rising by more than {:.0} % from one angle to the next",
                100.0 * TENSION_RISE_TOLERANCE
            ),
            headline: format!(
                "alpha {} deg: strain ({} each) {}; peak tension (N, {} each) {}",
                list(alphas, |a| a.to_string()),
                percent(STRAIN_RELATIVE_UNCERTAINTY),
                list(strain_sim, |s| format!("{s:.3}")),
                percent(TENSION_RELATIVE_UNCERTAINTY),
                list(tension, |t| format!("{t:.1}"))
            ),
            error_band: format!(
                "peak cable tension {} each (TENSION_RELATIVE_UNCERTAINTY: the frame-filtered peak is still below its h -> 0 limit); quasi-static strain {} each (STRAIN_RELATIVE_UNCERTAINTY: Fig. 12's full setup matches eq. (8) within 1.2 %); comparisons of two of them: their errors in quadrature",
                percent(TENSION_RELATIVE_UNCERTAINTY),
                percent(STRAIN_RELATIVE_UNCERTAINTY)
            ),
            reason,
            figures: vec![FIG12.into()],
            notes: vec![],
        }
    }

    fn plot(n: &Numbers, out: &Path) -> Result<Vec<String>> {
        let fig = "tension_vs_alpha.png";
        let alphas = &n.alpha_deg;
        let pair = |y: &[f64]| -> Vec<(f64, f64)> {
            alphas.iter().zip(y).map(|(a, s)| (*a, *s)).collect()
        };
        figures::xy_stacked(
            &out.join(fig),
            "Claim 9: initial angle α — strain and cable tension",
            "initial vertex angle α (deg)",
            &[
                (
                    "axial strain at c/d = 0.15 (−)",
                    vec![
                        (
                            "simulated mesh (quasi-static)".into(),
                            pair(&n.strain_simulated),
                            false,
                        ),
                        ("eq. (8)".into(), pair(&n.strain_eq8), true),
                    ],
                ),
                (
                    "peak cable tension, crawling (N)",
                    vec![("simulation".into(), pair(&n.peak_tension_n), false)],
                ),
            ],
        )?;
        Ok(vec![fig.into()])
    }
}
