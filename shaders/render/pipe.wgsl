// A straight pipe of inner radius `view.pipe_point.w` around the axis
// through `view.pipe_point.xyz` along `view.pipe_axis.xyz`, drawn cut-away:
// its inside (the far wall, whose outward faces point away from the camera)
// opaque with rings every minor grid spacing and lines every 30 degrees, so
// motion against the wall is visible, and its near wall as faint glass.
// A pipe route's wall is the same drawing of a tessellated tube
// (`vs_route`, the mesh from src/render/tube.rs).

const PIPE_SECTORS: u32 = 48u;

struct PipeOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    // Outward unit normal of the wall.
    @location(1) radial: vec3<f32>,
    // x: coordinate along the axis from the reference point, m (rings at
    // whole multiples of the grid spacing line up with the world's); y:
    // angle around the axis, turns.
    @location(2) surface: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> PipeOut {
    let sector = index / 6u;
    // Quad corners (around, along), counter-clockwise seen from outside.
    var corners = array<vec2<u32>, 6>(
        vec2<u32>(0u, 0u), vec2<u32>(1u, 0u), vec2<u32>(1u, 1u),
        vec2<u32>(0u, 0u), vec2<u32>(1u, 1u), vec2<u32>(0u, 1u),
    );
    let corner = corners[index % 6u];
    let turns = f32(sector + corner.x) / f32(PIPE_SECTORS);
    let theta = 6.283185307 * turns;
    let w = view.pipe_axis.xyz;
    let basis = across_axis(w);
    let radial = cos(theta) * basis[0] + sin(theta) * basis[1];
    let along = select(-view.pipe_axis.w, view.pipe_axis.w, corner.y == 1u);
    let world = view.pipe_point.xyz + along * w + view.pipe_point.w * radial;
    var out: PipeOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.radial = radial;
    out.surface = vec2<f32>(dot(world, w), turns);
    return out;
}

// One vertex of a pipe route's tube. Mirrors `render::tube::TubeVertex`.
struct RouteVertex {
    // xyz: build-frame position, m; w: arclength of its ring, m.
    @location(0) position: vec4<f32>,
    // xyz: outward unit normal; w: angle around the ring, turns.
    @location(1) normal: vec4<f32>,
}

// A pipe route's wall: the tube's vertices moved by the tile's offset of
// the build frame. Rings of the inside fall every minor grid spacing of
// arclength.
@vertex
fn vs_route(v: RouteVertex) -> PipeOut {
    let world = v.position.xyz + view.route_offset.xyz;
    var out: PipeOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.radial = v.normal.xyz;
    out.surface = vec2<f32>(v.position.w, v.normal.w);
    return out;
}

// (u, v) with u x v = w (Duff et al. 2017).
fn across_axis(w: vec3<f32>) -> mat2x3<f32> {
    let s = select(-1.0, 1.0, w.z >= 0.0);
    let a = -1.0 / (s + w.z);
    let b = w.x * w.y * a;
    return mat2x3<f32>(
        vec3<f32>(1.0 + s * w.x * w.x * a, s * b, -s * w.x),
        vec3<f32>(b, s + w.y * w.y * a, -w.y),
    );
}

fn line_coverage(coord: f32, spacing: f32) -> f32 {
    let cells = coord / spacing;
    let per_pixel = max(fwidth(cells), 1e-6);
    let to_line = abs(fract(cells - 0.5) - 0.5) / per_pixel;
    return (1.0 - clamp(to_line, 0.0, 1.0)) * (1.0 - smoothstep(0.12, 0.35, per_pixel));
}

// The inside of the far wall (drawn with front faces culled).
@fragment
fn fs_inside(in: PipeOut) -> @location(0) vec4<f32> {
    let rings = line_coverage(in.surface.x, view.fog.z);
    let lines = line_coverage(in.surface.y, 1.0 / 12.0);
    var albedo = vec3<f32>(0.50, 0.55, 0.60);
    albedo = mix(albedo, vec3<f32>(0.28, 0.31, 0.35), 0.6 * max(rings, lines));
    let n = -in.radial;
    let lit = shade(albedo, n, in.world, 24.0, 0.1, light_visibility(in.world, n));
    return vec4<f32>(fogged(lit, in.world), 1.0);
}

// The near wall as faint glass (front faces, blended, no depth write):
// more opaque where the wall is seen edge-on, which outlines the pipe.
@fragment
fn fs_outside(in: PipeOut) -> @location(0) vec4<f32> {
    let v = normalize(view.eye.xyz - in.world);
    let edge = 1.0 - abs(dot(v, in.radial));
    let alpha = 0.08 + 0.35 * pow(edge, 3.0);
    return vec4<f32>(vec3<f32>(0.70, 0.80, 0.90), alpha);
}
