//! What one frame draws: where the node positions come from, the robots'
//! origins and hoop states and commands, the tiles (robot, viewport,
//! camera), the straight pipe and where the pipe routes lie.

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
    /// `(total_hoops,)` state of each hoop (an actuator: a whole hoop, or a
    /// sector of one).
    pub hoops: &'a [HoopState],
    /// `(total_hoops,)` how far each actuator's command reaches, 0..1
    /// ([`super::hoop_drives`]): its colour is its state's, paled toward
    /// slack grey by `1 - drive` (empty: every drive 1, the colours of the
    /// state alone).
    pub hoop_drive: &'a [f32],
    /// The tiles to draw (at least one).
    pub tiles: &'a [TileView],
    /// A pipe, if any.
    pub pipe: Option<Pipe>,
    /// `(robots,)` where each robot's build frame lies in the world, m
    /// (`State::frame_origin`): a robot in a pipe route has its route's
    /// wall drawn there ([`super::tube`]). Empty: no route is drawn.
    pub routes: &'a [[f64; 3]],
}
