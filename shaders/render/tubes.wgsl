// Strand segments and hoop cables as tubes, crossings as spheres.
//
// Each `Tube` is the round tube of radius `styles[style].radius.x` around
// the segment between nodes `a` and `b`, with hemispherical ends (a == b: a
// sphere, the crossings). Node positions come straight from a storage
// buffer: with the GPU backend the simulation's own `nodes` buffer (vec4
// per node: robot-local position xyz, inverse mass w), with the CPU backend
// the renderer's copy of the host state in the same layout.
//
// Every tube of the batch is drawn by one indexed draw without instancing
// (see src/render/mesh.rs): draw index `i` is unit-mesh vertex
// `i & ((1 << UNIT_INDEX_SHIFT) - 1)` placed on tube `i >> UNIT_INDEX_SHIFT`,
// both pulled from storage buffers; the host defines `UNIT_INDEX_SHIFT`
// when it assembles this file. A unit vertex holds in xyz its offset in
// radii and in w a code: the node it hangs on (0: a, 1: b) plus 2 for a
// ribbon (strands, cables: two triangles around the axis turned toward the
// viewer, x the side, z the overhang along the axis) or 4 for a billboard
// (crossings: an octagon facing the viewer, x and y in the disc). Both are
// shaded with the normal of the round tube or sphere they stand for, and
// a ribbon's overhang is cut to the tube's round end.

// Mirrors `render::scene::TubeInstance`.
struct Tube {
    a: u32,
    b: u32,
    style: u32,
    // 0 strand, 1 hoop, 2 crossing (the host picks the mesh by it).
    kind: u32,
}

// Mirrors `render::scene::Style`.
struct Style {
    // Linear rgb; a: specular strength.
    colour: vec4<f32>,
    // x: radius, m.
    radius: vec4<f32>,
}

@group(1) @binding(0) var<storage, read> nodes: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read> tubes: array<Tube>;
@group(1) @binding(2) var<storage, read> styles: array<Style>;
@group(1) @binding(3) var<storage, read> unit: array<vec4<f32>>;

struct Placed {
    world: vec3<f32>,
    // The surface normal at the vertex, across the axis: the fragment
    // shader completes it with `facing` (see `surface_normal`).
    across: vec3<f32>,
    // Unit vector toward the viewer (or light) across the axis.
    facing: vec3<f32>,
    // Unit axis of a ribbon (zero for a billboard).
    axis: vec3<f32>,
    // x: position along a ribbon from node a, radii; y: the segment's
    // length, radii (both 0 for a billboard).
    cap: vec2<f32>,
    style: u32,
}

// An orthonormal basis (u, v) across the unit axis w with u x v = w (Duff
// et al. 2017, "Building an orthonormal basis, revisited": no branch, no
// singularity).
fn across(w: vec3<f32>) -> mat2x3<f32> {
    let s = select(-1.0, 1.0, w.z >= 0.0);
    let a = -1.0 / (s + w.z);
    let b = w.x * w.y * a;
    let u = vec3<f32>(1.0 + s * w.x * w.x * a, s * b, -s * w.x);
    let v = vec3<f32>(b, s + w.y * w.y * a, -w.y);
    return mat2x3<f32>(u, v);
}

