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

//!
//! **A pipe route** ([`crate::route::Route`], [`route_wall`]): the same
//! projection against the local wall. A node's nearest centreline point
//! `c(s)` (tangent `t`) gives the radial direction `e_rho` (perpendicular
//! to `t`) and distance `rho`; the wall there is the surface of radius
//! `R(s)` of the profile, a cone of slope `R' = dR/ds` locally, whose
//! inward normal in the meridian plane is `n = (e_rho - R' t) / sqrt(1 + R'^2)`.
//! The penetration is `p = (rho - R(s)) / sqrt(1 + R'^2) + r` (exact for a
//! torus, `R' = 0`, and for a cone): the constant radius uses it. A table
//! profile's and an hourglass's wall is its curve in the meridian plane
//! `(s, rho)`: `p = r + d`, `d` the signed distance (> 0 outside) to the
//! nearest point of the curve (any of a table's segments; an hourglass's
//! waist by samples and Newton's method), `n` the unit direction to that
//! point ([`crate::route::Profile::wall`]), so a node reaching a steep
//! step touches its face, within `r`, before its own `s` gets there, and
//! is not thrown back by the face's plane extended behind the knot. The node moves back by `p` along `n`;
//! its motion along the wall's meridian `m = (t + R' e_rho) / sqrt(1 + R'^2)`
//! (forward for the setae: toward the route's end) and around
//! `e_theta = t x e_rho` sticks or slides by the same rule. The route is in
//! the robot's build frame: a node's position there is
//! `(origin - frame_origin) + position + displacement`, formed in f64.

use super::contact::friction_keep;
use super::RobotView;
use crate::model::RobotInfo;
use crate::route::Route;
use glam::DVec3;

/// The local wall of a route at a node (build frame): the outward unit
/// normal, the penetration of a node of contact radius `r` (m, > 0 when it
/// touches), the unit tangent along the wall's meridian and the
/// centreline arclength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Outward unit normal.
    pub normal: DVec3,
    /// Penetration, m (> 0: touching).
    pub penetration: f64,
    /// Unit tangent along the meridian, toward the route's end.
    pub meridian: DVec3,
    /// Arclength of the nearest centreline point, m.
    pub s: f64,
}

/// The wall of `route` at `q` (build frame) for a node of contact radius
/// `r`; `None` on the centreline itself (no radial direction).
pub fn route_wall(route: &Route, q: DVec3, r: f64) -> Option<Wall> {
    let near = route.nearest(q);
    let radial = q - near.point;
    // the nearest point's offset is perpendicular to the tangent; drop
    // what rounding leaves along it
    let radial = radial - near.tangent * radial.dot(near.tangent);
    let rho = radial.length();
    if rho == 0.0 || !rho.is_finite() {
        return None;
    }
    let e_rho = radial / rho;
    if let Some((depth, n_s, n_rho)) = route.profile.wall(near.s, rho) {
        // the nearest point of the table's polyline or the hourglass's
        // curve in the meridian plane
        return Some(Wall {
            normal: n_s * near.tangent + n_rho * e_rho,
            penetration: depth + r,
            meridian: n_rho * near.tangent - n_s * e_rho,
            s: near.s,
        });
    }
    let (radius, slope) = route.profile.radius(near.s);
    let norm = (1.0 + slope * slope).sqrt();
    Some(Wall {
        normal: (e_rho - slope * near.tangent) / norm,
        penetration: (rho - radius) / norm + r,
        meridian: (near.tangent + slope * e_rho) / norm,
        s: near.s,
    })
}

/// Resolves route-wall contact for every node of one robot; adds each
/// node's normal force (`m p / h^2`, inward) to its contact force (the
/// sensors', crate::sensors) and records the largest in the view; returns the
/// number of nodes touching the wall.
pub fn route(
    robot: &RobotInfo,
    route: &Route,
    view: &mut RobotView,
    inv_mass: &[f32],
    h: f32,
) -> u32 {
    let params = &robot.params;
    let r = params.contact_radius as f64;
    let shift = DVec3::from_array(*view.origin) - DVec3::from_array(*view.frame_origin);
    let mut count = 0;
    let mut peak = *view.wall_peak_force;
    for i in 0..view.position.len() {
        if inv_mass[i] == 0.0 {
            continue;
        }
        let p = DVec3::from_array(view.position[i].map(f64::from));
        let d = DVec3::from_array(view.displacement[i].map(f64::from));
        let Some(wall) = route_wall(route, shift + p + d, r) else {
            continue;
        };
        let penetration = wall.penetration;
        if penetration <= 0.0 || !penetration.is_finite() {
            continue;
        }
        count += 1;
        let around_axis = wall.meridian.cross(wall.normal);
        // back onto the wall along the normal
        let moved = d - wall.normal * penetration;
        let normal = moved.dot(wall.normal);
        let forward = moved.dot(wall.meridian);
        let around = moved.dot(around_axis);
        let keep = friction_keep(params, forward as f32, around as f32, penetration as f32) as f64;
        let out = wall.normal * normal + (wall.meridian * forward + around_axis * around) * keep;
        view.displacement[i] = out.as_vec3().to_array();
        let force = (penetration / (inv_mass[i] as f64 * (h as f64) * (h as f64))) as f32;
        // the wall's normal force of this substep, inward (crate::sensors)
        let inward = wall.normal.as_vec3() * force;
        for (f, n) in view.contact_force[i].iter_mut().zip(inward.to_array()) {
            *f -= n;
        }
        peak = peak.max(force);
    }
    *view.wall_peak_force = peak;
    count
}

/// Resolves pipe contact for every node of one robot; returns the number of
/// nodes touching the wall.
pub fn pipe(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) -> u32 {
    let params = &robot.params;
    if let Some(r) = &params.route {
        return route(robot, r, view, inv_mass, h);
    }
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
