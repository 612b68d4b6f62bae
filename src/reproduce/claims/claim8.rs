//! Claim 8: the kinematics are scale invariant: the 1 cm SMA worm and its
//! 25 cm copy move the same body lengths per cycle.

use super::uncertainty::{self, percent, SPEED_RELATIVE_UNCERTAINTY};
use super::{
    failed, failure_reason, failures, healthy, speeds, Check, ClaimSpec, Comparison, Context,
    Description, HealthFailure, Verdict,
};
use crate::reproduce::scale::{scale_scenario, Similarity};
use crate::reproduce::{Result, SMA_1CM_TOML};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// Body lengths per cycle of the two scales agree within this fraction.
pub const SCALE_TOLERANCE: f64 = 0.10;

/// Where the 1 cm worm comes from (named in the report).
const ORIGIN: &str = "assets/scenarios/sma_1cm.toml";

/// The 1 cm worm, its elastically similar 25 cm copy and (reported beside
/// them, not judged) its same-material 25 cm copy.
pub struct Claim8;

/// What claim 8 measured: the 1 cm worm and its elastic 25 cm copy (the
/// two-entry lists, in that order), and the same-material copy apart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    /// Rest diameter, m.
    pub diameter_m: Vec<f64>,
    /// Geometric scale factor s of the copies, -.
    pub scale_factor: f64,
    /// Body lengths per cycle of the centre of mass over the steady cycles, -.
    pub body_lengths_per_cycle: Vec<f64>,
    /// Steady speed, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Mean ground-contact fraction of the nodes, -.
    pub contact_fraction: Vec<f64>,
    /// Whether each robot failed its health check.
    pub failed: Vec<bool>,
    /// Each robot's failed health check (`None` where healthy).
    #[serde(default)]
    pub failures: Vec<Option<HealthFailure>>,
    /// Body lengths per cycle of the same-material copy, -.
    pub same_material_body_lengths_per_cycle: f64,
    /// Mean ground-contact fraction of the same-material copy, -.
    pub same_material_contact_fraction: f64,
    /// Whether the same-material copy failed its health check.
    pub same_material_failed: bool,
    /// The same-material copy's failed health check, if any.
    #[serde(default)]
    pub same_material_failure: Option<HealthFailure>,
    /// Substep of the 1 cm worm, the elastic and the same-material copy, s.
    pub substep_s: Vec<f64>,
}

