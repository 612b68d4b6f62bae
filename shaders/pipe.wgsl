// pipe.wgsl: stage 10, mirrors src/cpu/pipe.rs.
// The inside of a straight pipe along x, radius R around the axis
// (y_a, z_a): a node of contact radius r farther than R - r from the axis
// is moved back along the outward normal n by the penetration p; its
// axial motion d_x and circumferential motion d . e_theta
// (e_theta = (0, -n_z, n_y)) then stick or slide by the ground's rule
// (contact.wgsl `friction_keep`), so the wall holds the robot all around.
//
// A pipe route (ROBOT_ROUTE; src/route.rs, docs/physics.md "Pipe routes"):
// the node's nearest centreline point over the route's pieces (a line: the
// clamped projection; an arc: the clamped polar angle; a helix: Newton on
// the screw angle), the local wall of radius R(s) and slope R' there, and
// the same projection and friction rule as `cpu::pipe::route`. The CPU
// forms the geometry in f64; here it is f32, each piece's point formed
// relative to its anchor ((shift - anchor) + position + displacement), so
// the two agree to the f32 rounding of a point a bend radius from its
// anchor (~1e-7 m), not in bits.
#import common
#import contact

/// Entry `k` (a vec4: two f32 pairs) of the piece at `at` in `df64_table`.
fn route_word(at: u32, k: u32) -> vec4<f32> {
    return vec4<f32>(df64_table[at + 2u * k], df64_table[at + 2u * k + 1u]);
}

/// Point (relative to the piece's anchor), unit tangent and local
/// arclength of the nearest point of the piece at `at` to `q` (relative
/// to the anchor too).
struct RouteNearest {
    point: vec3<f32>,
    tangent: vec3<f32>,
    t: f32,
}

fn route_piece_nearest(at: u32, q: vec3<f32>) -> RouteNearest {
    let head = route_word(at, 0u);
    let w2 = route_word(at, 2u);
    let w3 = route_word(at, 3u);
    let kind = u32(head.x);
    var out: RouteNearest;
    if kind == ROUTE_LINE {
        let t = clamp(dot(q, w3.xyz), head.z, head.w);
        out.point = w3.xyz * t;
        out.tangent = w3.xyz;
        out.t = t;
        return out;
    }
    let w4 = route_word(at, 4u);
    if kind == ROUTE_ARC {
        let radius = w2.w;
        let angle = w3.w;
        let u = w3.xyz;
        let v = w4.xyz;
        let qu = dot(q, u);
        let qv = dot(q, v);
        var phi = atan2(qv, qu);
        // one Newton step on the polar angle (qv cos - qu sin = 0): the
        // device's atan2 may be far less exact than f32 rounding (Vulkan
        // allows 4096 ulp; on lavapipe ~1e-6 rad was seen), and on a steep
        // radius profile an arclength error of R_b times that moves the
        // wall by R' times it (tests/gpu_route.rs)
        phi += (qv * cos(phi) - qu * sin(phi)) / (qu * cos(phi) + qv * sin(phi));
        if phi < 0.0 {
            phi += 6.2831853;
        }
        if phi > angle {
            // past the end: the nearer end by angle
            phi = select(0.0, angle, phi - angle < 6.2831853 - phi);
        }
        let c = cos(phi);
        let sn = sin(phi);
        out.point = radius * (c * u + sn * v);
        out.tangent = -sn * u + c * v;
        out.t = radius * phi;
        return out;
    }
    // a helix
    let w5 = route_word(at, 5u);
    let a = w2.w;
    let cc = w3.w;
    let phi_end = w4.w;
    let k = w5.w;
    let e1 = w3.xyz;
    let e2 = w4.xyz;
    let e3 = w5.xyz;
    let x1 = dot(q, e1);
    let x2 = dot(q, e2);
    let x3 = dot(q, e3);
    let polar = atan2(x2, x1);
    let turn = round((x3 / cc - polar) / 6.2831853);
    var phi = clamp(polar + 6.2831853 * turn, 0.0, phi_end);
    for (var i = 0u; i < 6u; i++) {
        let sn = sin(phi);
        let c = cos(phi);
        let g = a * x1 * sn - a * x2 * c - cc * x3 + cc * cc * phi;
        let dg = a * x1 * c + a * x2 * sn + cc * cc;
        if dg <= 0.0 {
            break;
        }
        phi = clamp(phi - g / dg, 0.0, phi_end);
    }
    let sn = sin(phi);
    let c = cos(phi);
    out.point = a * c * e1 + a * sn * e2 + cc * phi * e3;
    out.tangent = (-a * sn * e1 + a * c * e2 + cc * e3) / k;
    out.t = k * phi;
    return out;
}

