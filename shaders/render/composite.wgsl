// Lays the robot layer (drawn with MSAA onto transparent black and
// resolved: premultiplied colour, alpha = coverage) over the background
// layer (sky, ground, the pipe's far wall), with premultiplied "over"
// blending set on the pipeline. One triangle covers the screen. This file
// stands alone (no common.wgsl).

@group(0) @binding(0) var robot_layer: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) pixel: vec4<f32>) -> @location(0) vec4<f32> {
    let robot = textureLoad(robot_layer, vec2<i32>(pixel.xy), 0);
    // most of the image shows no robot: leave it untouched
    if (robot.a <= 0.0) {
        discard;
    }
    return robot;
}
