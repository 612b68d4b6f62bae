// contact.wgsl: stage 8, mirrors src/cpu/contact.rs.
// Ground plane z = 0, contact radius r: a node with z < r is pushed to
// z = r; with the penetration p = r - z and the tangential motion of this
// substep dt (the displacement's x, y), static friction cancels dt when
// |dt| < mu_s p, kinetic friction shortens it by mu_k p. With setae
// (ROBOT_SETAE) the coefficients depend on the direction in the body's
// frame (forward +x, backward, lateral) and the friction cone is an
// ellipse (`anisotropic_keep`). The pipe wall (pipe.wgsl) uses the same rule.
#import common

/// |(forward / mu_forward, lateral / mu_lateral)|, a zero component
/// contributing zero even where its coefficient is zero.
fn scaled_slide(forward: f32, lateral: f32, mu_forward: f32, mu_lateral: f32) -> f32 {
    var f = 0.0;
    if forward != 0.0 {
        f = forward / mu_forward;
    }
    var l = 0.0;
    if lateral != 0.0 {
        l = lateral / mu_lateral;
    }
    return sqrt(f * f + l * l);
}

/// The fraction of a contact's tangential motion that friction leaves (0 =
/// it sticks); `forward`, `lateral` its components along +x and across
/// the body, `penetration` the normal correction (cpu::contact::friction_keep).
fn friction_keep(robot: RobotTable, forward: f32, lateral: f32, penetration: f32) -> f32 {
    if (robot.flags & ROBOT_SETAE) != 0u {
        var mu_s = robot.friction.static_forward;
        var mu_k = robot.friction.kinetic_forward;
        if forward < 0.0 {
            mu_s = robot.friction.static_backward;
            mu_k = robot.friction.kinetic_backward;
        }
        let stick = scaled_slide(forward, lateral, mu_s, robot.friction.static_lateral);
        if stick < penetration {
            return 0.0;
        }
        let slide = scaled_slide(forward, lateral, mu_k, robot.friction.kinetic_lateral);
        if slide > 0.0 {
            return max(1.0 - penetration / slide, 0.0);
        }
        return 1.0;
    }
    let slide = sqrt(forward * forward + lateral * lateral);
    if slide < robot.friction.static_forward * penetration {
        return 0.0;
    }
    if slide > 0.0 {
        return max(1.0 - robot.friction.kinetic_forward * penetration / slide, 0.0);
    }
    return 1.0;
}

/// Resolves ground contact of node `n` of `robot` (which has ground) in a
/// substep `h`; returns whether it touches.
fn contact_node(robot: RobotTable, n: u32, h: f32) -> bool {
    if inv_mass(n) == 0.0 {
        return false;
    }
    let r = robot.contact_radius;
    let start_z = position(n).z;
    var d = displacement(n);
    // (r - z_start) - dz: exact for a node resting at z = r, where the
    // penetration is just this substep's fall, ~g h^2.
    let penetration = (r - start_z) - d.z;
    if penetration <= 0.0 {
        return false;
    }
    d.z = r - start_z;
    // the normal force of this substep, m p / h^2 (src/sensors.rs)
    add_contact_force(robot, n, vec3<f32>(0.0, 0.0, penetration / (inv_mass(n) * h * h)));
    // the substep's tangential motion is the displacement itself
    let keep = friction_keep(robot, d.x, d.y, penetration);
    if keep != 1.0 {
        d.x = d.x * keep;
        d.y = d.y * keep;
    }
    set_displacement(n, d);
    return true;
}

/// The stage at node `n`: 1 when the node touches (stage table, src/stages.rs).
fn contact_at_node(robot: RobotTable, n: u32, h: f32) -> u32 {
    if (robot.flags & ROBOT_GROUND) != 0u && contact_node(robot, n, h) {
        return 1u;
    }
    return 0u;
}
