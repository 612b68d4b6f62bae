// bend.wgsl: stage 3, mirrors src/cpu/bend.rs.
// For a node triple a, b, c (along a strand, or around a ring) the sagitta
// `s = x_b - (x_a + x_c) / 2` keeps its rest length: `C = |s| - s0`,
// `grad_b = e`, `grad_a = grad_c = -e / 2`, `e = s / |s|` (skipped where
// `|s| <= SAGITTA_EPSILON`);
// `dlambda = (-C - alpha~ lambda) / (w_b + (w_a + w_c) / 4 + alpha~)`,
// `alpha~ = compliance / h^2`, `lambda` the multiplier accumulated over the
// substep's earlier sweeps (`bend_lambda`, 0 in the first sweep).
// Threads stride over the constraints of one colour; a barrier separates
// the colours.
#import common

/// `|s|` at or below this (m) leaves the constraint unprojected.
const SAGITTA_EPSILON: f32 = 1e-9;

/// Projects bend constraint `i` on the substep displacements and adds its
/// `dlambda` to `bend_lambda[i]` (`first`: the substep's first sweep, whose
/// multiplier starts at 0). Mirrors `cpu::bend::project_bend` and
/// `cpu::bend::bend` (with `sagitta_of` and `bend_gradient` inlined; each
/// node's position + inverse mass and displacement loaded once).
fn project_bend(i: u32, h: f32, first: bool) {
    let c = bends[i];
    // the first sweep starts the multiplier at 0 (an early exit below then
    // leaves it there); later sweeps add to the stored one
    var lambda = 0.0;
    if first {
        bend_lambda[i] = 0.0;
    } else {
        lambda = bend_lambda[i];
    }
    let na = nodes[c.a];
    let nb = nodes[c.b];
    let nc = nodes[c.c];
    let da = displacement(c.a);
    let db = displacement(c.b);
    let dc = displacement(c.c);
    // cpu::bend::sagitta_of: ((x_b - x_a) + (x_b - x_c)) / 2 from
    // cpu::relative differences
    let s = (((nb.xyz - na.xyz) + (db - da)) + ((nb.xyz - nc.xyz) + (db - dc))) * 0.5;
    let length = vec_length(s);
    if length <= SAGITTA_EPSILON {
        return;
    }
    let e = s * (1.0 / length);
    let violation = length - c.rest_sagitta;
    let ga = e * -0.5;
    let gb = e;
    let gc = e * -0.5;
    let wa = na.w;
    let wb = nb.w;
    let wc = nc.w;
    let alpha = c.compliance * (1.0 / (h * h));
    let denominator = wb + 0.25 * (wa + wc) + alpha;
    if denominator <= 0.0 {
        return;
    }
    let dlambda = (-violation - alpha * lambda) / denominator;
    bend_lambda[i] = lambda + dlambda;
    set_displacement(c.a, da + ga * (wa * dlambda));
    set_displacement(c.b, db + gb * (wb * dlambda));
    set_displacement(c.c, dc + gc * (wc * dlambda));
}

/// Every bend colour of `robot`, in order, a barrier after each;
/// `robot.bend_iterations` sweeps (`cpu::bend::bend`).
fn bend_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) {
    for (var sweep = 0u; sweep < robot.bend_iterations; sweep++) {
        for (var k = 0u; k < robot.bend_colour_count; k++) {
            let first = colours[robot.bend_colours + k].x;
            let last = colours[robot.bend_colours + k].y;
            for (var i = first + lid; i < last; i += WORKGROUP_SIZE) {
                project_bend(i, h, sweep == 0u);
            }
            displacement_barrier();
        }
    }
}