/// `key (s^exponent)` of each scaled key.
fn scaled(keys: &[(String, f64)]) -> String {
    keys.iter()
        .map(|(k, e)| format!("{k} (s^{e})"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl ClaimSpec for Claim8 {
    const ID: u32 = 8;
    const STEP: &'static str = "scale invariance (1 cm and 25 cm)";
    type Numbers = Numbers;

    fn measure(ctx: &mut Context) -> Result<Numbers> {
        // Quick mode runs the worm as it is: it is small (588 nodes, ~6 s of
        // CPU for its 8 s), and a coarser mesh is another robot: at 8 strands
        // per family the hydrostat hardly crawls (-0.0011 body lengths per
        // cycle against 0.0075 at its 12).
        let overrides = [("solver.warmup_cycles".to_string(), "1".to_string())];
        // the overrides go into the text, so the scaled copies inherit them
        let mut table: toml::Table =
            toml::from_str(SMA_1CM_TOML).map_err(|e| crate::Error::ScenarioSyntax {
                location: format!("{ORIGIN}: "),
                message: e.message().to_string(),
            })?;
        for (k, v) in &overrides {
            crate::scenario::set_dotted(&mut table, k, crate::scenario::parse_value(k, v)?)?;
        }
        let small_text = toml::to_string(&table).map_err(|e| crate::Error::InvalidScenario {
            location: format!("{ORIGIN}: "),
            key: "(overrides)".into(),
            value: String::new(),
            reason: e.to_string(),
        })?;
        let small = Scenario::from_toml_str(&small_text, ORIGIN)?;
        let diameter = 2.0 * small.geometry.rest_radius;
        let factor = 0.25 / diameter;
        let elastic = scale_scenario(&small_text, ORIGIN, factor, Similarity::Elastic)?;
        let same = scale_scenario(&small_text, ORIGIN, factor, Similarity::SameMaterial)?;
        ctx.notes.push(format!(
            "claim 8: sma_1cm.toml scaled by s = {factor:.4} to 25 cm with elastic similarity: {}; the same-material copy (reported beside it): {}",
            scaled(&elastic.scaled_keys),
            scaled(&same.scaled_keys)
        ));
        let scenarios = [
            small.clone(),
            elastic.scenario.clone(),
            same.scenario.clone(),
        ];
        let outcomes = ctx.run(&scenarios)?;
        let bl: Vec<f64> = outcomes
            .iter()
            .map(|o| o.summary.body_lengths_per_cycle)
            .collect();
        let contact: Vec<f64> = outcomes
            .iter()
            .map(|o| o.summary.contact_fraction)
            .collect();
        let v = speeds(&outcomes);
        let failed = failed(&outcomes);
        let mut failures = failures(&outcomes);
        let same_material_failure = failures.pop().flatten();
        Ok(Numbers {
            diameter_m: vec![diameter, 2.0 * elastic.scenario.geometry.rest_radius],
            scale_factor: factor,
            body_lengths_per_cycle: bl[0..2].to_vec(),
            speed_m_per_s: v[0..2].to_vec(),
            contact_fraction: contact[0..2].to_vec(),
            failed: failed[0..2].to_vec(),
            failures,
            same_material_body_lengths_per_cycle: bl[2],
            same_material_contact_fraction: contact[2],
            same_material_failed: failed[2],
            same_material_failure,
            substep_s: scenarios.iter().map(|s| s.substep()).collect(),
        })
    }

    fn judge(n: &Numbers) -> Verdict {
        // body lengths per cycle are a speed x cycle time / length: the
        // speed's relative error (measured on the prototype; the worm and its
        // copy crawl by the same stick-slip contact)
        let u = SPEED_RELATIVE_UNCERTAINTY;
        let bl = &n.body_lengths_per_cycle;
        // near a standstill the error is the faster robot's (uncertainty::of_sign)
        let sign_margin = uncertainty::of_sign(bl, u);
        let moving = if bl.len() == 2 {
            Check::every(
                "moving",
                bl.iter()
                    .map(|&b| Check::compare("moving", b, Comparison::Above, 0.0, sign_margin))
                    .collect(),
            )
        } else {
            Check::flag("moving", false)
        };
        // |small / large - 1|: a ratio of two such figures
        let (gap, margin) = match bl[..] {
            [small, large] => (
                (small / large - 1.0).abs(),
                uncertainty::of_ratio(small, large, u),
            ),
            _ => (f64::NAN, f64::NAN),
        };
        Verdict::from_checks(vec![
            healthy(&n.failed),
            moving,
            Check::compare("agree", gap, Comparison::AtMost, SCALE_TOLERANCE, margin),
        ])
    }

    fn describe(n: &Numbers, verdict: &Verdict) -> Description {
        let bl = &n.body_lengths_per_cycle;
        let factor = n.scale_factor;
        let ratio = bl[0] / bl[1];
        let same_note = match &n.same_material_failure {
            Some(f) => format!(
                "the same-material 25 cm copy failed its health check ({})",
                f.check
            ),
            None if n.same_material_failed => {
                "the same-material 25 cm copy failed its health check".to_string()
            }
            None => format!(
                "the same-material 25 cm copy moves {:.4} body lengths per cycle",
                n.same_material_body_lengths_per_cycle
            ),
        };
        let labels = vec!["1 cm worm".to_string(), "25 cm elastic copy".to_string()];
        let reason = failure_reason(&labels, &n.failed, &n.failures).unwrap_or_else(|| {
            if verdict.all_passed() {
                format!(
                    "{:.4} vs {:.4} body lengths per cycle ({:+.1} %) with the mesh's stiffness scaled with its size; {same_note}",
                    bl[0],
                    bl[1],
                    100.0 * (ratio - 1.0)
                )
            } else if !verdict.passed("moving") {
                format!("a robot did not move forward; {same_note}")
            } else {
                format!(
                    "{:.4} vs {:.4} body lengths per cycle differ by {:+.1} %; {same_note}",
                    bl[0],
                    bl[1],
                    100.0 * (ratio - 1.0)
                )
            }
        });
        Description {
            title: "Kinematics are scale invariant: 1 cm and 25 cm robots move the same body lengths per cycle".into(),
            scenario: format!("{ORIGIN} and its copy scaled x{factor:.1}"),
            parameter: "scale (every length)".into(),
            values: format!("diameter {} m, {} m", n.diameter_m[0], n.diameter_m[1]),
            method: "body lengths per cycle of the centre of mass over the steady cycles; same angle, waves, contraction and cycle time; the 25 cm copy elastically similar (lengths x s, masses x s^3, Young's modulus x s, springs x s^2, substep x sqrt(s)); a same-material copy (modulus kept, springs x s) is reported beside it".into(),
            criterion: format!(
                "the 1 cm worm and its elastically similar 25 cm copy healthy and moving forward; their body lengths per cycle within {:.0} % of each other",
                100.0 * SCALE_TOLERANCE
            ),
            headline: format!(
                "body lengths per cycle: 1 cm {:.4} ± {:.4}, 25 cm (stiffness scaled) {:.4} ± {:.4}, 25 cm (same material) {}",
                bl[0],
                uncertainty::of_value(bl[0], SPEED_RELATIVE_UNCERTAINTY),
                bl[1],
                uncertainty::of_value(bl[1], SPEED_RELATIVE_UNCERTAINTY),
                if n.same_material_failed {
                    "failed".to_string()
                } else {
                    format!("{:.4}", n.same_material_body_lengths_per_cycle)
                }
            ),
            error_band: format!(
                "body lengths per cycle {} each (SPEED_RELATIVE_UNCERTAINTY, measured on the prototype; the worm and its copy run at their own substeps {} s); their ratio: {} points (both in quadrature)",
                percent(SPEED_RELATIVE_UNCERTAINTY),
                n.substep_s
                    .iter()
                    .map(|h| format!("{h:.3e}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                verdict
                    .check("agree")
                    .margin
                    .map_or("-".into(), |m| format!("± {:.1}", 100.0 * m))
            ),
            reason,
            figures: vec![],
            notes: vec![],
        }
    }
}
