// metrics.wgsl: the end of a frame, mirrors `cpu::recentre` (src/cpu/mod.rs)
// and `metrics::FrameSample::finish` (src/metrics.rs).
//
// 1. Re-centring: the mean node position (x, y) is reduced over the
//    workgroup; where it lies farther than RECENTRE_DISTANCE from the
//    origin, every position moves by a whole number
//    of RECENTRE_QUANTUM (2^-6 m, so the f32 shift is exact; the rounding
//    residuals stay) and the count of quanta is reported: the host keeps
//    the world origin in f64.
// 2. Reductions, in a fixed tree order (deterministic, no float atomics):
//    the mass moments sum m_i p_i and sum m_i r_i of the positions and their
//    residuals (the host adds them in f64, divides by the f64 mass and adds
//    the origin), the largest strand strain |l - l0| / l0, finiteness of
//    every position, velocity and strain, and the contact count.
// 3. A route robot (ROBOT_ROUTE): the arclength of the nearest centreline
//    point (pipe.wgsl `route_nearest_point`) of every free node at
//    position + residual, min and max reduced (tail, head), and the
//    frame's peak wall force (pipe.wgsl `wall_peak`, max reduced), as
//    `route_progress` in src/cpu/mod.rs; the host adds the centre of
//    mass' arclength in f64 (src/gpu/batch.rs `samples_from_reports`).
#import common
#import pipe

/// One vec4 slot per thread for tree reductions.
var<workgroup> reduce_slots: array<vec4<f32>, WORKGROUP_SIZE>;
/// The re-centring shift decided by thread 0, in quanta.
var<workgroup> shift_quanta: vec2<i32>;
/// Threads that saw a non-finite value.
var<workgroup> non_finite_threads: atomic<u32>;

/// Clears the workgroup's counters (`contact_total`, `non_finite_threads`)
/// at the start of a dispatch, explicitly.
fn reset_frame_counters(lid: u32) {
    if lid == 0u {
        atomicStore(&contact_total, 0u);
        atomicStore(&non_finite_threads, 0u);
    }
    workgroupBarrier();
}

/// Tree reduction of `reduce_slots`: xyz summed, w summed too when
/// `max_w` is false, else the maximum. The result is in slot 0.
fn reduce_workgroup(lid: u32, max_w: bool) {
    for (var stride = WORKGROUP_SIZE / 2u; stride > 0u; stride >>= 1u) {
        workgroupBarrier();
        if lid < stride {
            let a = reduce_slots[lid];
            let b = reduce_slots[lid + stride];
            var w = a.w + b.w;
            if max_w {
                w = max(a.w, b.w);
            }
            reduce_slots[lid] = vec4<f32>(a.xyz + b.xyz, w);
        }
    }
    workgroupBarrier();
}

/// Tree reduction of `reduce_slots` by the componentwise maximum. The
/// result is in slot 0.
fn reduce_workgroup_max(lid: u32) {
    for (var stride = WORKGROUP_SIZE / 2u; stride > 0u; stride >>= 1u) {
        workgroupBarrier();
        if lid < stride {
            reduce_slots[lid] = max(reduce_slots[lid], reduce_slots[lid + stride]);
        }
    }
    workgroupBarrier();
}

/// The largest `wall_peak` (pipe.wgsl) of the workgroup: the robot's peak
/// wall force so far in the frame, N.
fn reduce_wall_peak(lid: u32) -> f32 {
    reduce_slots[lid] = vec4<f32>(0.0, 0.0, 0.0, wall_peak);
    reduce_workgroup_max(lid);
    let peak = reduce_slots[0].w;
    workgroupBarrier();
    return peak;
}

/// A route robot's tail and head arclength (m) at the frame's end, after
/// re-centring by `quanta`: the least and largest arclength of the nearest
/// centreline point of a free node at position + residual (src/cpu/mod.rs
/// `route_progress`); (0, 0) for any other robot.
fn route_span(robot: RobotTable, r: u32, lid: u32, quanta: vec2<i32>) -> vec2<f32> {
    if (robot.flags & ROBOT_ROUTE) == 0u {
        return vec2<f32>(0.0);
    }
    let shift = vec3<f32>(vec2<f32>(robot_frames[r].route_quanta + quanta) * RECENTRE_QUANTUM, 0.0);
    var tail = 3.0e38;
    var head = -3.0e38;
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        let n = robot.node_start + i;
        if inv_mass(n) == 0.0 {
            continue;
        }
        let s = route_nearest_point(robot.route, shift, position(n) + residual(n)).s;
        tail = min(tail, s);
        head = max(head, s);
    }
    reduce_slots[lid] = vec4<f32>(-tail, head, 0.0, 0.0);
    reduce_workgroup_max(lid);
    let span = vec2<f32>(-reduce_slots[0].x, reduce_slots[0].y);
    workgroupBarrier();
    return span;
}

/// `round` as Rust's f64::round: half away from zero.
fn round_half_away(x: f32) -> f32 {
    return sign(x) * floor(abs(x) + 0.5);
}

