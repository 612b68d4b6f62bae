// springs.wgsl: stage 4, mirrors src/cpu/springs.rs: the latex return
// springs, tension-only distance constraints between rings i and i + 2,
// projected colour by colour with `project_distance` (stretch.wgsl).
#import common
#import stretch

/// Every spring colour of `robot`, in order, a barrier after each.
fn springs_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) {
    for (var k = 0u; k < robot.spring_colour_count; k++) {
        let first = colours[robot.spring_colours + k].x;
        let last = colours[robot.spring_colours + k].y;
        project_distance_colour(first, last, lid, h, true);
        displacement_barrier();
    }
}
