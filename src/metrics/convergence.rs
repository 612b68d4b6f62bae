//! Richardson extrapolation of a figure measured at substeps h, h/2, h/4
//! (`braidworm converge`): whether a number is converged, and how far the
//! value at h is from the limit h -> 0.
//!
//! With `f(h) = f* + C h^p + ...`, three values `f1 = f(h)`, `f2 = f(h/2)`,
//! `f3 = f(h/4)` give the observed order `p = log2((f1 - f2) / (f2 - f3))`
//! and the estimate `f* = f3 + (f3 - f2) / (2^p - 1)`. Where the differences
//! change sign or vanish (the figure is not yet in its asymptotic range, or
//! is converged to rounding) no order is observed and the estimate is
//! `f3`; the error at h is then `f1 - f3`, the spread of the three.

use super::Summary;
use serde::Serialize;

/// A headline figure of a summary, as `braidworm converge` and `braidworm
/// sweep --error-estimate` report its convergence.
#[derive(Debug, Clone, Copy)]
pub struct Headline {
    /// The figure in words (`converge`'s table).
    pub name: &'static str,
    /// The [`Summary`] field it is (its `results.csv` column).
    pub column: &'static str,
    /// Unit (`-` for none).
    pub unit: &'static str,
    /// Its value in a summary.
    pub value: fn(&Summary) -> f64,
}

/// The headline figures whose convergence in the substep is reported.
pub const HEADLINE: &[Headline] = &[
    Headline {
        name: "speed",
        column: "speed_m_per_s",
        unit: "m/s",
        value: |s| s.speed_m_per_s,
    },
    Headline {
        name: "stride per cycle",
        column: "stride_per_cycle_m",
        unit: "m",
        value: |s| s.stride_per_cycle_m,
    },
    Headline {
        name: "slip ratio",
        column: "slip_ratio",
        unit: "-",
        value: |s| s.slip_ratio,
    },
    Headline {
        name: "fitted Q",
        column: "fitted_q",
        unit: "-",
        value: |s| s.fitted_q,
    },
    Headline {
        name: "peak cable tension",
        column: "peak_cable_tension_n",
        unit: "N",
        value: |s| s.peak_cable_tension_n,
    },
    Headline {
        name: "p99 cable tension",
        column: "p99_cable_tension_n",
        unit: "N",
        value: |s| s.p99_cable_tension_n,
    },
    Headline {
        name: "max strand strain",
        column: "max_strand_strain",
        unit: "-",
        value: |s| s.max_strand_strain,
    },
];

/// The relative error at h of a figure from its values at h and h/2 alone
/// (`braidworm sweep --error-estimate`): the Richardson estimate of a
/// first-order error, `f* = 2 f(h/2) - f(h)`, and `(f(h) - f*) / |f*|`.
/// First order is the conservative choice: it is the order of XPBD with
/// one iteration per substep, and for a figure that converges faster (the
/// strain: second order) it overstates the error by at most 2x. `None`
/// when either value is not finite or the estimate is 0.
pub fn two_step_relative_error(at_h: f64, at_half_h: f64) -> Option<f64> {
    let estimate = 2.0 * at_half_h - at_h;
    (at_h.is_finite() && at_half_h.is_finite() && estimate != 0.0)
        .then(|| (at_h - estimate) / estimate.abs())
}

/// A figure at h, h/2, h/4 and its extrapolation to h -> 0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Richardson {
    /// The values at h, h/2, h/4 (in the figure's unit).
    pub values: [f64; 3],
    /// Observed order of convergence `p`, when the three values show one.
    pub order: Option<f64>,
    /// Estimate of the value at h -> 0.
    pub estimate: f64,
    /// `(f(h) - estimate) / |estimate|` (0 when the estimate is 0 and f(h) too).
    pub relative_error: f64,
}

/// Orders outside this range are not believed (a near-zero denominator, or
/// values still far from the asymptotic range).
const BELIEVABLE_ORDER: std::ops::RangeInclusive<f64> = 0.3..=6.0;

/// Extrapolates `values` = f(h), f(h/2), f(h/4).
pub fn richardson(values: [f64; 3]) -> Richardson {
    let [f1, f2, f3] = values;
    let (d1, d2) = (f1 - f2, f2 - f3);
    let order = if d1 != 0.0 && d2 != 0.0 && d1.signum() == d2.signum() {
        let p = (d1 / d2).log2();
        BELIEVABLE_ORDER.contains(&p).then_some(p)
    } else {
        None
    };
    let estimate = match order {
        Some(p) => f3 + (f3 - f2) / (2f64.powf(p) - 1.0),
        None => f3,
    };
    let relative_error = if estimate != 0.0 {
        (f1 - estimate) / estimate.abs()
    } else if f1 == 0.0 {
        0.0
    } else {
        f64::INFINITY
    };
    Richardson {
        values,
        order,
        estimate,
        relative_error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_order_sequence_extrapolates_exactly() {
        let f = |h: f64| 1.5 + 3.0 * h * h;
        let r = richardson([f(0.1), f(0.05), f(0.025)]);
        assert!((r.order.unwrap() - 2.0).abs() < 1e-9);
        assert!((r.estimate - 1.5).abs() < 1e-12);
        assert!((r.relative_error - 0.03 / 1.5).abs() < 1e-12);
    }

    #[test]
    fn first_order_sequence_from_below() {
        let f = |h: f64| 2.0 - 4.0 * h;
        let r = richardson([f(0.01), f(0.005), f(0.0025)]);
        assert!((r.order.unwrap() - 1.0).abs() < 1e-9);
        assert!((r.estimate - 2.0).abs() < 1e-12);
        assert!(r.relative_error < 0.0);
    }

    #[test]
    fn two_step_error_is_exact_for_a_first_order_error() {
        let f = |h: f64| 2.0 - 4.0 * h;
        let e = two_step_relative_error(f(0.01), f(0.005)).unwrap();
        assert!((e - (f(0.01) - 2.0) / 2.0).abs() < 1e-12);
        assert_eq!(two_step_relative_error(1.0, f64::NAN), None);
        assert_eq!(two_step_relative_error(2.0, 1.0), None);
    }

    #[test]
    fn every_headline_is_a_results_column() {
        for h in HEADLINE {
            assert!(
                crate::sweep::METRICS.iter().any(|m| m.column == h.column),
                "{}",
                h.column
            );
        }
    }

    #[test]
    fn oscillating_or_flat_values_show_no_order() {
        let r = richardson([1.0, 1.1, 1.05]);
        assert_eq!(r.order, None);
        assert_eq!(r.estimate, 1.05);
        let r = richardson([1.0, 1.0, 1.0]);
        assert_eq!(r.order, None);
        assert_eq!(r.relative_error, 0.0);
    }
}
