//! How the scenario's keys follow a geometric scale factor `s`: one table,
//! [`SCALE_RULES`], used by a sweep's `scale` (same material, on the parsed
//! scenario: [`scale_in_place`]) and by `reproduce`'s scaled scenarios
//! (either similarity, on the TOML text: `crate::reproduce::scale`).
//!
//! A key scales by `s^(length_power + modulus_power * m)`, with `m = 0` for
//! the same material at every size ([`Similarity::SameMaterial`]) and
//! `m = 1` when moduli scale with size so that elastic forces keep their
//! ratio to weight ([`Similarity::Elastic`]). Lengths go by `s`, a linear
//! density (kg/m, a cross-section) by `s^2`, lumped masses by `s^3`, the
//! wave speed by `s` (the cycle time is kept); a modulus is kept (same
//! material) or goes by `s` (elastic); a spring's stiffness (`E A / L`) by
//! `s` or `s^2`. Keys not in the table (angles, `c_max`, friction, gravity,
//! counts, times, names) are kept.

use super::Scenario;

/// How the material follows the size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Similarity {
    /// The same material at every size.
    SameMaterial,
    /// Moduli scaled with size, so elastic forces keep their ratio to weight.
    Elastic,
}

/// How one key scales.
#[derive(Debug, Clone, Copy)]
pub struct ScaleRule {
    /// Dotted key.
    pub key: &'static str,
    /// Power of `s` at the same material.
    pub length_power: i32,
    /// Power of `s` added per power of the modulus (1 for moduli and
    /// springs: they scale with the modulus under elastic similarity).
    pub modulus_power: i32,
    /// The field in a parsed scenario (`None` when it is unset).
    pub field: fn(&mut Scenario) -> Option<&mut f64>,
}

impl ScaleRule {
    /// The power of `s` of this key under `similarity`.
    pub fn exponent(&self, similarity: Similarity) -> i32 {
        let modulus = match similarity {
            Similarity::SameMaterial => 0,
            Similarity::Elastic => 1,
        };
        self.length_power + self.modulus_power * modulus
    }
}

const fn rule(
    key: &'static str,
    length_power: i32,
    modulus_power: i32,
    field: fn(&mut Scenario) -> Option<&mut f64>,
) -> ScaleRule {
    ScaleRule {
        key,
        length_power,
        modulus_power,
        field,
    }
}

/// Every scenario key that a geometric scale changes (under some
/// similarity), with its powers of `s`.
pub static SCALE_RULES: &[ScaleRule] = &[
    rule("geometry.rest_radius", 1, 0, |s| {
        Some(&mut s.geometry.rest_radius)
    }),
    rule("geometry.length", 1, 0, |s| Some(&mut s.geometry.length)),
    rule("geometry.d", 1, 0, |s| Some(&mut s.geometry.d)),
    rule("material.strand_radius", 1, 0, |s| {
        Some(&mut s.material.strand_radius)
    }),
    rule("material.linear_density", 2, 0, |s| {
        Some(&mut s.material.linear_density)
    }),
    rule("material.hoop_mass", 3, 0, |s| {
        Some(&mut s.material.hoop_mass)
    }),
    rule("material.head_mass", 3, 0, |s| {
        Some(&mut s.material.head_mass)
    }),
    rule("material.tail_mass", 3, 0, |s| {
        Some(&mut s.material.tail_mass)
    }),
    rule("material.youngs_modulus", 0, 1, |s| {
        Some(&mut s.material.youngs_modulus)
    }),
    rule("material.spring_stiffness", 1, 1, |s| {
        Some(&mut s.material.spring_stiffness)
    }),
    rule("material.ring_spring_stiffness", 1, 1, |s| {
        Some(&mut s.material.ring_spring_stiffness)
    }),
    rule("actuation.hoop_stiffness", 1, 1, |s| {
        Some(&mut s.actuation.hoop_stiffness)
    }),
    rule("actuation.wave_speed", 1, 0, |s| {
        s.actuation.wave_speed.as_mut()
    }),
    rule("pipe.radius", 1, 0, |s| {
        s.pipe.as_mut().map(|p| &mut p.radius)
    }),
    rule("volume.bulk_modulus", 0, 1, |s| {
        s.volume.as_mut().map(|v| &mut v.bulk_modulus)
    }),
];

/// The rule of `key`, if a scale changes it.
pub fn scale_rule(key: &str) -> Option<&'static ScaleRule> {
    SCALE_RULES.iter().find(|r| r.key == key)
}

/// Whether a scale under `similarity` changes `key`.
pub fn is_scaled(key: &str, similarity: Similarity) -> bool {
    scale_rule(key).is_some_and(|r| r.exponent(similarity) != 0)
}

/// Multiplies every key of `scenario` in [`SCALE_RULES`] by its power of
/// `s` (keys whose power is 0 are left as they are).
pub fn scale_in_place(scenario: &mut Scenario, s: f64, similarity: Similarity) {
    for rule in SCALE_RULES {
        let e = rule.exponent(similarity);
        if e == 0 {
            continue;
        }
        if let Some(v) = (rule.field)(scenario) {
            *v *= s.powi(e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_name_scenario_keys_once() {
        for (i, r) in SCALE_RULES.iter().enumerate() {
            assert!(super::super::ranges::entry(r.key).is_some(), "{}", r.key);
            assert!(
                SCALE_RULES[..i].iter().all(|o| o.key != r.key),
                "{} twice",
                r.key
            );
        }
    }

    #[test]
    fn same_material_scales_the_lengths_masses_springs_and_wave_speed() {
        let mut scaled: Vec<(&str, i32)> = SCALE_RULES
            .iter()
            .map(|r| (r.key, r.exponent(Similarity::SameMaterial)))
            .filter(|&(_, e)| e != 0)
            .collect();
        scaled.sort();
        let mut expected = vec![
            ("geometry.rest_radius", 1),
            ("geometry.length", 1),
            ("geometry.d", 1),
            ("material.strand_radius", 1),
            ("material.linear_density", 2),
            ("material.hoop_mass", 3),
            ("material.head_mass", 3),
            ("material.tail_mass", 3),
            ("material.spring_stiffness", 1),
            ("material.ring_spring_stiffness", 1),
            ("actuation.hoop_stiffness", 1),
            ("pipe.radius", 1),
            ("actuation.wave_speed", 1),
        ];
        expected.sort();
        assert_eq!(scaled, expected);
        let elastic = |key| scale_rule(key).unwrap().exponent(Similarity::Elastic);
        assert_eq!(elastic("material.youngs_modulus"), 1);
        assert_eq!(elastic("material.spring_stiffness"), 2);
        assert_eq!(elastic("volume.bulk_modulus"), 1);
    }

    #[test]
    fn powers_are_exact_products() {
        for s in [0.04f64, 0.5, 3.0, 7.3] {
            let e = |n: i32| std::hint::black_box(n);
            assert_eq!(s.powi(e(1)), s);
            assert_eq!(s.powi(e(2)), s * s);
            assert_eq!(s.powi(e(3)), s * s * s);
        }
    }
}
