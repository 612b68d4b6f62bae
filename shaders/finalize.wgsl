// finalize.wgsl: stage 7, mirrors src/cpu/finalize.rs: velocities from
// the substep's displacement, `v = dx / h` times the damping factor
// `max(0, 1 - damping h)` (in f32 as `max(1 - damping h, 0) / h`); then the
// position advances by dx with compensated (Kahan) summation,
// `y = dx + r`, `p' = p + y`, `r' = y - (p' - p)`.
#import common

/// The velocity scale `max(1 - damping h, 0) / h` of `robot`.
fn finalize_scale(robot: RobotTable, h: f32) -> f32 {
    return max(1.0 - robot.damping * h, 0.0) / h;
}

/// Updates the velocity and position of node `n`.
fn finalize_node(n: u32, scale: f32) {
    let d = displacement(n);
    let p = position(n);
    set_velocity(n, d * scale);
    let y = d + residual(n);
    // opaque: keep the compiler from folding (p + y) - p to y
    let next = opaque3(p + y);
    set_residual(n, y - (next - p));
    set_position(n, next);
}

/// Updates the velocity and position of this thread's nodes of `robot`.
fn finalize(robot: RobotTable, lid: u32, h: f32) {
    let scale = finalize_scale(robot, h);
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        finalize_node(robot.node_start + i, scale);
    }
}

/// Test entry point: one finalize stage of every robot.
@compute @workgroup_size(WORKGROUP_SIZE)
fn finalize_stage(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    finalize(robots[r], lid, globals.h);
}