// Places draw index `index`. `toward` is the viewer: for the camera a point
// (`is_point`), for the light a direction.
fn place(index: u32, toward: vec3<f32>, is_point: bool) -> Placed {
    let tube = tubes[index >> UNIT_INDEX_SHIFT];
    let vertex = unit[index & ((1u << UNIT_INDEX_SHIFT) - 1u)];
    let code = u32(vertex.w + 0.5);
    let pa = nodes[tube.a].xyz + view.robot_offset.xyz;
    let pb = nodes[tube.b].xyz + view.robot_offset.xyz;
    let centre = select(pa, pb, (code & 1u) == 1u);
    let radius = styles[tube.style].radius.x;
    var facing = toward;
    if (is_point) {
        facing = toward - centre;
    }
    facing = normalize(facing);
    var out: Placed;
    out.style = tube.style;
    if (code >= 4u) {
        // billboard: an octagon facing the viewer, shaded as a sphere
        let uv = across(facing);
        let offset = vertex.x * uv[0] + vertex.y * uv[1];
        // a radius toward the viewer (see the ribbon below)
        out.world = centre + radius * (offset + facing);
        out.across = offset;
        out.facing = facing;
        out.axis = vec3<f32>(0.0);
        out.cap = vec2<f32>(0.0);
        return out;
    }
    // ribbon: two triangles around the axis, turned toward the viewer
    let axis = pb - pa;
    let len = length(axis);
    var w = vec3<f32>(0.0, 0.0, 1.0);
    if (len > 1e-9) {
        w = axis / len;
    }
    var side = cross(w, facing);
    if (dot(side, side) < 1e-12) {
        // looking straight down the axis: any side will do
        side = across(w)[0];
    }
    side = normalize(side);
    // the direction toward the viewer across the axis: u x w
    let front = cross(side, w);
    // A radius toward the viewer along the line of sight through the node
    // (which moves nothing on screen, and is the same for both segments
    // meeting at a node, so joints stay closed): tubes, spheres and cables
    // meeting at a node overlap in the order of their radii.
    out.world = centre + radius * (vertex.x * side + vertex.z * w + facing);
    out.across = vertex.x * side;
    out.facing = front;
    out.axis = w;
    let len_r = len / radius;
    out.cap = vec2<f32>(vertex.z + select(0.0, len_r, (code & 1u) == 1u), len_r);
    return out;
}

// The normal of the round surface a ribbon or billboard stands for: the
// part across it, the part along the axis past a node (a ribbon's ends are
// the tube's hemispherical caps) and the part toward the viewer that makes
// it a unit vector. `past` is the signed distance past the nearer node in
// radii; the caller discards fragments outside the round ends.
fn surface_normal(across_part: vec3<f32>, axis: vec3<f32>, past: f32, facing: vec3<f32>) -> vec3<f32> {
    let a = dot(across_part, across_part) + past * past;
    return normalize(across_part + past * axis + sqrt(max(1.0 - a, 0.0)) * facing);
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) across: vec3<f32>,
    @location(2) facing: vec3<f32>,
    @location(3) axis: vec3<f32>,
    @location(4) cap: vec2<f32>,
    @location(5) @interpolate(flat) style: u32,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VertexOut {
    let p = place(index, view.eye.xyz, true);
    var out: VertexOut;
    out.clip = view.view_proj * vec4<f32>(p.world, 1.0);
    out.world = p.world;
    out.across = p.across;
    out.facing = p.facing;
    out.axis = p.axis;
    out.cap = p.cap;
    out.style = p.style;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let style = styles[in.style];
    // round ends: past a node, keep the half disc of the cap
    let past = min(in.cap.x, 0.0) + max(in.cap.x - in.cap.y, 0.0);
    if (dot(in.across, in.across) + past * past > 1.0) {
        discard;
    }
    let n = surface_normal(in.across, in.axis, past, normalize(in.facing));
    // The fragment lies on the flat ribbon in front of the axis; look the
    // shadow up beyond the tube's lit side (1.5 radii from the axis toward
    // the light) so a strand does not shadow itself.
    let to_eye = normalize(view.eye.xyz - in.world);
    let axis_point = in.world - style.radius.x * (in.across + to_eye);
    let lookup = axis_point + view.light_dir.xyz * (1.5 * style.radius.x);
    let visible = light_visibility(lookup, n);
    let lit = shade(style.colour.rgb, n, in.world, 40.0, style.colour.a, visible);
    return vec4<f32>(fogged(lit, in.world), 1.0);
}

// The shadow pass: depth only, from the light.
@vertex
fn vs_shadow(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let p = place(index, view.light_dir.xyz, false);
    return view.light_view_proj * vec4<f32>(p.world, 1.0);
}
