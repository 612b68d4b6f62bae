//! Stage 6, ground contact with Coulomb friction, as position corrections
//! (Müller et al., "Detailed rigid body simulation with XPBD").
//!
//! Plane `z = 0`, contact radius `r`. A node with `z < r` is pushed to
//! `z = r`; the penetration `p = r - z` is the normal correction. Its
//! tangential motion this substep `dt = (x - x_prev)_xy` is cancelled when
//! `|dt| < mu_s p` (static friction) and otherwise shortened by `mu_k p`
//! (kinetic friction). On a slope of angle phi (gravity tilted) this gives
//! sticking for `tan phi < mu_s` and sliding with `a = g (sin phi - mu_k cos phi)`.

use super::RobotView;
use crate::model::RobotInfo;

/// Resolves ground contact for every node of one robot; returns the number
/// of nodes in contact.
pub fn contact(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32]) -> u32 {
    let params = &robot.params;
    if !params.ground {
        return 0;
    }
    let r = params.contact_radius;
    let mut count = 0;
    for i in 0..view.position.len() {
        if inv_mass[i] == 0.0 {
            continue;
        }
        let x = &mut view.position[i];
        let penetration = r - x[2];
        if penetration <= 0.0 {
            continue;
        }
        count += 1;
        x[2] = r;
        let prev = view.prev_position[i];
        let dx = x[0] - prev[0];
        let dy = x[1] - prev[1];
        let slide = (dx * dx + dy * dy).sqrt();
        if slide < params.mu_static * penetration {
            x[0] = prev[0];
            x[1] = prev[1];
        } else if slide > 0.0 {
            let keep = (1.0 - params.mu_kinetic * penetration / slide).max(0.0);
            x[0] = prev[0] + dx * keep;
            x[1] = prev[1] + dy * keep;
        }
    }
    count
}
