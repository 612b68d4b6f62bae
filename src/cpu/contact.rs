//! Stage 6, ground contact with Coulomb friction, as position corrections
//! (Müller et al., "Detailed rigid body simulation with XPBD").
//!
//! Plane `z = 0`, contact radius `r`. A node with `z < r` is pushed to
//! `z = r`; the penetration `p = r - z` is the normal correction. Its
//! tangential motion this substep (the displacement's x, y) `dt` is cancelled when
//! `|dt| < mu_s p` (static friction) and otherwise shortened by `mu_k p`
//! (kinetic friction). On a slope of angle phi (gravity tilted) this gives
//! sticking for `tan phi < mu_s` and sliding with `a = g (sin phi - mu_k cos phi)`.

use super::RobotView;
use crate::model::RobotInfo;

/// Contact constraint of a node with the ground: `C = z - r >= 0`, gradient
/// `+z`; returns `Some(C)` when the node penetrates (`C < 0`). (The stage
/// forms the same value as `-((r - z_start) - dz)`.)
#[inline]
pub fn ground_penetration(z: f32, contact_radius: f32) -> Option<f32> {
    let c = z - contact_radius;
    (c < 0.0).then_some(c)
}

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
        let start_z = view.position[i][2];
        let d = &mut view.displacement[i];
        // (r - z_start) - dz: exact for a node resting at z = r, where the
        // penetration is just this substep's fall, ~g h^2.
        let penetration = (r - start_z) - d[2];
        if penetration <= 0.0 {
            continue;
        }
        count += 1;
        d[2] = r - start_z;
        // the substep's tangential motion is the displacement itself
        let (dx, dy) = (d[0], d[1]);
        let slide = (dx * dx + dy * dy).sqrt();
        if slide < params.mu_static * penetration {
            d[0] = 0.0;
            d[1] = 0.0;
        } else if slide > 0.0 {
            let keep = (1.0 - params.mu_kinetic * penetration / slide).max(0.0);
            d[0] = dx * keep;
            d[1] = dy * keep;
        }
    }
    count
}
