//! The hydrostatic skeleton (the paper's section IV.A): an
//! incompressible fluid between the mesh (skin) and a rigid payload. The
//! payload's own volume is constant, so holding the fluid's volume is
//! holding the volume the mesh encloses; one equality constraint per chamber,
//! `C = V(x) - V_0 = 0`.
//!
//! **The enclosed volume** of a chamber, rings `a..=b` of crossings, is the
//! tube through those rings: each ring's cross-section area `A_i` (the
//! shoelace area of its polygon projected on the y-z plane) and the axial
//! gap `D_i` between rings `i` and `i + 1` (the mean over the ring's nodes
//! of their x differences), summed by the trapezoid rule:
//! `V = sum_{i=a}^{b-1} (A_i + A_{i+1}) / 2 * D_i`. It is exact for a
//! prism and translation-invariant, and its gradient at node j of ring i
//! needs only that ring and its neighbours:
//!
//! - `dV/dx_ij = (1/N) [ (A_{i-1} + A_i) / 2 - (A_i + A_{i+1}) / 2 ]`
//!   (terms of rings outside the chamber dropped),
//! - `dV/dy_ij = s_i (z_{j+1} - z_{j-1}) / 2`, `dV/dz_ij = s_i (y_{j-1} - y_{j+1}) / 2`,
//!   with `s_i = dV/dA_i = (D_{i-1} + D_i) / 2` (same rule).
//!
//! All gradients come from the positions before any node moves (the ring's
//! displacements are copied first), so the corrections of one chamber are
//! one XPBD step of one constraint: `dlambda = -C / (sum w |grad|^2 + alpha~)`,
//! `alpha~ = compliance / h^2`, and `lambda / h^2` is the fluid's pressure.
//!
//! Neighbouring chambers share their boundary ring, so chambers are two
//! colours: the even ones, then the odd ones. A chamber's sums are one
//! serial loop (one GPU thread) in the same order on both sides; on the GPU
//! each node's correction is then computed and applied by the thread that
//! owns the node (shaders/volume.wgsl).

use super::RobotView;
use crate::model::{Model, RobotInfo, VolumeChamber};
use glam::Vec3;
use std::ops::RangeInclusive;

/// The most rings a hydrostatic body may have (per-thread arrays on the GPU).
pub const MAX_VOLUME_RINGS: usize = crate::model::MAX_VOLUME_RINGS as usize;
/// The most nodes on one ring (`strands_per_family <= 64`).
pub const MAX_RING_NODES: usize = 64;

/// Cross-section area of ring `ring` projected on the y-z plane (shoelace,
/// relative to the ring's first node), nodes at `position + displacement`.
fn ring_area(ring: &[u32], base: u32, position: &[[f32; 3]], displacement: &[[f32; 3]]) -> f32 {
    let n = ring.len();
    let rel = |j: usize| -> Vec3 {
        let a = (ring[j] - base) as usize;
        let o = (ring[0] - base) as usize;
        super::relative(position, displacement, a, o)
    };
    let mut twice = 0.0f32;
    for j in 1..n.saturating_sub(1) {
        let q = rel(j);
        let r = rel(j + 1);
        twice += q.y * r.z - r.y * q.z;
    }
    0.5 * twice
}

/// Mean axial gap from ring `a` to ring `b` (same node order), m.
fn ring_gap(
    a: &[u32],
    b: &[u32],
    base: u32,
    position: &[[f32; 3]],
    displacement: &[[f32; 3]],
) -> f32 {
    let mut sum = 0.0f32;
    for j in 0..a.len() {
        let pa = (a[j] - base) as usize;
        let pb = (b[j] - base) as usize;
        sum += (position[pb][0] - position[pa][0]) + (displacement[pb][0] - displacement[pa][0]);
    }
    sum / a.len() as f32
}

/// The volume of the tube through `rings[range]` (trapezoid rule over the
/// rings' cross-sections), nodes at `position + displacement` with global
/// indices from `base`.
pub fn chamber_volume(
    rings: &[Vec<u32>],
    range: RangeInclusive<usize>,
    base: u32,
    position: &[[f32; 3]],
    displacement: &[[f32; 3]],
) -> f32 {
    let (a, b) = (*range.start(), *range.end());
    let mut volume = 0.0f32;
    let mut area_prev = ring_area(&rings[a], base, position, displacement);
    for i in a..b {
        let area_next = ring_area(&rings[i + 1], base, position, displacement);
        let gap = ring_gap(&rings[i], &rings[i + 1], base, position, displacement);
        volume += 0.5 * (area_prev + area_next) * gap;
        area_prev = area_next;
    }
    volume
}

