// drag.wgsl: viscous ground drag, mirrors src/cpu/drag.rs (the physics is
// written there): a node the contact stage has put on the plane keeps
// 1 / (1 + b h) of its tangential motion this substep.
#import common

/// The stage at node `n` (stage table, src/stages.rs); counts nothing.
fn drag_at_node(robot: RobotTable, n: u32, h: f32) -> u32 {
    if (robot.flags & ROBOT_GROUND) == 0u || robot.ground_drag <= 0.0 || inv_mass(n) == 0.0 {
        return 0u;
    }
    let start_z = position(n).z;
    let d = displacement(n);
    if (robot.contact_radius - start_z) - d.z >= 0.0 {
        let keep = 1.0 / (1.0 + robot.ground_drag * h);
        set_displacement(n, vec3<f32>(d.x * keep, d.y * keep, d.z));
    }
    return 0u;
}
