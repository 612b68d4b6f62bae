// repass.wgsl: stage 6, mirrors src/cpu/repass.rs.
// `robot.strand_passes` times (solver.strand_passes, 0 = none): the strand
// chains solved again (stretch.wgsl), then every hoop projected again
// against the target its first projection recorded (hoops.wgsl
// `reproject_hoop`, in the hoops stage's colours), its tension added to the
// substep's. With passes, the hoops' frame accumulators are updated here,
// once, from the summed tension (`account_hoop`), as the CPU does after
// the substep (metrics::reduce::accumulate_hoop).
#import common
#import stretch
#import hoops

/// The hoops of `robot` again, in the colours of `hoops_colours`.
fn reproject_hoops(robot: RobotTable, lid: u32, h: f32) {
    let rings = robot.hoop_count - robot.cable_count;
    if (robot.flags & ROBOT_SECTORS) != 0u {
        for (var parity = 0u; parity < 2u; parity++) {
            for (var j = 2u * lid + parity; j < rings; j += 2u * WORKGROUP_SIZE) {
                reproject_hoop(robot, robot.hoop_start + j, h);
            }
            colour_barrier();
        }
    } else {
        for (var k = robot.hoop_start + lid; k < robot.hoop_start + rings; k += WORKGROUP_SIZE) {
            reproject_hoop(robot, k, h);
        }
        colour_barrier();
    }
    for (var c = rings; c < robot.hoop_count; c++) {
        if lid == 0u {
            reproject_hoop(robot, robot.hoop_start + c, h);
        }
        colour_barrier();
    }
}

fn repass_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) {
    for (var again = 0u; again < robot.strand_passes; again++) {
        stretch_colours(robot, lid, step, h);
        reproject_hoops(robot, lid, h);
    }
    if robot.strand_passes > 0u {
        for (var k = robot.hoop_start + lid; k < robot.hoop_start + robot.hoop_count; k += WORKGROUP_SIZE) {
            var report = hoop_frames[k];
            account_hoop(&report);
            hoop_frames[k] = report;
        }
        colour_barrier();
    }
}