/// The route's inner radius at arclength `s` and its slope (src/route.rs
/// `Profile::radius`).
fn route_radius(route: RouteBlock, s: f32) -> vec2<f32> {
    let p = route.profile_params;
    if route.profile == PROFILE_TABLE {
        let at = route.first_piece + route.pieces * ROUTE_PIECE_ENTRIES;
        let first = df64_table[at];
        let last = df64_table[at + route.knots - 1u];
        if s <= first.x {
            return vec2<f32>(first.y, 0.0);
        }
        if s >= last.x {
            return vec2<f32>(last.y, 0.0);
        }
        var k = 1u;
        while k + 1u < route.knots && df64_table[at + k].x <= s {
            k++;
        }
        let a = df64_table[at + k - 1u];
        let b = df64_table[at + k];
        let slope = (b.y - a.y) / (b.x - a.x);
        return vec2<f32>(a.y + slope * (s - a.x), slope);
    }
    if route.profile == PROFILE_HOURGLASS {
        let x = s - p.z;
        if abs(x) >= 0.5 * p.w {
            return vec2<f32>(p.x, 0.0);
        }
        let w = 6.2831853 / p.w;
        let depth = p.x - p.y;
        return vec2<f32>(p.x - depth * 0.5 * (1.0 + cos(w * x)), depth * 0.5 * w * sin(w * x));
    }
    return vec2<f32>(p.x, 0.0);
}

/// A table profile's wall nearest to the point `(s, rho)` of the meridian
/// half-plane (src/route.rs `Profile::table_wall`): the signed distance to
/// the knots' polyline (> 0 outside the tube) and the outward unit normal
/// `(n_s, n_rho)`, over every segment and the constant runs beyond the ends.
fn route_table_wall(route: RouteBlock, s: f32, rho: f32) -> vec3<f32> {
    let at = route.first_piece + route.pieces * ROUTE_PIECE_ENTRIES;
    let first = df64_table[at];
    let last = df64_table[at + route.knots - 1u];
    let profile = route_radius(route, s);
    let q = vec2<f32>(s, rho);
    var off = vec2<f32>(min(s, first.x), first.y) - q;
    var best = dot(off, off);
    let end = vec2<f32>(max(s, last.x), last.y) - q;
    if dot(end, end) < best {
        off = end;
        best = dot(end, end);
    }
    for (var k = 1u; k < route.knots; k++) {
        let a = df64_table[at + k - 1u];
        let e = df64_table[at + k] - a;
        let t = clamp(dot(q - a, e) / dot(e, e), 0.0, 1.0);
        let d = (a + t * e) - q;
        if dot(d, d) < best {
            off = d;
            best = dot(d, d);
        }
    }
    let distance = sqrt(best);
    var sign = -1.0;
    if rho < profile.x {
        sign = 1.0;
    }
    if distance > 0.0 && is_finite_f32(distance) {
        return vec3<f32>(-sign * distance, sign * off / distance);
    }
    let norm = sqrt(1.0 + profile.y * profile.y);
    return vec3<f32>(0.0, -profile.y / norm, 1.0 / norm);
}

