//! What one frame draws: where the node positions come from, the robots'
//! origins and hoop states, the tiles (robot, viewport, camera) and the pipe.

use super::camera::{Camera, Viewport};
use super::scene::HoopState;
use glam::DVec3;

/// Where the vertex shaders read node positions from.
#[derive(Debug, Clone, Copy)]
pub enum NodeSource<'a> {
    /// Robot-local positions on the host (`State::position`, m), uploaded
    /// into the renderer's own storage buffer (the CPU backend).
    Host(&'a [[f32; 3]]),
    /// A device buffer holding a vec4 per node, robot-local position xyz
    /// first (the GPU batch's `nodes` buffer, [`crate::gpu::GpuBatch::node_buffer`]),
    /// bound as it is: no copy of the mesh.
    Device(&'a wgpu::Buffer),
}

/// A straight pipe drawn cut-away (the inside of its far wall, and its
/// near wall as faint glass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pipe {
    /// A point on the axis (world, m).
    pub point: DVec3,
    /// Direction of the axis (normalised when drawn).
    pub axis: DVec3,
    /// Inner radius, m.
    pub radius: f64,
    /// Length, m (centred on `point`).
    pub length: f64,
}

/// One robot seen by one camera in one rectangle of the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TileView {
    /// Index of the robot in the batch.
    pub robot: usize,
    /// Where in the image.
    pub viewport: Viewport,
    /// The camera.
    pub camera: Camera,
}

/// Everything that changes from frame to frame.
#[derive(Debug, Clone, Copy)]
pub struct FrameInput<'a> {
    /// Node positions.
    pub nodes: NodeSource<'a>,
    /// `(robots,)` world origin of each robot, m (`State::origin`).
    pub origins: &'a [[f64; 3]],
    /// `(total_hoops,)` state of each hoop.
    pub hoops: &'a [HoopState],
    /// The tiles to draw (at least one).
    pub tiles: &'a [TileView],
    /// A pipe, if any.
    pub pipe: Option<Pipe>,
}
