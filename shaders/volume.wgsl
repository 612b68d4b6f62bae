// volume.wgsl: stage 6, mirrors src/cpu/volume.rs.
// The hydrostatic skeleton: per chamber (rings a..=b of crossings) the
// enclosed volume V = sum_i (A_i + A_{i+1}) / 2 * D_i (ring cross-section
// areas A_i, shoelace in y-z relative to the ring's first node; mean axial
// gaps D_i) is held at its rest value, C = V - V_0 = 0, one XPBD step:
// dlambda = -C / (sum w |grad|^2 + compliance / h^2). Gradients:
// dV/dx_ij = ((A_{i-1} + A_i) / 2 - (A_i + A_{i+1}) / 2) / N,
// dV/d(y, z)_ij = s_i (z_{j+1} - z_{j-1}, y_{j-1} - y_{j+1}) / 2,
// s_i = (D_{i-1} + D_i) / 2 (terms outside the chamber dropped).
//
// Three passes per colour (neighbouring chambers share a ring: even
// chambers, then odd ones), so that every node is written only by the
// thread that owns it (nodes lid, lid + WG, ... as in end_substep):
// 1. one thread per chamber computes C and sum w |grad|^2 serially, in
//    the CPU's order, and its dlambda into workgroup memory;
// 2. each thread computes the correction g w dlambda of its own ring
//    nodes from the unmoved positions and parks it in the node's velocity
//    slot (free between predict and finalize: finalize rewrites it);
// 3. each thread adds the parked correction to its nodes' displacements.
#import common

/// Global node j of ring `ring` of `robot`.
fn ring_node(robot: RobotTable, ring: u32, j: u32) -> u32 {
    return words[robot.ring_start + ring * robot.ring_size + j];
}

/// Cross-section area of ring `ring` (shoelace in y-z, relative to its
/// first node), nodes at position + displacement.
fn ring_area(robot: RobotTable, ring: u32) -> f32 {
    let n = robot.ring_size;
    let o = ring_node(robot, ring, 0u);
    var twice = 0.0;
    for (var j = 1u; j + 1u < n; j++) {
        let q = relative(ring_node(robot, ring, j), o);
        let r = relative(ring_node(robot, ring, j + 1u), o);
        twice += q.y * r.z - r.y * q.z;
    }
    return 0.5 * twice;
}

/// Mean axial gap from ring `a` to ring `b`, m.
fn ring_gap(robot: RobotTable, a: u32, b: u32) -> f32 {
    let n = robot.ring_size;
    var sum = 0.0;
    for (var j = 0u; j < n; j++) {
        let na = ring_node(robot, a, j);
        let nb = ring_node(robot, b, j);
        sum += (position(nb).x - position(na).x) + (displacement(nb).x - displacement(na).x);
    }
    return sum / f32(n);
}

/// dV/dx per node (x) and dV/dA (y) of the ring at chamber offset k.
fn ring_factors(k: u32, count: u32, n: u32, a_prev: f32, a_cur: f32, a_next: f32, g_prev: f32, g_cur: f32) -> vec2<f32> {
    var dv_dx = 0.0;
    var dv_darea = 0.0;
    if k > 0u {
        dv_dx += 0.5 * (a_prev + a_cur);
        dv_darea += 0.5 * g_prev;
    }
    if k + 1u < count {
        dv_dx -= 0.5 * (a_cur + a_next);
        dv_darea += 0.5 * g_cur;
    }
    return vec2<f32>(dv_dx / f32(n), dv_darea);
}

/// Gradient at a node whose ring neighbours j - 1 and j + 1 have the
/// positions and displacements given.
fn volume_gradient(p_prev: vec3<f32>, d_prev: vec3<f32>, p_next: vec3<f32>, d_next: vec3<f32>, f: vec2<f32>) -> vec3<f32> {
    let across = (p_next - p_prev) + (d_next - d_prev);
    return vec3<f32>(f.x, f.y * (0.5 * across.z), f.y * (-0.5 * across.y));
}

/// Chamber record `c` of `robot`: first ring, last ring, rest volume, compliance.
fn chamber_record(robot: RobotTable, c: u32) -> vec4<u32> {
    let at = robot.chamber_start + c * CHAMBER_WORDS;
    return vec4<u32>(words[at], words[at + 1u], words[at + 2u], words[at + 3u]);
}

