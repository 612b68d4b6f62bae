//! Stage 3, strand bend: the sagitta of every strand triple.
//!
//! For consecutive strand nodes a, b, c the sagitta is
//! `s = x_b - (x_a + x_c) / 2`. Two scalar constraints hold it, both
//! functions of positions that are invariant under rigid motions, projected
//! with their exact gradients, so every correction keeps linear *and*
//! angular momentum (a frozen-frame form does not: it exerts a ghost torque
//! that rolls the tube):
//!
//! 1. **normal curvature**: `C_n = s . n - s0_n`, `n = v / |v|`,
//!    `v = t' x u'`, `t' = x_c - x_a` along the strand and `u' = x_q - x_p`
//!    along the crossing strand, so `n` is the mesh's surface normal at any
//!    scissor angle. With `P = (s - (s . n) n) / |v|`:
//!    `grad_b = n`, `grad_a = -n/2 - u' x P`, `grad_c = -n/2 + u' x P`,
//!    `grad_q = P x t'`, `grad_p = -P x t'`. Skipped where `|v| = 0`
//!    (planar robots, whose turning vertices have no crossing strand).
//! 2. **sagitta length**: `C_s = |s| - s0`, `grad_b = e`,
//!    `grad_a = grad_c = -e / 2`, `e = s / |s|`; skipped where `|s| = 0`
//!    (a straight triple whose rest sagitta is 0 is then satisfied).
//!
//! Together they hold the strand's curvature toward the axis (which keeps
//! the tube round under its own weight) and in the surface. The gradient on
//! the middle node has unit length at any turning angle, unlike the
//! outer-distance form whose leverage vanishes as a triple straightens.
//! XPBD: `dlambda = -C / (sum_i w_i |grad_i|^2 + compliance / h^2)`.

use super::RobotView;
use crate::model::{BendConstraint, Model, RobotInfo};
use glam::Vec3;

/// The sagitta vector of a triple.
#[inline]
pub fn sagitta(xa: Vec3, xb: Vec3, xc: Vec3) -> Vec3 {
    xb - (xa + xc) * 0.5
}

/// Unnormalised surface normal `v = (x_c - x_a) x (x_q - x_p)`.
#[inline]
pub fn surface_normal(xa: Vec3, xc: Vec3, xp: Vec3, xq: Vec3) -> Vec3 {
    (xc - xa).cross(xq - xp)
}

/// `|v|` below this (m^2) means there is no crossing strand (planar robot).
pub const NORMAL_EPSILON: f32 = 1e-12;

/// Rest values `(s0, s0_n)` of a triple.
pub fn rest_values(xa: Vec3, xb: Vec3, xc: Vec3, xp: Vec3, xq: Vec3) -> (f32, f32) {
    let s = sagitta(xa, xb, xc);
    let v = surface_normal(xa, xc, xp, xq);
    let vl = v.length();
    let normal = if vl > NORMAL_EPSILON {
        s.dot(v / vl)
    } else {
        0.0
    };
    (s.length(), normal)
}

/// Projects one bend constraint (normal curvature, then sagitta length).
#[inline]
pub fn project_bend(
    c: &BendConstraint,
    base: u32,
    position: &mut [[f32; 3]],
    inv_mass: &[f32],
    h: f32,
) {
    let (a, b, cc) = (
        (c.a - base) as usize,
        (c.b - base) as usize,
        (c.c - base) as usize,
    );
    let (p, q) = ((c.p - base) as usize, (c.q - base) as usize);
    let (wa, wb, wc) = (inv_mass[a], inv_mass[b], inv_mass[cc]);
    let alpha_tilde = c.compliance / (h * h);
    // 1. normal curvature (5 nodes)
    if p != q {
        let xa = Vec3::from_array(position[a]);
        let xb = Vec3::from_array(position[b]);
        let xc = Vec3::from_array(position[cc]);
        let xp = Vec3::from_array(position[p]);
        let xq = Vec3::from_array(position[q]);
        let t = xc - xa;
        let u = xq - xp;
        let v = t.cross(u);
        let vl = v.length();
        if vl > NORMAL_EPSILON {
            let n = v / vl;
            let s = sagitta(xa, xb, xc);
            let sn = s.dot(n);
            let perp = (s - n * sn) / vl;
            let g_ac = u.cross(perp);
            let g_q = perp.cross(t);
            let g_a = n * -0.5 - g_ac;
            let g_c = n * -0.5 + g_ac;
            let (wp, wq) = (inv_mass[p], inv_mass[q]);
            let denominator = wb
                + wa * g_a.length_squared()
                + wc * g_c.length_squared()
                + (wp + wq) * g_q.length_squared()
                + alpha_tilde;
            if denominator > 0.0 {
                let dlambda = -(sn - c.rest_sagitta_normal) / denominator;
                position[b] = (xb + n * (wb * dlambda)).to_array();
                position[a] = (xa + g_a * (wa * dlambda)).to_array();
                position[cc] = (xc + g_c * (wc * dlambda)).to_array();
                position[q] = (xq + g_q * (wq * dlambda)).to_array();
                position[p] = (xp - g_q * (wp * dlambda)).to_array();
            }
        }
    }
    // 2. sagitta length (3 nodes)
    let xa = Vec3::from_array(position[a]);
    let xb = Vec3::from_array(position[b]);
    let xc = Vec3::from_array(position[cc]);
    let s = sagitta(xa, xb, xc);
    let length = s.length();
    if length <= 1e-9 {
        return;
    }
    let e = s / length;
    let denominator = wb + 0.25 * (wa + wc) + alpha_tilde;
    if denominator <= 0.0 {
        return;
    }
    let dlambda = -(length - c.rest_sagitta) / denominator;
    position[b] = (xb + e * (wb * dlambda)).to_array();
    position[a] = (xa - e * (0.5 * wa * dlambda)).to_array();
    position[cc] = (xc - e * (0.5 * wc * dlambda)).to_array();
}

/// Projects every bend constraint of one robot once, in colour order.
pub fn bend(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let base = robot.robot_node_start;
    for colour in &robot.bend_colours {
        for c in &model.bend[colour.start as usize..colour.end as usize] {
            project_bend(c, base, view.position, inv_mass, h);
        }
    }
}
