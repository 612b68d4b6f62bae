//! Ground contact with Coulomb friction, as position corrections
//! (Müller et al., "Detailed rigid body simulation with XPBD").
//!
//! Plane `z = 0`, contact radius `r`. A node with `z < r` is pushed to
//! `z = r`; the penetration `p = r - z` is the normal correction. Its
//! tangential motion this substep (the displacement's x, y) `dt` is cancelled when
//! `|dt| < mu_s p` (static friction) and otherwise shortened by `mu_k p`
//! (kinetic friction). On a slope of angle phi (gravity tilted) this gives
//! sticking for `tan phi < mu_s` and sliding with `a = g (sin phi - mu_k cos phi)`.
//!
//! **Anisotropic friction** (an earthworm's setae, [`Friction`]): the
//! coefficients depend on the direction of the tangential motion in the
//! body's frame (forward = +x, toward the head; backward; lateral). The
//! friction cone becomes an ellipse: with `t = (t_f, t_l)` the forward and
//! lateral motion and `mu_f` the forward or backward coefficient by the sign
//! of `t_f`, the scaled slide is `s = |(t_f / mu_f, t_l / mu_l)|`; the node
//! sticks when `s_static < p` and otherwise keeps `1 - p / s_kinetic` of
//! its motion, which is `1 - mu p / |t|` when the coefficients are equal.
//! The same rule serves the pipe wall ([`super::pipe`]).

use super::RobotView;
use crate::model::{Friction, RobotInfo, RobotParams};

/// Contact constraint of a node with the ground: `C = z - r >= 0`, gradient
/// `+z`; returns `Some(C)` when the node penetrates (`C < 0`). (The stage
/// forms the same value as `-((r - z_start) - dz)`.)
#[inline]
pub fn ground_penetration(z: f32, contact_radius: f32) -> Option<f32> {
    let c = z - contact_radius;
    (c < 0.0).then_some(c)
}

/// `|(forward / mu_forward, lateral / mu_lateral)|`, a component of zero
/// contributing zero even where its coefficient is zero.
#[inline]
fn scaled_slide(forward: f32, lateral: f32, mu_forward: f32, mu_lateral: f32) -> f32 {
    let f = if forward == 0.0 {
        0.0
    } else {
        forward / mu_forward
    };
    let l = if lateral == 0.0 {
        0.0
    } else {
        lateral / mu_lateral
    };
    (f * f + l * l).sqrt()
}

/// The fraction of a contact's tangential motion this substep that friction
/// leaves: 0 when it sticks. `forward` and `lateral` are the motion's
/// components along the body's +x and across it (m), `penetration` the
/// normal correction (m).
#[inline]
pub fn friction_keep(params: &RobotParams, forward: f32, lateral: f32, penetration: f32) -> f32 {
    match &params.friction {
        None => {
            let slide = (forward * forward + lateral * lateral).sqrt();
            if slide < params.mu_static * penetration {
                0.0
            } else if slide > 0.0 {
                (1.0 - params.mu_kinetic * penetration / slide).max(0.0)
            } else {
                1.0
            }
        }
        Some(f) => anisotropic_keep(f, forward, lateral, penetration),
    }
}

/// [`friction_keep`] with direction-dependent coefficients.
#[inline]
pub fn anisotropic_keep(f: &Friction, forward: f32, lateral: f32, penetration: f32) -> f32 {
    let (mu_s, mu_k) = if forward >= 0.0 {
        (f.static_forward, f.kinetic_forward)
    } else {
        (f.static_backward, f.kinetic_backward)
    };
    let stick = scaled_slide(forward, lateral, mu_s, f.static_lateral);
    if stick < penetration {
        return 0.0;
    }
    let slide = scaled_slide(forward, lateral, mu_k, f.kinetic_lateral);
    if slide > 0.0 {
        (1.0 - penetration / slide).max(0.0)
    } else {
        1.0
    }
}

/// Resolves ground contact for every node of one robot; returns the number
/// of nodes in contact.
pub fn contact(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) -> u32 {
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
        // the normal force of this substep, m p / h^2 (crate::sensors)
        view.contact_force[i][2] += penetration / (inv_mass[i] * h * h);
        // the substep's tangential motion is the displacement itself
        let keep = friction_keep(params, d[0], d[1], penetration);
        if keep != 1.0 {
            d[0] *= keep;
            d[1] *= keep;
        }
    }
    count
}
