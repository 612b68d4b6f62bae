//! The end-of-frame reductions of one robot, in the order the GPU's
//! workgroup computes them (shaders/metrics.wgsl), so that the CPU reference
//! and the GPU report the same bits.
//!
//! The frame kernel gives each of its [`LANES`] threads the nodes `lane,
//! lane + LANES, ...`; each thread sums its nodes in f32, and the lanes are
//! then added in a fixed tree (stride 32, 16, ..., 1). A plain f64 sum over
//! the nodes is more accurate, but differs from the device in the last bits
//! (1e-8 m in the centre of mass), and a reference that differs in the last
//! bits cannot show that the kernels are right. Both backends therefore
//! reduce here, or in the kernel that mirrors this file, into one
//! [`RobotFrame`] and [`HoopFrame`]s, and [`super::FrameSample::from_report`]
//! turns those into a sample the same way for both.
//!
//! Functions take slices of the robot's own nodes (index 0 = its first
//! node), so the module depends on no solver type.

use crate::layout::{HoopFrame, RobotFrame};
use crate::model::{Model, RobotInfo};
use glam::{Vec2, Vec3};

/// Threads per workgroup of the frame kernel (`WORKGROUP_SIZE`).
pub const LANES: usize = crate::layout::WORKGROUP_SIZE as usize;

/// Sum of `item(i)` for `i < n`, lane by lane then in the kernel's tree.
pub fn lane_tree_sum<T>(n: usize, mut item: impl FnMut(usize) -> T) -> T
where
    T: Copy + Default + std::ops::Add<Output = T>,
{
    let mut slots = [T::default(); LANES];
    for i in 0..n {
        let lane = i % LANES;
        slots[lane] = slots[lane] + item(i);
    }
    let mut stride = LANES / 2;
    while stride > 0 {
        for lane in 0..stride {
            slots[lane] = slots[lane] + slots[lane + stride];
        }
        stride /= 2;
    }
    slots[0]
}

/// `round` as Rust's `f32::round` and the kernel's `round_half_away`:
/// half away from zero, as `sign(x) floor(|x| + 1/2)`.
#[inline]
fn round_half_away(x: f32) -> f32 {
    let r = (x.abs() + 0.5).floor();
    if x < 0.0 {
        -r
    } else if x > 0.0 {
        r
    } else {
        0.0
    }
}

/// The re-centring shift of a robot, in quanta of
/// [`crate::state::RECENTRE_QUANTUM`] along x and y: where the mean node
/// position (f32, lane tree) is farther than
/// [`crate::state::RECENTRE_DISTANCE`] from the origin, the nearest whole
/// number of quanta; y stays 0 for a robot in a pipe (its axis is fixed).
pub fn recentre_quanta(position: &[[f32; 3]], in_pipe: bool) -> [i32; 2] {
    let n = position.len();
    let sum = lane_tree_sum(n, |i| Vec2::new(position[i][0], position[i][1]));
    let mean = sum / n.max(1) as f32;
    let quantum = crate::state::RECENTRE_QUANTUM as f32;
    let distance = crate::state::RECENTRE_DISTANCE as f32;
    let mut quanta = [0i32; 2];
    if mean.x.abs() > distance {
        quanta[0] = round_half_away(mean.x / quantum) as i32;
    }
    if mean.y.abs() > distance && !in_pipe {
        quanta[1] = round_half_away(mean.y / quantum) as i32;
    }
    quanta
}

/// Moves every position by `-quanta * RECENTRE_QUANTUM` (exact in f32).
pub fn apply_shift(position: &mut [[f32; 3]], quanta: [i32; 2]) {
    if quanta == [0, 0] {
        return;
    }
    let quantum = crate::state::RECENTRE_QUANTUM as f32;
    let s = [quanta[0] as f32 * quantum, quanta[1] as f32 * quantum];
    for p in position.iter_mut() {
        p[0] -= s[0];
        p[1] -= s[1];
    }
}

/// Mass of a robot's free nodes, kg (f64 sum of `1 / w` over `w > 0`).
pub fn free_mass(inv_mass: &[f32]) -> f64 {
    inv_mass
        .iter()
        .filter(|&&w| w > 0.0)
        .map(|&w| 1.0 / w as f64)
        .sum()
}

/// Whether an f32 is neither NaN nor infinite (the kernel tests the bits).
#[inline]
fn finite(x: f32) -> bool {
    (x.to_bits() & 0x7fff_ffff) < 0x7f80_0000
}

