// finalize.wgsl: mirrors src/cpu/finalize.rs: velocities from the
// substep's displacement, `v = dx / h` times the damping factor
// `max(0, 1 - damping h)` (in f32 as `max(1 - damping h, 0) / h`, formed once
// on the host: `RobotTable::velocity_scale`); then the
// position advances by dx with compensated (Kahan) summation,
// `y = dx + r`, `p' = p + y`, `r' = y - (p' - p)`.
#import common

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

/// The stage at node `n` (stage table, src/stages.rs).
fn finalize_at_node(robot: RobotTable, n: u32, h: f32) -> u32 {
    finalize_node(n, robot.velocity_scale);
    return 0u;
}
