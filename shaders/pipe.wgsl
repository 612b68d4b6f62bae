// pipe.wgsl: stage 8, mirrors src/cpu/pipe.rs.
// The inside of a straight pipe along x, radius R around the axis
// (y_a, z_a): a node of contact radius r farther than R - r from the axis
// is moved back along the outward normal n by the penetration p; its
// axial motion d_x and circumferential motion d . e_theta
// (e_theta = (0, -n_z, n_y)) then stick or slide by the ground's rule
// (contact.wgsl `friction_keep`), so the wall holds the robot all around.
#import common
#import contact

/// Resolves pipe contact of node `n` of `robot` (which is in a pipe) in a
/// substep `h`; returns whether it touches the wall.
fn pipe_node(robot: RobotTable, n: u32, h: f32) -> bool {
    if inv_mass(n) == 0.0 {
        return false;
    }
    let limit = robot.pipe.radius - robot.contact_radius;
    let p = position(n);
    var d = displacement(n);
    // offset from the axis, differences first
    let qy = (p.y - robot.pipe.axis.x) + d.y;
    let qz = (p.z - robot.pipe.axis.y) + d.z;
    let rho = sqrt(qy * qy + qz * qz);
    let penetration = rho - limit;
    if penetration <= 0.0 || !is_finite_f32(penetration) {
        return false;
    }
    let ny = qy / rho;
    let nz = qz / rho;
    // the wall's normal force of this substep, inward, m p / h^2 (src/sensors.rs)
    let normal = penetration / (inv_mass(n) * h * h);
    add_contact_force(robot, n, vec3<f32>(0.0, -(ny * normal), -(nz * normal)));
    // back onto the wall along the normal
    let dy = d.y - ny * penetration;
    let dz = d.z - nz * penetration;
    // radial and circumferential parts of the corrected motion
    let radial = dy * ny + dz * nz;
    let around = dz * ny - dy * nz;
    let keep = friction_keep(robot, d.x, around, penetration);
    if keep != 1.0 {
        let kept = around * keep;
        d.x = d.x * keep;
        d.y = radial * ny - kept * nz;
        d.z = radial * nz + kept * ny;
    } else {
        d.y = dy;
        d.z = dz;
    }
    set_displacement(n, d);
    return true;
}

/// The stage at node `n`: 1 when the node touches (stage table, src/stages.rs).
fn pipe_at_node(robot: RobotTable, n: u32, h: f32) -> u32 {
    if (robot.flags & ROBOT_PIPE) != 0u && pipe_node(robot, n, h) {
        return 1u;
    }
    return 0u;
}
