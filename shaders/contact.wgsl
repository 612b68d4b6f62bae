// contact.wgsl: stage 6, mirrors src/cpu/contact.rs.
// Ground plane z = 0, contact radius r: a node with z < r is pushed to
// z = r; with the penetration p = r - z and the tangential motion of this
// substep dt (the displacement's x, y), static friction cancels dt when
// |dt| < mu_s p, kinetic friction shortens it by mu_k p.
#import common

/// Resolves ground contact of node `n` of `robot` (which has ground);
/// returns whether it touches.
fn contact_node(robot: RobotTable, n: u32) -> bool {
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
    // the substep's tangential motion is the displacement itself
    let dx = d.x;
    let dy = d.y;
    let slide = sqrt(dx * dx + dy * dy);
    if slide < robot.mu_static * penetration {
        d.x = 0.0;
        d.y = 0.0;
    } else if slide > 0.0 {
        let keep = max(1.0 - robot.mu_kinetic * penetration / slide, 0.0);
        d.x = dx * keep;
        d.y = dy * keep;
    }
    set_displacement(n, d);
    return true;
}

/// Resolves ground contact for this thread's nodes of `robot`; returns how
/// many of them touch the ground.
fn contact(robot: RobotTable, lid: u32) -> u32 {
    if (robot.flags & ROBOT_GROUND) == 0u {
        return 0u;
    }
    var count = 0u;
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        if contact_node(robot, robot.node_start + i) {
            count += 1u;
        }
    }
    return count;
}

/// Test entry point: one contact stage of every robot; the contact count
/// goes to the robot's frame report.
@compute @workgroup_size(WORKGROUP_SIZE)
fn contact_stage(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    let count = contact(robots[r], lid);
    atomicAdd(&contact_total, count);
    workgroupBarrier();
    if lid == 0u {
        robot_frames[r].contact_sum = atomicLoad(&contact_total);
    }
}
