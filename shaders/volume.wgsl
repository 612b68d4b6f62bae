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
// One thread projects one chamber serially, in the CPU's order: areas and
// gaps are carried in a rolling window and each ring's neighbours'
// displacements are taken before the ring moves, so every gradient comes
// from the positions before the chamber's correction, as on the CPU.
// Neighbouring chambers share a ring: even chambers, barrier, odd chambers.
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

/// Projects chamber `c` of `robot` once.
fn project_chamber(robot: RobotTable, c: u32, h: f32) {
    let record = robot.chamber_start + c * CHAMBER_WORDS;
    let first = words[record];
    let last = words[record + 1u];
    let rest_volume = bitcast<f32>(words[record + 2u]);
    let compliance = bitcast<f32>(words[record + 3u]);
    let count = last - first + 1u;
    let n = robot.ring_size;
    // 1. the volume
    var volume = 0.0;
    var area_prev = ring_area(robot, first);
    for (var k = 0u; k + 1u < count; k++) {
        let area_next = ring_area(robot, first + k + 1u);
        let gap = ring_gap(robot, first + k, first + k + 1u);
        volume += 0.5 * (area_prev + area_next) * gap;
        area_prev = area_next;
    }
    let violation = volume - rest_volume;
    // 2. the denominator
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
        return;
    }
    let dlambda = -violation / (denominator + alpha);
    // 3. corrections; a ring's neighbours' displacements before it moved
    a_prev = 0.0;
    g_prev = 0.0;
    a_cur = ring_area(robot, first);
    for (var k = 0u; k < count; k++) {
        var a_next = 0.0;
        var g_cur = 0.0;
        if k + 1u < count {
            a_next = ring_area(robot, first + k + 1u);
            g_cur = ring_gap(robot, first + k, first + k + 1u);
        }
        let f = ring_factors(k, count, n, a_prev, a_cur, a_next, g_prev, g_cur);
        let d_first = displacement(ring_node(robot, first + k, 0u));
        var d_before = displacement(ring_node(robot, first + k, n - 1u));
        for (var j = 0u; j < n; j++) {
            let i = ring_node(robot, first + k, j);
            let prev = ring_node(robot, first + k, (j + n - 1u) % n);
            let next = ring_node(robot, first + k, (j + 1u) % n);
            var d_next = displacement(next);
            if j + 1u == n {
                d_next = d_first;
            }
            let d_own = displacement(i);
            let g = volume_gradient(position(prev), d_before, position(next), d_next, f);
            set_displacement(i, d_own + g * (inv_mass(i) * dlambda));
            d_before = d_own;
        }
        a_prev = a_cur;
        a_cur = a_next;
        g_prev = g_cur;
    }
}

/// Every chamber of `robot`: even ones, barrier, odd ones, barrier.
fn volume(robot: RobotTable, lid: u32, h: f32) {
    if robot.chamber_count == 0u {
        return;
    }
    for (var parity = 0u; parity < 2u; parity++) {
        for (var c = parity + 2u * lid; c < robot.chamber_count; c += 2u * WORKGROUP_SIZE) {
            project_chamber(robot, c, h);
        }
        colour_barrier();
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
