//! The numerical error band of the claims' numbers: one relative
//! uncertainty per kind of measured quantity, and how it propagates into
//! the figures a criterion compares (a difference, a ratio, a spread). A
//! check whose value lies within its margin of its bound is "uncertain"
//! ([`super::Check::compare`]).
//!
//! Every propagation treats the robots of a batch as independent: each
//! settles into its own contact pattern, so their errors do not cancel in a
//! difference (the systematic part that would cancel, the step's bias, is
//! not counted either; it is the smaller one below the accuracy bound).

/// Relative numerical uncertainty of a robot's steady speed measured over a
/// few steady cycles at the shipped substep (and of what is proportional to
/// it: the stride per cycle, the body lengths per cycle, the mean speed of
/// a fitted path).
///
/// Measured on the prototype over 9 steady cycles: between nearby substeps
/// below the accuracy bound (`omega h` from 1.0 down to 0.25) the mean
/// speed moves by ±1.5 % (17.82, 18.36, 18.11, 17.86 mm/s), more than its
/// standard error over the cycles (0.05–0.12 mm/s): the stick-slip gait
/// settles into a slightly different contact pattern at a slightly
/// different step, so the speed is known to about that band and not better
/// (docs/physics.md, "Cable tension": over three steady cycles the speed
/// scatters by about 1 % from run to run of nearby substeps). 2 % covers
/// the measured ±1.5 % with the shorter windows `reproduce` runs.
pub const SPEED_RELATIVE_UNCERTAINTY: f64 = 0.02;

/// Relative numerical uncertainty of the frame-filtered peak cable tension
/// (`peak_cable_tension_n`, claim 9).
///
/// It converges monotonically, at about first order, and lies below its
/// h -> 0 limit: 7 % for the prototype at a substep of 1.25e-4 s
/// (docs/physics.md, "Cable tension": 12.3, 13.1, 13.2 N at h, h/2, h/4),
/// 3–4 % at the automatic substep of issue 13 (about 6.5e-5 s for the
/// prototype). The robots claim 9 compares differ only in their
/// angle, so most of that bias is common to them; 4 % is the part left
/// when it is not.
pub const TENSION_RELATIVE_UNCERTAINTY: f64 = 0.04;

/// Relative uncertainty of the quasi-static axial strain of a free mesh
/// (Fig. 12's points, claim 9).
///
/// At Fig. 12's full setup (16 strands per family, 0.6 m, a 4 s ramp,
/// substep 6.25e-5 s) the simulated strain matches eq. (8) within 1.2 %
/// for alpha 40–90 deg and c/d 0.05–0.2 (tests/physics.rs,
/// `quasi_static_strain_matches_equation_8`, which allows 2 %): its whole
/// error against the exact kinematics, the numerical part included, is at
/// most that.
pub const STRAIN_RELATIVE_UNCERTAINTY: f64 = 0.02;

/// Uncertainty of one measured value with relative uncertainty `rel`.
pub fn of_value(v: f64, rel: f64) -> f64 {
    rel * v.abs()
}

/// Uncertainty of the sign of each of `v`: a relative error vanishes at a
/// standstill, but the gait's scatter does not, so it is taken at the
/// largest `|v|` of the set, `rel max |v|` (one margin for all of them).
pub fn of_sign(v: &[f64], rel: f64) -> f64 {
    rel * v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Uncertainty of `a - b` (or `a + b`) of two independent values with
/// relative uncertainty `rel`: their errors in quadrature,
/// `rel sqrt(a^2 + b^2)`.
pub fn of_difference(a: f64, b: f64, rel: f64) -> f64 {
    rel * a.hypot(b)
}

/// Uncertainty of `a / b` of two independent values with relative
/// uncertainty `rel`: their relative errors in quadrature,
/// `|a / b| rel sqrt(2)`.
pub fn of_ratio(a: f64, b: f64, rel: f64) -> f64 {
    (a / b).abs() * rel * std::f64::consts::SQRT_2
}

/// Uncertainty of `v[i] / mean(v) - 1`, each `v[j]` with relative
/// uncertainty `rel`, the mean including `v[i]` itself. With weights
/// `w_j = v_j / sum(v)`, `d ln(v_i / mean) = (1 - w_i) e_i - sum_{j != i}
/// w_j e_j`, so its relative error is `rel sqrt((1 - w_i)^2 + sum_{j != i}
/// w_j^2)` (equal speeds: `rel sqrt((N - 1) / N)`).
pub fn of_deviation_from_mean(v: &[f64], i: usize, rel: f64) -> f64 {
    let sum: f64 = v.iter().sum();
    let mean = sum / v.len() as f64;
    let w = |j: usize| v[j] / sum;
    let others: f64 = (0..v.len()).filter(|&j| j != i).map(|j| w(j) * w(j)).sum();
    (v[i] / mean).abs() * rel * ((1.0 - w(i)).powi(2) + others).sqrt()
}

/// The speeds' relative uncertainty a claim uses: the constant, or the
/// relative difference `measured` between the robot at its substep and at
/// half of it where that is larger (a NaN difference, no twin, counts as
/// none).
pub fn speed_band(measured: f64) -> f64 {
    if measured.is_finite() {
        SPEED_RELATIVE_UNCERTAINTY.max(measured.abs())
    } else {
        SPEED_RELATIVE_UNCERTAINTY
    }
}

/// `± x %` of a relative uncertainty.
pub fn percent(rel: f64) -> String {
    format!("± {:.1} %", 100.0 * rel)
}
