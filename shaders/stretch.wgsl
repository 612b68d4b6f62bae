// stretch.wgsl: stage 2, mirrors src/cpu/stretch.rs and src/cpu/distance.rs.
// `C = |x_a - x_b| - l0`, `dlambda = -C / (w_a + w_b + compliance / h^2)`,
// `dx_a += w_a n dlambda`, `dx_b -= w_b n dlambda` with `n = (x_a - x_b) / |x_a - x_b|`,
// the nodes at `x = p + dx` (positions at the substep's start plus displacements).
// Threads stride over the constraints of one colour (no two share a node);
// a barrier separates the colours.
#import common

/// Projects one distance constraint on the substep displacements
/// (`tension_only`: springs skip compressed ones). Mirrors
/// `cpu::distance::project_distance` with `distance_gradient` inlined.
fn project_distance(c: DistanceConstraint, h: f32, tension_only: bool) {
    // each node's position + inverse mass and displacement, loaded once
    let na = nodes[c.a];
    let nb = nodes[c.b];
    let da = displacement(c.a);
    let db = displacement(c.b);
    let wa = na.w;
    let wb = nb.w;
    // cpu::relative(a, b)
    let delta = (na.xyz - nb.xyz) + (da - db);
    let length = vec_length(delta);
    if length <= 1e-12 {
        return;
    }
    let n = delta / length;
    let violation = length - c.rest_length;
    if tension_only && violation <= 0.0 {
        return;
    }
    let alpha_tilde = c.compliance / (h * h);
    let denominator = wa + wb + alpha_tilde;
    if denominator <= 0.0 {
        return;
    }
    let dlambda = -violation / denominator;
    set_displacement(c.a, da + n * (wa * dlambda));
    set_displacement(c.b, db - n * (wb * dlambda));
}

/// Projects the constraints `[first, last)` of `distance`, one colour,
/// strided over the workgroup's threads.
fn project_distance_colour(first: u32, last: u32, lid: u32, h: f32, tension_only: bool) {
    for (var i = first + lid; i < last; i += WORKGROUP_SIZE) {
        project_distance(distance[i], h, tension_only);
    }
}

/// Every stretch colour of `robot`, in order, a barrier after each.
fn stretch_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) {
    for (var k = 0u; k < robot.stretch_colour_count; k++) {
        let first = colours[robot.stretch_colours + k].x;
        let last = colours[robot.stretch_colours + k].y;
        project_distance_colour(first, last, lid, h, false);
        colour_barrier();
    }
}
