// Shared by the render shaders (src/render/pipeline.rs prepends this file to
// each of them): the per-tile view, lighting with a shadow map, distance fog.
//
// Coordinates are world metres relative to the tile's reference point (an
// integer number of metres near the camera's target, chosen on the host in
// f64), so f32 keeps sub-micrometre spacing wherever the robot has crawled.
// Colours are linear RGB; the colour target is sRGB, so the hardware encodes.

// Mirrors `render::pipeline::ViewUniform` (a test checks size and offsets).
struct View {
    // World (relative to the reference) to clip space of the camera.
    view_proj: mat4x4<f32>,
    // World to clip space of the shadow-casting light (orthographic).
    light_view_proj: mat4x4<f32>,
    // xyz: camera position; w: unused.
    eye: vec4<f32>,
    // xyz: unit vector toward the light; w: shadow-map layer of this tile.
    light_dir: vec4<f32>,
    // xyz: the robot's origin minus the reference point, m; w: unused.
    robot_offset: vec4<f32>,
    // rgb: background (sky) colour, linear; w: distance where fog begins, m.
    background: vec4<f32>,
    // x: distance where fog is complete, m; y: half extent of the ground
    // square, m; z: minor grid spacing, m; w: major grid spacing, m.
    fog: vec4<f32>,
    // xyz: a point on the pipe's axis; w: the pipe's inner radius (0 = none), m.
    pipe_point: vec4<f32>,
    // xyz: the pipe's unit axis; w: half its length, m.
    pipe_axis: vec4<f32>,
    // xy: ground centre (relative to the reference), m; z: 1 when the
    // ground is drawn; w: unused.
    ground: vec4<f32>,
    // x: offset along the normal against shadow acne, m (about a shadow
    // texel); y: depth bias in the light's clip space; z: strength of the
    // shadow (0 none .. 1 black); w: unused.
    shadow: vec4<f32>,
    // xyz: where the robot's build frame (that of its pipe route) lies,
    // minus the reference point, m; w: unused.
    route_offset: vec4<f32>,
}

@group(0) @binding(0) var<uniform> view: View;

@group(2) @binding(0) var shadow_map: texture_depth_2d_array;
@group(2) @binding(1) var shadow_sampler: sampler_comparison;

// Where `world` (offset along `normal` against shadow acne) falls in the
// tile's shadow-map layer: xy texture coordinates, z depth; w = 0 outside
// the light's box (lit).
fn shadow_coord(world: vec3<f32>, normal: vec3<f32>) -> vec4<f32> {
    let p = view.light_view_proj * vec4<f32>(world + normal * view.shadow.x, 1.0);
    let ndc = p.xyz / p.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let inside = uv.x > 0.0 && uv.x < 1.0 && uv.y > 0.0 && uv.y < 1.0 && ndc.z > 0.0 && ndc.z < 1.0;
    return vec4<f32>(uv, ndc.z - view.shadow.y, select(0.0, 1.0, inside));
}

// Fraction of the light reaching `world` (1 lit, 0 shadowed): one
// hardware-filtered comparison tap (2x2 texels), for the thin tubes.
fn light_visibility(world: vec3<f32>, normal: vec3<f32>) -> f32 {
    let c = shadow_coord(world, normal);
    if (c.w == 0.0) {
        return 1.0;
    }
    let lit = textureSampleCompareLevel(shadow_map, shadow_sampler, c.xy, i32(view.light_dir.w), c.z);
    return 1.0 - view.shadow.z * (1.0 - lit);
}

// The same with four taps (a 3x3-texel tent), for the ground's soft shadows.
fn light_visibility_soft(world: vec3<f32>, normal: vec3<f32>) -> f32 {
    let c = shadow_coord(world, normal);
    if (c.w == 0.0) {
        return 1.0;
    }
    let layer = i32(view.light_dir.w);
    let texel = 1.0 / f32(textureDimensions(shadow_map).x);
    var lit = 0.0;
    lit += textureSampleCompareLevel(shadow_map, shadow_sampler, c.xy + vec2<f32>(-0.5, -0.5) * texel, layer, c.z);
    lit += textureSampleCompareLevel(shadow_map, shadow_sampler, c.xy + vec2<f32>(0.5, -0.5) * texel, layer, c.z);
    lit += textureSampleCompareLevel(shadow_map, shadow_sampler, c.xy + vec2<f32>(-0.5, 0.5) * texel, layer, c.z);
    lit += textureSampleCompareLevel(shadow_map, shadow_sampler, c.xy + vec2<f32>(0.5, 0.5) * texel, layer, c.z);
    return 1.0 - view.shadow.z * (1.0 - 0.25 * lit);
}

// Blinn-Phong with a hemisphere ambient (sky above, warm bounce below);
// `visible` is the light's visibility (shadow).
fn shade(albedo: vec3<f32>, normal: vec3<f32>, world: vec3<f32>, shininess: f32, specular: f32, visible: f32) -> vec3<f32> {
    let n = normalize(normal);
    let l = view.light_dir.xyz;
    let v = normalize(view.eye.xyz - world);
    let h = normalize(l + v);
    let diffuse = max(dot(n, l), 0.0) * visible;
    let hemisphere = 0.5 + 0.5 * n.z;
    let ambient = mix(vec3<f32>(0.16, 0.15, 0.14), vec3<f32>(0.36, 0.39, 0.44), hemisphere);
    let highlight = pow(max(dot(n, h), 0.0), shininess) * specular * visible;
    return albedo * (ambient + LIGHT_COLOUR * diffuse) + vec3<f32>(highlight);
}

const LIGHT_COLOUR: vec3<f32> = vec3<f32>(0.95, 0.92, 0.86);

// Blends toward the background with distance from the camera (depth cue).
fn fogged(colour: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let d = length(world - view.eye.xyz);
    let f = smoothstep(view.background.w, view.fog.x, d);
    return mix(colour, view.background.rgb, f);
}
