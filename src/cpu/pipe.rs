//! Contact with the inside of a straight pipe along x (the
//! prototype "scaled to function in water mains"), with the ground's
//! Coulomb friction rule ([`super::contact::friction_keep`]).
//!
//! The wall is the cylinder of radius `R` around the axis `(y_a, z_a)`;
//! a node of contact radius `r` touches it when its distance from the axis,
//! `rho = |(y - y_a, z - z_a)|` at `position + displacement`, exceeds
//! `R - r`. It is moved back along the outward normal `n` by the
//! penetration `p = rho - (R - r)`. Its tangential motion this substep, the
//! displacement's axial part `d_x` and circumferential part `d . e_theta`
//! (`e_theta = (0, -n_z, n_y)`), then sticks or slides exactly as on the
//! ground with the normal correction `p`: the wall holds a robot all
//! around, not only at the bottom, and a node pressed against any part of
//! it obeys the same stick/slide test as on the ground.

use super::contact::friction_keep;
use super::RobotView;
use crate::model::RobotInfo;

/// Resolves pipe contact for every node of one robot; returns the number of
/// nodes touching the wall.
pub fn pipe(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) -> u32 {
    let params = &robot.params;
    let Some(pipe) = params.pipe else {
        return 0;
    };
    let limit = pipe.radius - params.contact_radius;
    let mut count = 0;
    for i in 0..view.position.len() {
        if inv_mass[i] == 0.0 {
            continue;
        }
        let p = view.position[i];
        let d = &mut view.displacement[i];
        // offset from the axis, differences first
        let qy = (p[1] - pipe.axis[0]) + d[1];
        let qz = (p[2] - pipe.axis[1]) + d[2];
        let rho = (qy * qy + qz * qz).sqrt();
        let penetration = rho - limit;
        if penetration <= 0.0 || !penetration.is_finite() {
            continue;
        }
        count += 1;
        let (ny, nz) = (qy / rho, qz / rho);
        // the wall's normal force of this substep, inward, m p / h^2 (crate::sensors)
        let normal = penetration / (inv_mass[i] * h * h);
        view.contact_force[i][1] -= ny * normal;
        view.contact_force[i][2] -= nz * normal;
        // back onto the wall along the normal
        let dy = d[1] - ny * penetration;
        let dz = d[2] - nz * penetration;
        // radial and circumferential parts of the corrected motion
        let radial = dy * ny + dz * nz;
        let around = dz * ny - dy * nz;
        let keep = friction_keep(params, d[0], around, penetration);
        if keep != 1.0 {
            let around = around * keep;
            d[0] *= keep;
            d[1] = radial * ny - around * nz;
            d[2] = radial * nz + around * ny;
        } else {
            d[1] = dy;
            d[2] = dz;
        }
    }
    count
}