/// Re-centres the robot and reduces its frame report into
/// `robot_frames[r]`; `step` is the substep counter at the frame's end and
/// `contacts` this thread's contact count; `carried_contacts` those of the frame's
/// earlier dispatches (chunks).
fn end_frame(robot: RobotTable, r: u32, lid: u32, step: vec2<u32>, contacts: u32, carried_contacts: u32) {
    // 1. mean node position (x, y)
    var centre = vec2<f32>(0.0);
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        centre += position(robot.node_start + i).xy;
    }
    reduce_slots[lid] = vec4<f32>(centre, 0.0, 0.0);
    reduce_workgroup(lid, false);
    if lid == 0u {
        let mean = reduce_slots[0].xy / f32(max(robot.node_count, 1u));
        var quanta = vec2<i32>(0);
        if abs(mean.x) > RECENTRE_DISTANCE {
            quanta.x = i32(round_half_away(mean.x / RECENTRE_QUANTUM));
        }
        // a robot in a pipe keeps its y (the pipe's axis is fixed in y)
        if abs(mean.y) > RECENTRE_DISTANCE && (robot.flags & ROBOT_PIPE) == 0u {
            quanta.y = i32(round_half_away(mean.y / RECENTRE_QUANTUM));
        }
        shift_quanta = quanta;
    }
    workgroupBarrier();
    let quanta = shift_quanta;
    if quanta.x != 0 || quanta.y != 0 {
        let s = vec3<f32>(vec2<f32>(quanta) * RECENTRE_QUANTUM, 0.0);
        // (the residuals are untouched: they are not part of the shift)
        for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
            let n = robot.node_start + i;
            set_position(n, position(n) - s);
        }
    }
    colour_barrier();
    // 2. mass moment, finiteness, strand strain
    var moment = vec3<f32>(0.0);
    var residual_moment = vec3<f32>(0.0);
    var finite = true;
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        let n = robot.node_start + i;
        let x = position(n);
        let w = inv_mass(n);
        finite = finite && is_finite_vec3(x) && is_finite_vec3(velocity(n));
        if w > 0.0 {
            let m = 1.0 / w;
            moment += x * m;
            residual_moment += residual(n) * m;
        }
    }
    var max_strain = 0.0;
    // the robot's stretch constraints: from its first chain's start to its
    // last chain's end (src/cpu/stretch.rs)
    if robot.stretch_colour_count > 0u {
        let first = colours[colours[robot.stretch_colours].x].x;
        let last = colours[colours[robot.stretch_colours + robot.stretch_colour_count - 1u].y - 1u].y;
        for (var i = first + lid; i < last; i += WORKGROUP_SIZE) {
            let c = distance[i];
            let strain = abs(vec_length(position(c.a) - position(c.b)) - c.rest_length) / c.rest_length;
            if is_finite_f32(strain) {
                max_strain = max(max_strain, strain);
            } else {
                finite = false;
            }
        }
    }
    if !finite {
        atomicAdd(&non_finite_threads, 1u);
    }
    atomicAdd(&contact_total, contacts);
    reduce_slots[lid] = vec4<f32>(moment, max_strain);
    reduce_workgroup(lid, true);
    let moment_and_strain = reduce_slots[0];
    workgroupBarrier();
    let span = route_span(robot, r, lid, quanta);
    // (w: the maximum of the threads' peak wall forces; xyz summed as before)
    reduce_slots[lid] = vec4<f32>(residual_moment, wall_peak);
    reduce_workgroup(lid, true);
    if lid == 0u {
        let tracked = robot.tracked_node;
        var report: RobotFrame;
        report.mass_moment = vec4<f32>(moment_and_strain.xyz, 0.0);
        report.residual_moment = vec4<f32>(reduce_slots[0].xyz, 0.0);
        report.tracked_position = vec4<f32>(position(tracked), 0.0);
        report.tracked_residual = vec4<f32>(residual(tracked), 0.0);
        report.tracked_velocity = vec4<f32>(velocity(tracked), 0.0);
        report.shift = quanta;
        report.step = step;
        report.max_strand_strain = moment_and_strain.w;
        report.finite = select(0u, 1u, atomicLoad(&non_finite_threads) == 0u);
        report.contact_sum = carried_contacts + atomicLoad(&contact_total);
        report.peak_wall_force = reduce_slots[0].w;
        // a route robot's offset from its build frame (pipe.wgsl)
        report.route_quanta = vec2<i32>(0);
        if (robot.flags & ROBOT_ROUTE) != 0u {
            report.route_quanta = robot_frames[r].route_quanta + quanta;
        }
        report.route_s = span;
        robot_frames[r] = report;
    }
}

/// Test entry point: the end-of-frame reduction of every robot, without
/// advancing its substep counter.
@compute @workgroup_size(WORKGROUP_SIZE)
fn metrics_stage(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    reset_frame_counters(lid);
    wall_peak = 0.0;
    end_frame(robots[r], r, lid, robot_frames[r].step, 0u, 0u);
}
