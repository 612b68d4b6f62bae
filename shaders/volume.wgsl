// volume.wgsl: stage 7, mirrors src/cpu/volume.rs.
// The hydrostatic skeleton: per chamber (rings a..=b of crossings) the
// enclosed volume V = sum_i (A_i + A_{i+1}) / 2 * D_i (ring cross-section
// areas A_i, shoelace in y-z relative to the ring's first node; mean axial
// gaps D_i) is held at its rest value, C = V - V_0 = 0, one XPBD step:
// dlambda = -C / (sum w |grad|^2 + compliance / h^2). Gradients:
// dV/dx_ij = ((A_{i-1} + A_i) / 2 - (A_i + A_{i+1}) / 2) / N,
// dV/d(y, z)_ij = s_i (z_{j+1} - z_{j-1}, y_{j-1} - y_{j+1}) / 2,
// s_i = (D_{i-1} + D_i) / 2 (terms outside the chamber dropped).
//
// Four passes per colour (neighbouring chambers share a ring: even
// chambers, then odd ones), so that every node is written only by the
// thread that owns it (nodes lid, lid + WG, ... as in end_substep):
// 0. one thread per ring computes its cross-section and the gap to the
//    next ring into workgroup memory;
// 1. one thread per chamber sums C and sum w |grad|^2 serially, in the
//    CPU's order, and its dlambda into workgroup memory;
// 2. each thread computes the correction g w dlambda of its own ring
//    nodes from the unmoved positions and parks it in the node's velocity
//    slot (free between predict and finalize: finalize rewrites it);
// 3. each thread adds the parked correction to its nodes' displacements.
#import common

/// Global node j of ring `ring` of `robot`.
fn ring_node(robot: RobotTable, ring: u32, j: u32) -> u32 {
    return node_lists[robot.ring_start + ring * robot.ring_size + j];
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
fn chamber_record(robot: RobotTable, c: u32) -> VolumeChamber {
    return chambers[robot.chamber_start + c];
}

/// Cross-section area of every ring and the gap to the next one, at the
/// positions of the colour being projected (pass 0).
var<workgroup> ring_areas: array<f32, MAX_VOLUME_RINGS>;
var<workgroup> ring_gaps: array<f32, MAX_VOLUME_RINGS>;
/// dlambda of each chamber of the colour being projected (pass 1).
var<workgroup> chamber_dlambdas: array<f32, MAX_VOLUME_RINGS>;

/// dV/dx per node and dV/dA of ring `ring` in the chamber `record`.
fn chamber_factors(record: VolumeChamber, ring: u32, n: u32) -> vec2<f32> {
    let first = record.first_ring;
    let k = ring - first;
    let count = record.last_ring - first + 1u;
    var a_prev = 0.0;
    var g_prev = 0.0;
    if k > 0u {
        a_prev = ring_areas[ring - 1u];
        g_prev = ring_gaps[ring - 1u];
    }
    var a_next = 0.0;
    var g_cur = 0.0;
    if k + 1u < count {
        a_next = ring_areas[ring + 1u];
        g_cur = ring_gaps[ring];
    }
    return ring_factors(k, count, n, a_prev, ring_areas[ring], a_next, g_prev, g_cur);
}

/// The gradient of chamber `record`'s volume at node j of ring `ring`.
fn chamber_gradient(robot: RobotTable, record: VolumeChamber, ring: u32, j: u32) -> vec3<f32> {
    let n = robot.ring_size;
    let prev = ring_node(robot, ring, (j + n - 1u) % n);
    let next = ring_node(robot, ring, (j + 1u) % n);
    let f = chamber_factors(record, ring, n);
    return volume_gradient(position(prev), displacement(prev), position(next), displacement(next), f);
}

/// dlambda of chamber `c` (0 when it cannot be projected): pass 1, in the
/// CPU's order.
fn chamber_dlambda(robot: RobotTable, c: u32, h: f32) -> f32 {
    let record = chamber_record(robot, c);
    let rest_volume = record.rest_volume;
    let compliance = record.compliance;
    var volume = 0.0;
    for (var ring = record.first_ring; ring < record.last_ring; ring++) {
        volume += 0.5 * (ring_areas[ring] + ring_areas[ring + 1u]) * ring_gaps[ring];
    }
    let violation = volume - rest_volume;
    var denominator = 0.0;
    for (var ring = record.first_ring; ring <= record.last_ring; ring++) {
        for (var j = 0u; j < robot.ring_size; j++) {
            let g = chamber_gradient(robot, record, ring, j);
            denominator += inv_mass(ring_node(robot, ring, j)) * length_squared(g);
        }
    }
    let alpha = compliance / (h * h);
    if !(is_finite_f32(violation) && denominator + alpha > 0.0) {
        return 0.0;
    }
    return -violation / (denominator + alpha);
}

/// One colour (chambers of `parity`) of the volume stage.
fn volume_colour(robot: RobotTable, lid: u32, h: f32, parity: u32) {
    // 0. cross-sections and gaps of every ring (chambers cover rings 0 ..= last)
    let rings = chamber_record(robot, robot.chamber_count - 1u).last_ring + 1u;
    for (var ring = lid; ring < rings; ring += WORKGROUP_SIZE) {
        ring_areas[ring] = ring_area(robot, ring);
        if ring + 1u < rings {
            ring_gaps[ring] = ring_gap(robot, ring, ring + 1u);
        }
    }
    colour_barrier();
    // 1. dlambda per chamber
    for (var c = parity + 2u * lid; c < robot.chamber_count; c += 2u * WORKGROUP_SIZE) {
        chamber_dlambdas[c] = chamber_dlambda(robot, c, h);
    }
    colour_barrier();
    // 2. corrections of this thread's ring nodes, parked in their velocity slots
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        let n = robot.node_start + i;
        let entry = node_lists[robot.node_rings + i];
        var correction = vec3<f32>(0.0);
        if entry != NOT_ON_A_RING {
            let ring = entry >> 8u;
            let j = entry & 0xffu;
            for (var c = parity; c < robot.chamber_count; c += 2u) {
                let record = chamber_record(robot, c);
                if ring >= record.first_ring && ring <= record.last_ring {
                    let g = chamber_gradient(robot, record, ring, j);
                    correction = g * (inv_mass(n) * chamber_dlambdas[c]);
                }
            }
        }
        set_velocity(n, correction);
    }
    colour_barrier();
    // 3. every thread moves its own nodes
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        let n = robot.node_start + i;
        if node_lists[robot.node_rings + i] != NOT_ON_A_RING {
            set_displacement(n, displacement(n) + velocity(n));
        }
    }
    colour_barrier();
}

/// Every chamber of `robot`: even ones, then odd ones.
fn volume_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) {
    if robot.chamber_count == 0u {
        return;
    }
    volume_colour(robot, lid, h, 0u);
    if robot.chamber_count > 1u {
        volume_colour(robot, lid, h, 1u);
    }
}
