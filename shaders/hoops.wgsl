// hoops.wgsl: stage 5, mirrors src/cpu/hoops.rs.
// A cable through a path of nodes, sliding through guides so its tension is
// uniform: `C = sum_j |x_{j+1} - x_j| - P_target`, projected only when
// `C > 0` (a cable pulls, never pushes). `grad_j C = u_{j-1,j} - u_{j,j+1}`.
// All gradients come from one set of positions before any node moves, so
// the corrections sum to zero (docs/physics.md, "Solver", momentum). One thread projects
// one whole hoop, summing the path in the CPU's order; hoops share no node,
// so they are one colour.
//
// Push mode (ROBOT_PUSH, hydraulic hoops): the mirror inequality, projected
// only when the path is shorter than its target; the tension comes out
// negative (a compressive push). Actuators with a response time
// (ROBOT_LAG) step their activation through the first-order lag
// `w += (w_cmd - w) * response_lag` from the last substep's activation.
//
// Commands (src/controller.rs, docs/control.md): hoop k follows
// `w_cmd = clamp(activation + wave_gain * w_wave, 0, 1)` from
// `commands[k]`; the cam's command (0, 1) without a servo keeps the
// arithmetic above (the wave in df64, the target rounded once). A servo
// (`RobotTable::stroke_step` > 0) steps toward `w_cmd` by at most
// `stroke_step` per substep (src/control.rs `servo`). Sectored hoops
// (ROBOT_SECTORS) share their end crossings: even sectors, then odd.
//
// Longitudinal cables (HOOP_CABLE, `control.cables`): the robot's last
// `cable_count` actuators, open paths along a side through one crossing per
// ring; each follows `clamp(activation, 0, 1)` of its command (no wave),
// pulls also on a push-mode robot, and is a colour of its own after the
// hoops (it crosses their rings), projected by one thread
// (src/cpu/hoops.rs, src/model.rs `hoop_colour_sets`).
#import common
#import control

/// Gradient of the path length at path node `j` from the edge unit vectors.
fn hoop_gradient(j: u32, n: u32, closed: bool, unit: ptr<function, array<vec3<f32>, MAX_HOOP_PATH>>) -> vec3<f32> {
    var incoming = vec3<f32>(0.0);
    if j > 0u {
        incoming = (*unit)[j - 1u];
    } else if closed {
        incoming = (*unit)[n - 1u];
    }
    var outgoing = vec3<f32>(0.0);
    if closed || j + 1u < n {
        outgoing = (*unit)[j];
    }
    return incoming - outgoing;
}

/// Projects hoop `k` of `robot` against its target at substep counter
/// `step` (the substep's end time), records tension, the cable pulled in by
/// the cam (`P(t - h) - P(t)` while taut), target and activation, and adds
/// to the frame's peak tension and work.
fn project_hoop(robot: RobotTable, k: u32, step: vec2<u32>, h: f32) {
    let hoop = hoops[k];
    var report = hoop_frames[k];
    // cpu::substep: the previous target is the last substep's
    let prev_target = report.target_length;
    report.tension = 0.0;
    report.shortening = 0.0;
    let cable = (hoop.flags & HOOP_CABLE) != 0u;
    if (hoop.flags & HOOP_FAILED) == 0u {
        // control::robot_hoop_targets
        let w = hoop_activation(robot, k, step);
        var target_length = 0.0;
        let command = commands[k];
        let wave = command.x == 0.0 && command.y == 1.0;
        if cable || !wave || robot.stroke_step > 0.0 {
            // control::robot_hoop_targets, commanded
            var w_cmd = w.x;
            if cable {
                w_cmd = clamp(command.x, 0.0, 1.0);
            } else if !wave {
                w_cmd = clamp(command.x + opaque(command.y * w.x), 0.0, 1.0);
            }
            let previous = report.activation;
            var next = w_cmd;
            if (robot.flags & ROBOT_LAG) != 0u {
                next = previous + opaque((w_cmd - previous) * robot.actuation.response_lag);
            } else if robot.stroke_step > 0.0 {
                // control::servo
                let d = w_cmd - previous;
                if abs(d) > 1.5 * robot.stroke_step {
                    next = previous + select(-robot.stroke_step, robot.stroke_step, d > 0.0);
                }
            }
            report.activation = next;
            target_length = hoop.rest_perimeter - opaque(hoop.max_shortening * next);
        } else if (robot.flags & ROBOT_LAG) != 0u {
            let previous = report.activation;
            // opaque: no fused multiply-add (the CPU rounds the product)
            let lagged = previous + opaque((w.x - previous) * robot.actuation.response_lag);
            report.activation = lagged;
            target_length = hoop.rest_perimeter - opaque(hoop.max_shortening * lagged);
        } else {
            target_length = hoop_target(k, w);
            report.activation = w.x;
        }
        report.target_length = target_length;
        // cpu::hoops::hoops
        let projected = project_path(robot, hoop, target_length, h);
        if projected.y > 0.0 {
            report.tension = projected.x;
            let pulled = prev_target - target_length;
            report.shortening = select(0.0, pulled, is_finite_f32(pulled));
        }
    } else {
        report.activation = 0.0;
    }
    if robot.strand_passes == 0u {
        account_hoop(&report);
    }
    hoop_frames[k] = report;
}

