// stretch.wgsl: mirrors src/cpu/stretch.rs (the direct solve of a strand
// chain) and src/cpu/distance.rs (`project_distance`, which the return
// springs use). A thread solves one strand chain: the Thomas algorithm on
// the chain's tridiagonal system `(J W J^T + alpha~) dlambda = -C`, its
// forward sweep's directions and coefficients kept in `chain_scratch`
// (two vec4 per stretch constraint: (n, c'), (d', 0, 0, 0)), then the back
// substitution applies every segment's correction. Chains of one colour
// share no node; a barrier separates the colours.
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

/// Solves the strand chain of stretch constraints `[first, last)` (in
/// order along the strand). Mirrors `cpu::stretch::solve_chain`.
fn solve_chain(first: u32, last: u32, h: f32) {
    let inv_h2 = 1.0 / (h * h);
    var previous_n = vec3<f32>(0.0);
    // 1 / pivot of the previous segment, completed to c' by its coupling
    var previous_c = 0.0;
    var previous_d = 0.0;
    for (var i = first; i < last; i++) {
        let c = distance[i];
        let na = nodes[c.a];
        let nb = nodes[c.b];
        let delta = (na.xyz - nb.xyz) + (displacement(c.a) - displacement(c.b));
        let length = vec_length(delta);
        var n = vec3<f32>(0.0);
        var violation = 0.0;
        if length > 1e-12 {
            n = delta * (1.0 / length);
            violation = length - c.rest_length;
        }
        let diagonal = na.w + nb.w + c.compliance * inv_h2;
        var pivot = diagonal;
        var rhs = -violation;
        if i > first {
            let coupling = -na.w * vec_dot(previous_n, n);
            previous_c = previous_c * coupling;
            pivot = diagonal - coupling * previous_c;
            rhs = -violation - coupling * previous_d;
            chain_scratch[2u * (i - 1u)] = vec4<f32>(previous_n, previous_c);
            chain_scratch[2u * (i - 1u) + 1u] = vec4<f32>(previous_d, 0.0, 0.0, 0.0);
        }
        previous_n = n;
        if pivot <= 0.0 {
            previous_c = 0.0;
            previous_d = 0.0;
        } else {
            let inv_pivot = 1.0 / pivot;
            previous_c = inv_pivot;
            previous_d = rhs * inv_pivot;
        }
    }
    if last > first {
        chain_scratch[2u * (last - 1u)] = vec4<f32>(previous_n, previous_c);
        chain_scratch[2u * (last - 1u) + 1u] = vec4<f32>(previous_d, 0.0, 0.0, 0.0);
    }
    var next = 0.0;
    for (var j = last; j > first; j--) {
        let i = j - 1u;
        let nc = chain_scratch[2u * i];
        var dlambda = chain_scratch[2u * i + 1u].x;
        if i + 1u < last {
            dlambda = dlambda - nc.w * next;
        }
        next = dlambda;
        let c = distance[i];
        let wa = inv_mass(c.a);
        let wb = inv_mass(c.b);
        let n = nc.xyz;
        set_displacement(c.a, displacement(c.a) + n * (wa * dlambda));
        set_displacement(c.b, displacement(c.b) - n * (wb * dlambda));
    }
}

/// Every strand-chain colour of `robot`, in order, a barrier after each:
/// `colours[robot.stretch_colours + k]` is the colour's range of chain
/// entries in `colours`, each chain entry its range in `distance`.
fn stretch_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) {
    for (var k = 0u; k < robot.stretch_colour_count; k++) {
        let chains = colours[robot.stretch_colours + k];
        for (var j = chains.x + lid; j < chains.y; j += WORKGROUP_SIZE) {
            let chain = colours[j];
            solve_chain(chain.x, chain.y, h);
        }
        displacement_barrier();
    }
}
