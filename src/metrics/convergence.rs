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

use serde::Serialize;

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
    fn oscillating_or_flat_values_show_no_order() {
        let r = richardson([1.0, 1.1, 1.05]);
        assert_eq!(r.order, None);
        assert_eq!(r.estimate, 1.05);
        let r = richardson([1.0, 1.0, 1.0]);
        assert_eq!(r.order, None);
        assert_eq!(r.relative_error, 0.0);
    }
}
