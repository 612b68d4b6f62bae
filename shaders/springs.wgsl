// springs.wgsl: stage 4, mirrors src/cpu/springs.rs: the latex return
// springs, tension-only distance constraints between rings i and i + 2,
// projected colour by colour with `project_distance` (stretch.wgsl).
#import common
#import stretch

/// Every spring colour of `robot`, in order, a barrier after each.
fn springs(robot: RobotTable, lid: u32, h: f32) {
    for (var k = 0u; k < robot.spring_colour_count; k++) {
        let first = words[robot.spring_colours + 2u * k];
        let last = words[robot.spring_colours + 2u * k + 1u];
        project_distance_colour(first, last, lid, h, true);
        colour_barrier();
    }
}

/// Test entry point: one springs stage of every robot.
@compute @workgroup_size(WORKGROUP_SIZE)
fn springs_stage(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    springs(robots[r], lid, globals.h);
}