/// dlambda of chamber `c` (0 when it cannot be projected): pass 1.
fn chamber_dlambda(robot: RobotTable, c: u32, h: f32) -> f32 {
    let record = chamber_record(robot, c);
    let first = record.x;
    let count = record.y - first + 1u;
    let rest_volume = bitcast<f32>(record.z);
    let compliance = bitcast<f32>(record.w);
    let n = robot.ring_size;
    var volume = 0.0;
    var area_prev = ring_area(robot, first);
    for (var k = 0u; k + 1u < count; k++) {
        let area_next = ring_area(robot, first + k + 1u);
        let gap = ring_gap(robot, first + k, first + k + 1u);
        volume += 0.5 * (area_prev + area_next) * gap;
        area_prev = area_next;
    }
    let violation = volume - rest_volume;
    var denominator = 0.0;
    var a_prev = 0.0;
    var g_prev = 0.0;
    var a_cur = ring_area(robot, first);
    for (var k = 0u; k < count; k++) {
        var a_next = 0.0;
        var g_cur = 0.0;
        if k + 1u < count {
            a_next = ring_area(robot, first + k + 1u);
            g_cur = ring_gap(robot, first + k, first + k + 1u);
        }
        let f = ring_factors(k, count, n, a_prev, a_cur, a_next, g_prev, g_cur);
        for (var j = 0u; j < n; j++) {
            let prev = ring_node(robot, first + k, (j + n - 1u) % n);
            let next = ring_node(robot, first + k, (j + 1u) % n);
            let g = volume_gradient(position(prev), displacement(prev), position(next), displacement(next), f);
            denominator += inv_mass(ring_node(robot, first + k, j)) * length_squared(g);
        }
        a_prev = a_cur;
        a_cur = a_next;
        g_prev = g_cur;
    }
    let alpha = compliance / (h * h);
    if !(is_finite_f32(violation) && denominator + alpha > 0.0) {
        return 0.0;
    }
    return -violation / (denominator + alpha);
}

/// The correction of node j of ring `ring` by chamber `c` (pass 2).
fn chamber_correction(robot: RobotTable, c: u32, ring: u32, j: u32, dlambda: f32) -> vec3<f32> {
    let record = chamber_record(robot, c);
    let first = record.x;
    let count = record.y - first + 1u;
    let n = robot.ring_size;
    let k = ring - first;
    var a_prev = 0.0;
    var g_prev = 0.0;
    if k > 0u {
        a_prev = ring_area(robot, ring - 1u);
        g_prev = ring_gap(robot, ring - 1u, ring);
    }
    let a_cur = ring_area(robot, ring);
    var a_next = 0.0;
    var g_cur = 0.0;
    if k + 1u < count {
        a_next = ring_area(robot, ring + 1u);
        g_cur = ring_gap(robot, ring, ring + 1u);
    }
    let f = ring_factors(k, count, n, a_prev, a_cur, a_next, g_prev, g_cur);
    let i = ring_node(robot, ring, j);
    let prev = ring_node(robot, ring, (j + n - 1u) % n);
    let next = ring_node(robot, ring, (j + 1u) % n);
    let g = volume_gradient(position(prev), displacement(prev), position(next), displacement(next), f);
    return g * (inv_mass(i) * dlambda);
}

/// dlambda of each chamber of the colour being projected.
var<workgroup> chamber_dlambdas: array<f32, MAX_VOLUME_RINGS>;

/// One colour (chambers of `parity`) of the volume stage.
fn volume_colour(robot: RobotTable, lid: u32, h: f32, parity: u32) {
    // 1. dlambda per chamber
    for (var c = parity + 2u * lid; c < robot.chamber_count; c += 2u * WORKGROUP_SIZE) {
        chamber_dlambdas[c] = chamber_dlambda(robot, c, h);
    }
    colour_barrier();
    // 2. corrections of this thread's ring nodes, parked in their velocity slots
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        let n = robot.node_start + i;
        let entry = words[robot.node_rings + i];
        var correction = vec3<f32>(0.0);
        if entry != NOT_ON_A_RING {
            let ring = entry >> 8u;
            let j = entry & 0xffu;
            for (var c = parity; c < robot.chamber_count; c += 2u) {
                let record = chamber_record(robot, c);
                if ring >= record.x && ring <= record.y {
                    correction = chamber_correction(robot, c, ring, j, chamber_dlambdas[c]);
                }
            }
        }
        set_velocity(n, correction);
    }
    colour_barrier();
    // 3. every thread moves its own nodes
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        let n = robot.node_start + i;
        if words[robot.node_rings + i] != NOT_ON_A_RING {
            set_displacement(n, displacement(n) + velocity(n));
        }
    }
    colour_barrier();
}

/// Every chamber of `robot`: even ones, then odd ones.
fn volume(robot: RobotTable, lid: u32, h: f32) {
    if robot.chamber_count == 0u {
        return;
    }
    volume_colour(robot, lid, h, 0u);
    if robot.chamber_count > 1u {
        volume_colour(robot, lid, h, 1u);
    }
}

/// Test entry point: one volume stage of every robot.
@compute @workgroup_size(WORKGROUP_SIZE)
fn volume_stage(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    volume(robots[r], lid, globals.h);
}