/// An hourglass's wall nearest to the point `(s, rho)` of the meridian
/// half-plane (src/route.rs `Profile::wall`): the signed distance to the
/// curve `rho = R(s)` (> 0 outside the tube) and the outward unit normal
/// `(n_s, n_rho)`: the constant runs either side of the waist, then the
/// waist within the vertical distance of `s`, sampled at
/// HOURGLASS_SAMPLES + 1 points and refined by HOURGLASS_NEWTON steps of
/// Newton's method on `g = (x - s) + (R(x) - rho) R'(x)`.
fn route_hourglass_wall(route: RouteBlock, s: f32, rho: f32) -> vec3<f32> {
    let p = route.profile_params;
    let outer = p.x;
    let centre = p.z;
    let half = 0.5 * p.w;
    let profile = route_radius(route, s);
    let reach = abs(rho - profile.x);
    let left = vec2<f32>(min(s, centre - half) - s, outer - rho);
    let right = vec2<f32>(max(s, centre + half) - s, outer - rho);
    var best = min(dot(left, left), dot(right, right));
    // the slope of the curve at the nearest point so far (0 on the runs)
    var foot_slope = 0.0;
    let lo = max(s - reach, centre - half);
    let hi = min(s + reach, centre + half);
    if lo < hi {
        let w = 6.2831853 / p.w;
        let half_depth = 0.5 * (outer - p.y);
        var start = lo;
        var start_d2 = 3.0e38;
        for (var i = 0u; i <= HOURGLASS_SAMPLES; i++) {
            let xi = lo + (hi - lo) * f32(i) / f32(HOURGLASS_SAMPLES);
            let d = vec2<f32>(xi - s, outer - half_depth * (1.0 + cos(w * (xi - centre))) - rho);
            if dot(d, d) < start_d2 {
                start = xi;
                start_d2 = dot(d, d);
            }
        }
        var x = start;
        for (var i = 0u; i < HOURGLASS_NEWTON; i++) {
            let sn = sin(w * (x - centre));
            let c = cos(w * (x - centre));
            let r = outer - half_depth * (1.0 + c);
            let dr = half_depth * w * sn;
            let g = (x - s) + (r - rho) * dr;
            let dg = 1.0 + dr * dr + (r - rho) * half_depth * w * w * c;
            if dg <= 0.0 {
                break;
            }
            x = clamp(x - g / dg, lo, hi);
        }
        // the last iterate unless it is farther than the sample it
        // started from (the direction wants the converged point)
        var d = vec2<f32>(x - s, outer - half_depth * (1.0 + cos(w * (x - centre))) - rho);
        if dot(d, d) > start_d2 {
            x = start;
            d = vec2<f32>(x - s, outer - half_depth * (1.0 + cos(w * (x - centre))) - rho);
        }
        if dot(d, d) < best {
            best = dot(d, d);
            foot_slope = half_depth * w * sin(w * (x - centre));
        }
    }
    let distance = sqrt(best);
    var sign = -1.0;
    if rho < profile.x {
        sign = 1.0;
    }
    if distance > 0.0 && is_finite_f32(distance) {
        // the curve's normal at its nearest point (the offset is along it
        // there; its own direction would carry the foot's f32 rounding
        // over the distance)
        let norm = sqrt(1.0 + foot_slope * foot_slope);
        return vec3<f32>(-sign * distance, -foot_slope / norm, 1.0 / norm);
    }
    let norm = sqrt(1.0 + profile.y * profile.y);
    return vec3<f32>(0.0, -profile.y / norm, 1.0 / norm);
}

/// The largest wall normal force on one of this thread's nodes of a
/// route robot so far in the frame, N (src/cpu/pipe.rs `route` records
/// the robot's in `State::wall_peak_force`): set when a frame begins
/// (shaders/step.wgsl `step_frame`), raised by `route_node`, max-reduced
/// over the workgroup at the frame's end (shaders/metrics.wgsl
/// `end_frame`). Private per invocation: no atomics.
var<private> wall_peak: f32;

/// The nearest centreline point of a route to a robot-local point.
struct RouteHit {
    /// From the centreline point to the point.
    radial: vec3<f32>,
    /// The centreline's unit tangent there.
    tangent: vec3<f32>,
    /// Its arclength, m.
    s: f32,
}

/// The nearest centreline point over the route's pieces to `local`, a
/// point relative to the robot's origin, which lies `shift` from the
/// route's build frame (src/route.rs `Route::nearest`).
fn route_nearest_point(route: RouteBlock, shift: vec3<f32>, local: vec3<f32>) -> RouteHit {
    var best = 3.0e38;
    var hit: RouteHit;
    hit.radial = vec3<f32>(0.0);
    hit.tangent = vec3<f32>(1.0, 0.0, 0.0);
    hit.s = 0.0;
    for (var i = 0u; i < route.pieces; i++) {
        let at = route.first_piece + i * ROUTE_PIECE_ENTRIES;
        let bound = route_word(at, 1u);
        if bound.w >= 0.0 {
            let lower = vec_length((shift - bound.xyz) + local) - bound.w;
            if lower > 0.0 && lower * lower >= best {
                continue;
            }
        }
        let q = (shift - route_word(at, 2u).xyz) + local;
        let near = route_piece_nearest(at, q);
        let off = q - near.point;
        let d2 = dot(off, off);
        if d2 < best {
            best = d2;
            hit.radial = off;
            hit.tangent = near.tangent;
            hit.s = route_word(at, 0u).y + near.t;
        }
    }
    return hit;
}

/// The offset of `robot`'s origin from its route's build frame, m, as
/// `robot_frames` holds it at the frame's start.
fn route_shift(robot: RobotTable) -> vec3<f32> {
    return vec3<f32>(vec2<f32>(robot_frames[robot.route.robot].route_quanta) * RECENTRE_QUANTUM, 0.0);
}

