//! Strain against the vertex angle, Fig. 12.

use super::{alpha_from_degrees, check_alpha, check_d, rename, FourBar};
use crate::error::{Error, Result};

/// One point of the strain-vs-angle sweep of Fig. 12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaSweepPoint {
    /// Vertex angle `alpha` in rad.
    pub alpha: f64,
    /// The same angle in degrees.
    pub alpha_deg: f64,
    /// Axial strain `eps`, eq. (8) (dimensionless).
    pub strain: f64,
    /// Axial diagonal `e'` under the contraction, eq. (5) (unit of `d`).
    pub axial_length: f64,
    /// Rest axial diagonal `e`, eq. (7) (unit of `d`).
    pub rest_axial_length: f64,
}

/// `steps` equally spaced values from `from` to `to`, both included exactly.
fn grid(from: f64, to: f64, steps: usize) -> impl Iterator<Item = f64> {
    (0..steps).map(move |i| {
        if i + 1 == steps {
            to
        } else {
            from + (to - from) * i as f64 / (steps - 1) as f64
        }
    })
}

/// Checks the order of the sweep's ends and its number of steps.
fn check_sweep(from: f64, to: f64, to_name: &str, steps: usize) -> Result<()> {
    if from >= to {
        return Err(Error::out_of_domain(
            to_name,
            to,
            format!("greater than the start of the sweep, {from}"),
            "the sweep runs from the smaller to the larger angle",
        ));
    }
    if steps < 2 {
        return Err(Error::out_of_domain(
            "steps",
            steps,
            "at least 2",
            "a sweep needs both of its end points",
        ));
    }
    Ok(())
}

/// The sweep at the given `(alpha, alpha_deg)` pairs, `c` already checked.
fn sweep_at(
    c: f64,
    d: f64,
    angles: impl Iterator<Item = (f64, f64)>,
) -> Result<Vec<AlphaSweepPoint>> {
    angles
        .map(|(alpha, alpha_deg)| {
            let cell = FourBar::new(d, alpha)?;
            Ok(AlphaSweepPoint {
                alpha,
                alpha_deg,
                strain: cell.strain(c)?,
                axial_length: cell.axial_length(c)?,
                rest_axial_length: cell.rest_axial_length(),
            })
        })
        .collect()
}

/// The paper's Fig. 12: strain against the initial angle at a fixed hoop
/// contraction `c` and diagonal `d`, on `steps >= 2` equally spaced angles
/// from `alpha_from` to `alpha_to` (rad, both strictly inside `(0, pi)`,
/// `alpha_from < alpha_to`), both ends included. Requires `0 <= c < d`
/// (`c` is fixed, so this does not depend on the angle).
pub fn alpha_sweep(
    c: f64,
    d: f64,
    alpha_from: f64,
    alpha_to: f64,
    steps: usize,
) -> Result<Vec<AlphaSweepPoint>> {
    let d = check_d(d)?;
    let from = check_alpha(alpha_from).map_err(|e| rename(e, "alpha_from"))?;
    let to = check_alpha(alpha_to).map_err(|e| rename(e, "alpha_to"))?;
    check_sweep(from, to, "alpha_to", steps)?;
    let c = FourBar::new(d, from)?.check_contraction(c)?;
    sweep_at(c, d, grid(from, to, steps).map(|a| (a, a.to_degrees())))
}

/// [`alpha_sweep`] with the angles in degrees, `0 < from_deg < to_deg <
/// 180`; the grid is laid out in degrees, so round values stay exact
/// (errors name `from_deg`, `to_deg`, `steps`, `c`, `d`).
pub fn alpha_sweep_deg(
    c: f64,
    d: f64,
    from_deg: f64,
    to_deg: f64,
    steps: usize,
) -> Result<Vec<AlphaSweepPoint>> {
    let d = check_d(d)?;
    alpha_from_degrees(from_deg).map_err(|e| rename(e, "from_deg"))?;
    alpha_from_degrees(to_deg).map_err(|e| rename(e, "to_deg"))?;
    check_sweep(from_deg, to_deg, "to_deg", steps)?;
    let c = FourBar::from_degrees(d, from_deg)?.check_contraction(c)?;
    sweep_at(
        c,
        d,
        grid(from_deg, to_deg, steps).map(|a| (a.to_radians(), a)),
    )
}
