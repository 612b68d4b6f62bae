//! The XPBD distance projection shared by strand stretch, strand bend
//! (outer nodes of a triple) and return springs.
//!
//! `C = |x_a - x_b| - l0`, `grad_a C = n = (x_a - x_b) / |x_a - x_b|`,
//! `grad_b C = -n`; with one iteration per substep the multiplier starts at
//! zero, so `dlambda = -C / (w_a + w_b + compliance / h^2)` and
//! `x_a += w_a n dlambda`, `x_b -= w_b n dlambda`. Corrections sum to zero
//! (weighted by mass), so momentum is kept.

use super::relative;
use crate::model::DistanceConstraint;
use glam::Vec3;

/// Value `C = |x_a - x_b| - l0` and gradients (a, b), or `None` for
/// coincident nodes.
#[inline]
pub fn distance_gradient(xa: Vec3, xb: Vec3, rest_length: f32) -> Option<(f32, [Vec3; 2])> {
    let delta = xa - xb;
    let length = delta.length();
    if length <= 1e-12 {
        return None;
    }
    let n = delta / length;
    Some((length - rest_length, [n, -n]))
}

/// Projects one distance constraint on the substep displacements; `base`
/// is the robot's first global node. `tension_only` skips compressed
/// constraints (springs). Returns the multiplier `dlambda` (m kg).
#[inline]
pub fn project_distance(
    c: &DistanceConstraint,
    base: u32,
    position: &[[f32; 3]],
    displacement: &mut [[f32; 3]],
    inv_mass: &[f32],
    h: f32,
    tension_only: bool,
) -> f32 {
    let a = (c.a - base) as usize;
    let b = (c.b - base) as usize;
    let wa = inv_mass[a];
    let wb = inv_mass[b];
    let delta = relative(position, displacement, a, b);
    let Some((violation, [n, _])) = distance_gradient(delta, Vec3::ZERO, c.rest_length) else {
        return 0.0;
    };
    if tension_only && violation <= 0.0 {
        return 0.0;
    }
    let alpha_tilde = c.compliance / (h * h);
    let denominator = wa + wb + alpha_tilde;
    if denominator <= 0.0 {
        return 0.0;
    }
    let dlambda = -violation / denominator;
    let da = Vec3::from_array(displacement[a]) + n * (wa * dlambda);
    let db = Vec3::from_array(displacement[b]) - n * (wb * dlambda);
    displacement[a] = da.to_array();
    displacement[b] = db.to_array();
    dlambda
}