/// Resolves route-wall contact of node `n` of `robot` (which is in a
/// route) in a substep `h`; returns whether it touches the wall
/// (cpu::pipe::route).
fn route_node(robot: RobotTable, n: u32, h: f32) -> bool {
    if inv_mass(n) == 0.0 {
        return false;
    }
    let route = robot.route;
    let hit = route_nearest_point(route, route_shift(robot), position(n) + displacement(n));
    var radial = hit.radial;
    let tangent = hit.tangent;
    let s = hit.s;
    // the nearest point's offset is perpendicular to the tangent; drop
    // what rounding leaves along it
    radial = radial - tangent * dot(radial, tangent);
    let rho = vec_length(radial);
    if rho == 0.0 || !is_finite_f32(rho) {
        return false;
    }
    let e_rho = radial / rho;
    var normal: vec3<f32>;
    var penetration: f32;
    var meridian: vec3<f32>;
    if route.profile == PROFILE_CONSTANT {
        let profile = route_radius(route, s);
        let norm = sqrt(1.0 + profile.y * profile.y);
        normal = (e_rho - profile.y * tangent) / norm;
        penetration = (rho - profile.x) / norm + robot.contact_radius;
        meridian = (tangent + profile.y * e_rho) / norm;
    } else {
        // the nearest point of the table's polyline or the hourglass's
        // curve in the meridian plane
        var wall: vec3<f32>;
        if route.profile == PROFILE_TABLE {
            wall = route_table_wall(route, s, rho);
        } else {
            wall = route_hourglass_wall(route, s, rho);
        }
        normal = wall.y * tangent + wall.z * e_rho;
        penetration = wall.x + robot.contact_radius;
        meridian = wall.z * tangent - wall.y * e_rho;
    }
    if penetration <= 0.0 || !is_finite_f32(penetration) {
        return false;
    }
    let around_axis = cross(meridian, normal);
    // back onto the wall along the normal
    let moved = displacement(n) - normal * penetration;
    let along_normal = dot(moved, normal);
    let forward = dot(moved, meridian);
    let around = dot(moved, around_axis);
    let keep = friction_keep(robot, forward, around, penetration);
    set_displacement(n, normal * along_normal + (meridian * forward + around_axis * around) * keep);
    // the wall's normal force of this substep, inward, m p / h^2 (src/sensors.rs)
    let force = penetration / (inv_mass(n) * h * h);
    add_contact_force(robot, n, -(normal * force));
    wall_peak = max(wall_peak, force);
    return true;
}

/// Resolves pipe contact of node `n` of `robot` (which is in a pipe) in a
/// substep `h`; returns whether it touches the wall.
fn pipe_node(robot: RobotTable, n: u32, h: f32) -> bool {
    if inv_mass(n) == 0.0 {
        return false;
    }
    let limit = robot.pipe.radius - robot.contact_radius;
    let p = position(n);
    var d = displacement(n);
    // offset from the axis, differences first
    let qy = (p.y - robot.pipe.axis.x) + d.y;
    let qz = (p.z - robot.pipe.axis.y) + d.z;
    let rho = sqrt(qy * qy + qz * qz);
    let penetration = rho - limit;
    if penetration <= 0.0 || !is_finite_f32(penetration) {
        return false;
    }
    let ny = qy / rho;
    let nz = qz / rho;
    // the wall's normal force of this substep, inward, m p / h^2 (src/sensors.rs)
    let normal = penetration / (inv_mass(n) * h * h);
    add_contact_force(robot, n, vec3<f32>(0.0, -(ny * normal), -(nz * normal)));
    // back onto the wall along the normal
    let dy = d.y - ny * penetration;
    let dz = d.z - nz * penetration;
    // radial and circumferential parts of the corrected motion
    let radial = dy * ny + dz * nz;
    let around = dz * ny - dy * nz;
    let keep = friction_keep(robot, d.x, around, penetration);
    if keep != 1.0 {
        let kept = around * keep;
        d.x = d.x * keep;
        d.y = radial * ny - kept * nz;
        d.z = radial * nz + kept * ny;
    } else {
        d.y = dy;
        d.z = dz;
    }
    set_displacement(n, d);
    return true;
}

/// The stage at node `n`: 1 when the node touches (stage table, src/stages.rs).
fn pipe_at_node(robot: RobotTable, n: u32, h: f32) -> u32 {
    if (robot.flags & ROBOT_ROUTE) != 0u {
        return select(0u, 1u, route_node(robot, n, h));
    }
    if (robot.flags & ROBOT_PIPE) != 0u && pipe_node(robot, n, h) {
        return 1u;
    }
    return 0u;
}
