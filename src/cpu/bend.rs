//! Strand bend (and ring bend): the sagitta of a node triple keeps
//! its rest length.
//!
//! For consecutive nodes a, b, c (along a strand, or around a ring) the
//! sagitta is `s = x_b - (x_a + x_c) / 2` and the constraint is
//! `C = |s| - s0`, with `grad_b C = e`, `grad_a C = grad_c C = -e / 2`,
//! `e = s / |s|`. The corrections sum to zero and are parallel to `s`, so
//! linear and angular momentum are kept. The gradient on the middle node
//! has unit length at any turning angle, so the constraint is as well
//! conditioned as a stretch constraint, unlike the outer-distance form
//! `|x_a - x_c|`, whose leverage on a bend vanishes as the triple
//! straightens. Where `|s| = 0` the gradient is undefined and the constraint
//! is skipped (guarded): a straight triple whose rest sagitta is 0 is then
//! satisfied. XPBD: `dlambda = -C / (w_b + (w_a + w_c) / 4 + compliance / h^2)`.
//!
//! (A form that also held the sagitta's direction against the surface
//! normal, `s . n` with `n` from the crossing strand, was tried: with exact
//! gradients it still fed energy into a free mesh every substep, so the
//! tube's roundness comes from ring bending instead; see [`crate::builder`].)

use super::{relative, RobotView};
use crate::model::{BendConstraint, Model, RobotInfo};
use glam::Vec3;
use std::cell::RefCell;

/// The sagitta vector of a triple.
#[inline]
pub fn sagitta(xa: Vec3, xb: Vec3, xc: Vec3) -> Vec3 {
    xb - (xa + xc) * 0.5
}

/// `|s|` at or below this (m) leaves the constraint unprojected.
pub const SAGITTA_EPSILON: f32 = 1e-9;

/// Value `C = |s| - s0` and gradients (a, b, c) of a bend constraint, or
/// `None` where `|s| <= SAGITTA_EPSILON`.
#[inline]
pub fn bend_gradient(xa: Vec3, xb: Vec3, xc: Vec3, rest_sagitta: f32) -> Option<(f32, [Vec3; 3])> {
    let s = sagitta(xa, xb, xc);
    let length = s.length();
    if length <= SAGITTA_EPSILON {
        return None;
    }
    let e = s * (1.0 / length);
    Some((length - rest_sagitta, [e * -0.5, e, e * -0.5]))
}

/// The sagitta of nodes a, b, c during a substep, formed from differences
/// so the displacements keep their precision:
/// `s = ((x_b - x_a) + (x_b - x_c)) / 2`.
#[inline]
pub fn sagitta_of(
    position: &[[f32; 3]],
    displacement: &[[f32; 3]],
    a: usize,
    b: usize,
    c: usize,
) -> Vec3 {
    (relative(position, displacement, b, a) + relative(position, displacement, b, c)) * 0.5
}

/// Projects one bend constraint on the substep displacements, `lambda`
/// (m kg) being the multiplier the constraint has accumulated over the
/// substep's earlier sweeps (0 in the first); returns `dlambda` (m kg):
/// `dlambda = (-C - alpha~ lambda) / (w_b + (w_a + w_c) / 4 + alpha~)`,
/// `alpha~ = compliance / h^2` (XPBD, Macklin et al. 2016, eq. 18). Without
/// the `alpha~ lambda` term every sweep would pull the constraint to its
/// rest shape afresh, and `n` sweeps would make the set up to `n` times
/// stiffer than its compliance (docs/physics.md "Bending: more sweeps").
#[inline]
pub fn project_bend(
    c: &BendConstraint,
    base: u32,
    position: &[[f32; 3]],
    displacement: &mut [[f32; 3]],
    inv_mass: &[f32],
    h: f32,
    lambda: f32,
) -> f32 {
    let (a, b, cc) = (
        (c.a - base) as usize,
        (c.b - base) as usize,
        (c.c - base) as usize,
    );
    let s = sagitta_of(position, displacement, a, b, cc);
    // bend_gradient of (0, s, 0) is that of the triple: it depends on s only.
    let Some((violation, [ga, gb, gc])) = bend_gradient(Vec3::ZERO, s, Vec3::ZERO, c.rest_sagitta)
    else {
        return 0.0;
    };
    let (wa, wb, wc) = (inv_mass[a], inv_mass[b], inv_mass[cc]);
    let alpha = c.compliance * (1.0 / (h * h));
    let denominator = wb + 0.25 * (wa + wc) + alpha;
    if denominator <= 0.0 {
        return 0.0;
    }
    let dlambda = (-violation - alpha * lambda) / denominator;
    let d = |i: usize| Vec3::from_array(displacement[i]);
    let (da, db, dc) = (d(a), d(b), d(cc));
    displacement[a] = (da + ga * (wa * dlambda)).to_array();
    displacement[b] = (db + gb * (wb * dlambda)).to_array();
    displacement[cc] = (dc + gc * (wc * dlambda)).to_array();
    dlambda
}

thread_local! {
    /// The bend stage's multipliers, one per bend constraint of the robot
    /// being stepped, accumulated over the sweeps of one substep (one per
    /// worker thread; no allocation per substep).
    static LAMBDA: RefCell<Vec<f32>> = const { RefCell::new(Vec::new()) };
}

/// Projects every bend constraint of one robot `bend_iterations` times
/// (Gauss-Seidel sweeps), in colour order, each constraint's multiplier
/// accumulated over the sweeps of the substep (XPBD), so the sweeps
/// converge on the substep's implicit solve instead of stiffening the set.
pub fn bend(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let base = robot.robot_node_start;
    let colours = &robot.bend_colours;
    let first = colours.iter().map(|r| r.start).min().unwrap_or(0) as usize;
    let end = colours.iter().map(|r| r.end).max().unwrap_or(0) as usize;
    LAMBDA.with_borrow_mut(|lambda| {
        lambda.clear();
        lambda.resize(end.saturating_sub(first), 0.0);
        for _ in 0..robot.params.bend_iterations.max(1) {
            for colour in &robot.bend_colours {
                let range = colour.start as usize..colour.end as usize;
                for (k, c) in model.bend[range.clone()].iter().enumerate() {
                    let l = &mut lambda[range.start - first + k];
                    *l += project_bend(c, base, view.position, view.displacement, inv_mass, h, *l);
                }
            }
        }
    });
}