/// Adds the substep's tension and work to the frame accumulators of
/// `report` (metrics::reduce::accumulate_hoop): after the hoops, or after
/// the strand passes that project them again (shaders/repass.wgsl).
fn account_hoop(report: ptr<function, HoopFrame>) {
    if is_finite_f32((*report).tension) {
        // metrics::peak_by_magnitude: a push's peak is its most negative
        if abs((*report).tension) > abs((*report).peak_tension) {
            (*report).peak_tension = (*report).tension;
        }
        (*report).tension_sum = (*report).tension_sum + (*report).tension;
        let work = max((*report).tension * (*report).shortening, 0.0);
        if is_finite_f32(work) {
            // Kahan summation over the frame's substeps.
            let y = work - (*report).work_compensation;
            let sum = opaque((*report).work + y);
            (*report).work_compensation = opaque(sum - (*report).work) - y;
            (*report).work = sum;
        }
    }
}

/// Projects hoop `k` again against the target its first projection this
/// substep recorded (cpu::hoops::hoops_again): a taut hoop's tension is
/// added to the substep's; its shortening stays.
fn reproject_hoop(robot: RobotTable, k: u32, h: f32) {
    let hoop = hoops[k];
    var report = hoop_frames[k];
    if (hoop.flags & HOOP_FAILED) == 0u {
        let projected = project_path(robot, hoop, report.target_length, h);
        if projected.y > 0.0 {
            report.tension = report.tension + projected.x;
        }
    }
    hoop_frames[k] = report;
}

/// Projects `hoop`'s path once against `target_length`
/// (cpu::hoops::project): (the tension `-dlambda / h^2`, 1) when it is
/// taut and projected, else (0, 0).
fn project_path(robot: RobotTable, hoop: Hoop, target_length: f32, h: f32) -> vec2<f32> {
    let closed = (hoop.flags & HOOP_CLOSED) != 0u;
    let cable = (hoop.flags & HOOP_CABLE) != 0u;
    let n = hoop.path_len;
    var edge_count = n - 1u;
    if closed {
        edge_count = n;
    }
    var unit: array<vec3<f32>, MAX_HOOP_PATH>;
    var perimeter = 0.0;
    for (var e = 0u; e < edge_count; e++) {
        let a = node_lists[hoop.path_start + e];
        let b = node_lists[hoop.path_start + (e + 1u) % n];
        let d = relative(b, a);
        let l = vec_length(d);
        perimeter += l;
        if l > 1e-12 {
            unit[e] = d / l;
        } else {
            unit[e] = vec3<f32>(0.0);
        }
    }
    let violation = perimeter - target_length;
    var taut = violation > 0.0;
    if (robot.flags & ROBOT_PUSH) != 0u && !cable {
        taut = violation < 0.0;
    }
    if !(taut && is_finite_f32(violation)) {
        return vec2<f32>(0.0);
    }
    var denominator = 0.0;
    for (var j = 0u; j < n; j++) {
        let g = hoop_gradient(j, n, closed, &unit);
        denominator += inv_mass(node_lists[hoop.path_start + j]) * length_squared(g);
    }
    if denominator <= 0.0 {
        return vec2<f32>(0.0);
    }
    let dlambda = -violation / (denominator + hoop.compliance / (h * h));
    for (var j = 0u; j < n; j++) {
        let i = node_lists[hoop.path_start + j];
        let g = hoop_gradient(j, n, closed, &unit);
        set_displacement(i, displacement(i) + g * (inv_mass(i) * dlambda));
    }
    return vec2<f32>(-dlambda / (h * h), 1.0);
}

/// Every hoop of `robot` (one colour; sectors: two, even then odd),
/// strided over the threads, then each longitudinal cable.
fn hoops_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) {
    let rings = robot.hoop_count - robot.cable_count;
    if (robot.flags & ROBOT_SECTORS) != 0u {
        for (var parity = 0u; parity < 2u; parity++) {
            for (var j = 2u * lid + parity; j < rings; j += 2u * WORKGROUP_SIZE) {
                project_hoop(robot, robot.hoop_start + j, step, h);
            }
            colour_barrier();
        }
    } else {
        for (var k = robot.hoop_start + lid; k < robot.hoop_start + rings; k += WORKGROUP_SIZE) {
            project_hoop(robot, k, step, h);
        }
        colour_barrier();
    }
    // the longitudinal cables, one colour each
    for (var c = rings; c < robot.hoop_count; c++) {
        if lid == 0u {
            project_hoop(robot, robot.hoop_start + c, step, h);
        }
        colour_barrier();
    }
}

/// Clears the frame accumulators of this thread's hoops.
fn hoops_begin_frame(robot: RobotTable, lid: u32) {
    for (var k = robot.hoop_start + lid; k < robot.hoop_start + robot.hoop_count; k += WORKGROUP_SIZE) {
        hoop_frames[k].peak_tension = 0.0;
        hoop_frames[k].tension_sum = 0.0;
        hoop_frames[k].work = 0.0;
        hoop_frames[k].work_compensation = 0.0;
    }
}