/// The nodes of one robot at the end of a frame (slices of its own nodes).
#[derive(Debug, Clone, Copy)]
pub struct RobotNodes<'a> {
    /// Robot-local positions, m.
    pub position: &'a [[f32; 3]],
    /// Rounding residuals of the positions, m.
    pub position_residual: &'a [[f32; 3]],
    /// Velocities, m/s.
    pub velocity: &'a [[f32; 3]],
    /// Inverse masses, 1/kg (0 = fixed).
    pub inv_mass: &'a [f32],
}

/// The frame report of one robot after re-centring: mass moments, tracked
/// node, largest strand strain, finiteness, contacts, as the kernel's
/// `end_frame` writes it. `shift` is the frame's re-centring in quanta,
/// `step` the substep counter at the frame's end, `contact_sum` the
/// node-substeps in contact during the frame.
pub fn robot_frame(
    model: &Model,
    robot: &RobotInfo,
    nodes: RobotNodes,
    shift: [i32; 2],
    step: u64,
    contact_sum: u32,
) -> RobotFrame {
    let n = nodes.position.len();
    let mut finite_nodes = true;
    let [moment, residual_moment] = {
        let mut slots = [[Vec3::ZERO; 2]; LANES];
        for i in 0..n {
            let x = Vec3::from_array(nodes.position[i]);
            let v = nodes.velocity[i];
            finite_nodes &= x.to_array().iter().chain(v.iter()).all(|&c| finite(c));
            let w = nodes.inv_mass[i];
            if w > 0.0 {
                let m = 1.0 / w;
                let lane = i % LANES;
                slots[lane][0] += x * m;
                slots[lane][1] += Vec3::from_array(nodes.position_residual[i]) * m;
            }
        }
        let mut stride = LANES / 2;
        while stride > 0 {
            for lane in 0..stride {
                for k in 0..2 {
                    slots[lane][k] += slots[lane + stride][k];
                }
            }
            stride /= 2;
        }
        slots[0]
    };
    let base = robot.robot_node_start;
    let mut max_strain = 0.0f32;
    for colour in &robot.stretch_colours {
        for c in &model.stretch[colour.start as usize..colour.end as usize] {
            let a = Vec3::from_array(nodes.position[(c.a - base) as usize]);
            let b = Vec3::from_array(nodes.position[(c.b - base) as usize]);
            let strain = ((a - b).length() - c.rest_length).abs() / c.rest_length;
            if finite(strain) {
                max_strain = max_strain.max(strain);
            } else {
                finite_nodes = false;
            }
        }
    }
    let t = (robot.tracked_node - base) as usize;
    let v4 = |v: [f32; 3]| [v[0], v[1], v[2], 0.0];
    RobotFrame {
        mass_moment: v4(moment.to_array()),
        residual_moment: v4(residual_moment.to_array()),
        tracked_position: v4(nodes.position[t]),
        tracked_residual: v4(nodes.position_residual[t]),
        tracked_velocity: v4(nodes.velocity[t]),
        shift,
        step: [step as u32, (step >> 32) as u32],
        max_strand_strain: max_strain,
        finite: finite_nodes as u32,
        contact_sum,
        ..RobotFrame::default()
    }
}

/// A hoop's frame accumulators at the start of a frame (peak, tension sum,
/// work and its compensation cleared), as the kernel's `hoops_begin_frame`.
pub fn begin_hoop_frame(frame: &mut HoopFrame) {
    frame.peak_tension = 0.0;
    frame.tension_sum = 0.0;
    frame.work = 0.0;
    frame.work_compensation = 0.0;
}

/// Adds one substep's cable tension (N) and path shortening (m) to a
/// hoop's frame report: the peak by magnitude, the sum of tensions (for the
/// frame mean) and the positive work in f32 with Kahan compensation, as the
/// hoops kernel does.
pub fn accumulate_hoop(frame: &mut HoopFrame, tension: f32, shortening: f32) {
    frame.tension = tension;
    frame.shortening = shortening;
    frame.peak_tension = super::peak_by_magnitude(frame.peak_tension, tension);
    if finite(tension) {
        frame.tension_sum += tension;
    }
    let work = (tension * shortening).max(0.0);
    if finite(work) {
        let y = work - frame.work_compensation;
        let sum = frame.work + y;
        frame.work_compensation = (sum - frame.work) - y;
        frame.work = sum;
    }
}
