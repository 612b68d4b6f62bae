// The ground plane z = 0 as a square around the tile's target, with a
// metric grid drawn in the fragment shader (minor and major lines, both
// anti-aliased with screen-space derivatives and faded out where they would
// be denser than the pixels), the robot's shadow and distance fog.

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> GroundOut {
    // Two triangles, counter-clockwise seen from above.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[index % 6u];
    let world = vec3<f32>(view.ground.xy + c * view.fog.y, 0.0);
    var out: GroundOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    return out;
}

// Coverage (0..1) of the minor (x) and major (y) grid lines: minor lines
// one pixel wide, major lines two; both anti-aliased with screen-space
// derivatives and faded where they would be denser than the pixels allow.
fn grid_lines(coord: vec2<f32>) -> vec2<f32> {
    let cells = coord / view.fog.z;
    let per_pixel = max(fwidth(cells), vec2<f32>(1e-6));
    let minor_dist = abs(fract(cells - 0.5) - 0.5) / per_pixel;
    let minor = 1.0 - clamp(min(minor_dist.x, minor_dist.y), 0.0, 1.0);
    let ratio = view.fog.w / view.fog.z;
    let major_cells = cells / ratio;
    let major_dist = abs(fract(major_cells - 0.5) - 0.5) * ratio / per_pixel;
    let major = 1.0 - clamp(min(major_dist.x, major_dist.y) - 0.5, 0.0, 1.0);
    let density = max(per_pixel.x, per_pixel.y);
    return vec2<f32>(
        minor * (1.0 - smoothstep(0.12, 0.35, density)),
        major * (1.0 - smoothstep(0.12 * ratio, 0.35 * ratio, density)),
    );
}

@fragment
fn fs_main(in: GroundOut) -> @location(0) vec4<f32> {
    // The reference point is a whole number of metres: coordinates relative
    // to it put grid lines where the world's are.
    let lines = grid_lines(in.world.xy);
    var albedo = vec3<f32>(0.62, 0.60, 0.56);
    albedo = mix(albedo, vec3<f32>(0.36, 0.36, 0.36), 0.55 * lines.x);
    albedo = mix(albedo, vec3<f32>(0.16, 0.16, 0.17), 0.8 * lines.y);
    // A matte plane facing up: ambient of the sky plus the sun.
    let up = vec3<f32>(0.0, 0.0, 1.0);
    let visible = light_visibility_soft(in.world, up);
    let light = vec3<f32>(0.36, 0.39, 0.44) + LIGHT_COLOUR * (max(view.light_dir.z, 0.0) * visible);
    return vec4<f32>(fogged(albedo * light, in.world), 1.0);
}
