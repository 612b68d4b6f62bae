//! Viscous ground drag: a node touching the ground (a wet or muddy
//! substrate) feels a tangential force `F = -m b v_t` besides Coulomb
//! friction, `b` the drag rate (1/s, `ground.viscous_drag`).
//!
//! Integrated implicitly over the substep, the tangential velocity becomes
//! `v_t / (1 + b h)`, so the stage scales the substep's tangential
//! displacement (x, y) by `keep = 1 / (1 + b h)`: stable for any `b h`,
//! and a node sliding alone decays as `v_n = v_0 (1 + b h)^-n`, which tends
//! to `v_0 e^{-b t}` as h shrinks (tests/drag.rs checks both). A node
//! touches when the contact stage has put it on the plane this substep:
//! its penetration `(r - z_start) - dz` is then exactly 0 (or positive
//! when the ground stage is off; the stage acts only where the ground
//! exists). It runs after ground contact, before the pipe and finalize.

use super::RobotView;
use crate::model::RobotInfo;

/// The fraction `1 / (1 + b h)` of a touching node's tangential motion
/// that drag rate `b` (1/s) leaves over a substep `h` (s).
#[inline]
pub fn drag_keep(b: f32, h: f32) -> f32 {
    1.0 / (1.0 + b * h)
}

/// Applies the ground's viscous drag to every touching node of one robot;
/// returns 0 (it counts no contacts: the contact stage does).
pub fn drag(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) -> u32 {
    let params = &robot.params;
    if !params.ground || params.ground_drag <= 0.0 {
        return 0;
    }
    let r = params.contact_radius;
    let keep = drag_keep(params.ground_drag, h);
    for i in 0..view.position.len() {
        if inv_mass[i] == 0.0 {
            continue;
        }
        let start_z = view.position[i][2];
        let d = &mut view.displacement[i];
        if (r - start_z) - d[2] >= 0.0 {
            d[0] *= keep;
            d[1] *= keep;
        }
    }
    0
}
