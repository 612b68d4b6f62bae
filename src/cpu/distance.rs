//! The XPBD distance projection shared by strand stretch, strand bend
//! (outer nodes of a triple) and return springs.
//!
//! `C = |x_a - x_b| - l0`, `grad_a C = n = (x_a - x_b) / |x_a - x_b|`,
//! `grad_b C = -n`; with one iteration per substep the multiplier starts at
//! zero, so `dlambda = -C / (w_a + w_b + compliance / h^2)` and
//! `x_a += w_a n dlambda`, `x_b -= w_b n dlambda`. Corrections sum to zero
//! (weighted by mass), so momentum is kept.

use crate::model::DistanceConstraint;
use glam::Vec3;

/// Projects one distance constraint; `base` is the robot's first global
/// node. `tension_only` skips compressed constraints (springs). Returns the
/// multiplier `dlambda` (m kg).
#[inline]
pub fn project_distance(
    c: &DistanceConstraint,
    base: u32,
    position: &mut [[f32; 3]],
    inv_mass: &[f32],
    h: f32,
    tension_only: bool,
) -> f32 {
    let a = (c.a - base) as usize;
    let b = (c.b - base) as usize;
    let wa = inv_mass[a];
    let wb = inv_mass[b];
    let xa = Vec3::from_array(position[a]);
    let xb = Vec3::from_array(position[b]);
    let delta = xa - xb;
    let length = delta.length();
    if length <= 1e-12 {
        return 0.0;
    }
    let violation = length - c.rest_length;
    if tension_only && violation <= 0.0 {
        return 0.0;
    }
    let alpha_tilde = c.compliance / (h * h);
    let denominator = wa + wb + alpha_tilde;
    if denominator <= 0.0 {
        return 0.0;
    }
    let dlambda = -violation / denominator;
    let n = delta / length;
    position[a] = (xa + n * (wa * dlambda)).to_array();
    position[b] = (xb - n * (wb * dlambda)).to_array();
    dlambda
}