/// Gradient of the chamber volume at node j of a ring, from the ring's
/// positions `p` and displacements `d` (local arrays of the ring's nodes).
#[inline]
fn node_gradient(j: usize, n: usize, p: &[Vec3], d: &[Vec3], dv_dx: f32, dv_darea: f32) -> Vec3 {
    let next = (j + 1) % n;
    let prev = (j + n - 1) % n;
    // (x_{j+1} - x_{j-1}), differences first
    let across = (p[next] - p[prev]) + (d[next] - d[prev]);
    Vec3::new(
        dv_dx,
        dv_darea * (0.5 * across.z),
        dv_darea * (-0.5 * across.y),
    )
}

/// Projects one chamber once; returns the fluid pressure `lambda / h^2`, Pa.
pub fn project_chamber(
    robot: &RobotInfo,
    chamber: &VolumeChamber,
    view: &mut RobotView,
    inv_mass: &[f32],
    h: f32,
) -> f32 {
    let base = robot.robot_node_start;
    let (a, b) = (chamber.first_ring as usize, chamber.last_ring as usize);
    let rings = &robot.rings;
    let count = b - a + 1;
    // 1. cross-sections and gaps
    let mut area = [0.0f32; MAX_VOLUME_RINGS];
    let mut gap = [0.0f32; MAX_VOLUME_RINGS];
    for k in 0..count {
        area[k] = ring_area(&rings[a + k], base, view.position, view.displacement);
    }
    for k in 0..count - 1 {
        gap[k] = ring_gap(
            &rings[a + k],
            &rings[a + k + 1],
            base,
            view.position,
            view.displacement,
        );
    }
    let mut volume = 0.0f32;
    for k in 0..count - 1 {
        volume += 0.5 * (area[k] + area[k + 1]) * gap[k];
    }
    let violation = volume - chamber.rest_volume;
    // per-ring factors dV/dx (per node) and dV/dA
    let factors = |k: usize| -> (f32, f32) {
        let n = rings[a + k].len() as f32;
        let mut dv_dx = 0.0f32;
        let mut dv_darea = 0.0f32;
        if k > 0 {
            dv_dx += 0.5 * (area[k - 1] + area[k]);
            dv_darea += 0.5 * gap[k - 1];
        }
        if k + 1 < count {
            dv_dx -= 0.5 * (area[k] + area[k + 1]);
            dv_darea += 0.5 * gap[k];
        }
        (dv_dx / n, dv_darea)
    };
    let mut p = [Vec3::ZERO; MAX_RING_NODES];
    let mut d = [Vec3::ZERO; MAX_RING_NODES];
    let load_ring = |ring: &[u32], view: &RobotView, p: &mut [Vec3], d: &mut [Vec3]| {
        for (j, &node) in ring.iter().enumerate() {
            let i = (node - base) as usize;
            p[j] = Vec3::from_array(view.position[i]);
            d[j] = Vec3::from_array(view.displacement[i]);
        }
    };
    // 2. the denominator
    let mut denominator = 0.0f32;
    for k in 0..count {
        let ring = &rings[a + k];
        let n = ring.len();
        load_ring(ring, view, &mut p, &mut d);
        let (dv_dx, dv_darea) = factors(k);
        for j in 0..n {
            let g = node_gradient(j, n, &p, &d, dv_dx, dv_darea);
            denominator += inv_mass[(ring[j] - base) as usize] * g.length_squared();
        }
    }
    let alpha = chamber.compliance / (h * h);
    if !(violation.is_finite() && denominator + alpha > 0.0) {
        return 0.0;
    }
    let dlambda = -violation / (denominator + alpha);
    // 3. corrections, gradients from the ring's displacements before any moved
    for k in 0..count {
        let ring = &rings[a + k];
        let n = ring.len();
        load_ring(ring, view, &mut p, &mut d);
        let (dv_dx, dv_darea) = factors(k);
        for j in 0..n {
            let i = (ring[j] - base) as usize;
            let g = node_gradient(j, n, &p, &d, dv_dx, dv_darea);
            let moved = d[j] + g * (inv_mass[i] * dlambda);
            view.displacement[i] = moved.to_array();
        }
    }
    dlambda / (h * h)
}

/// Projects every chamber of one robot once: even chambers, then odd ones.
pub fn volume(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let chambers = &model.chambers[robot.chambers.start as usize..robot.chambers.end as usize];
    for parity in 0..2 {
        for chamber in chambers.iter().skip(parity).step_by(2) {
            project_chamber(robot, chamber, view, inv_mass, h);
        }
    }
}
