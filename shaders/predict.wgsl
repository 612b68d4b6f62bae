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

/// The stage at node `n` (stage table, src/stages.rs).
fn predict_at_node(robot: RobotTable, n: u32, h: f32) -> u32 {
    predict_node(n, robot.gravity, h);
    return 0u;
}
