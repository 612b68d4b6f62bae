// predict.wgsl: stage 1, mirrors src/cpu/predict.rs.
// `v += h g; dx = h v` for every free node (the positions stay at the
// substep's start; the stages correct dx); a fixed node (inverse mass 0)
// has no velocity and no displacement.
#import common

/// Predicts node `n` under gravity `g`.
fn predict_node(n: u32, g: vec3<f32>, h: f32) {
    if inv_mass(n) == 0.0 {
        set_velocity(n, vec3<f32>(0.0));
        set_displacement(n, vec3<f32>(0.0));
        return;
    }
    let v = velocity(n) + h * g;
    set_velocity(n, v);
    set_displacement(n, h * v);
}

/// Predicts this thread's nodes of `robot` (nodes lid, lid + WG, ...).
fn predict(robot: RobotTable, lid: u32, h: f32) {
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        predict_node(robot.node_start + i, robot.gravity, h);
    }
}

/// Test entry point: one predict stage of every robot.
@compute @workgroup_size(WORKGROUP_SIZE)
fn predict_stage(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    predict(robots[r], lid, globals.h);
}
