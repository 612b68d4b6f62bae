//! CPU reference of the solver: XPBD with small steps (docs/physics.md, "Solver"),
//! one function per stage in its own file, named as the GPU shaders are:
//! `predict`, `stretch`, `bend`, `springs`, `hoops`, `volume`, `contact`,
//! `pipe`, `finalize`.
//!
//! The stages work on the substep's displacement `dx` with the positions at
//! the substep's start held fixed (see [`crate::state`] for why), so a node
//! is at `p + dx` and differences are formed as `(p_a - p_b) + (dx_a - dx_b)`.
//!
//! Per frame of `substeps` substeps of length `h`, each substep runs, for
//! every robot: control (hoop targets at the substep's end time), then the
//! stages of the stage table ([`crate::stages`]) in order: predict, the
//! constraint sets in their fixed colour order (stretch, bend, springs,
//! hoops, volume chambers), ground contact, ground drag, pipe contact,
//! finalize. Within a colour no two constraints share a
//! node, so this serial loop computes what the GPU computes in parallel, up
//! to float rounding. Robots are independent and are stepped on all cores,
//! each worker taking the next robot not yet stepped.
//! At the end of a frame each robot is re-centred on its local origin
//! ([`crate::state`]) and its frame metrics are reduced
//! ([`crate::metrics::FrameSample`]).

pub mod bend;
pub mod contact;
pub mod distance;
pub mod drag;
pub mod finalize;
pub mod hoops;
pub mod lanes;
pub mod pipe;
pub mod predict;
pub mod repass;
pub mod springs;
pub mod stretch;
pub mod volume;

use crate::control::{robot_hoop_targets, Control};
use crate::layout::HoopFrame;
use crate::metrics::{reduce, FrameSample, RouteSample};
use crate::model::{Model, RobotInfo};
use crate::stages::{StageContext, SUBSTEP_STAGES};
use crate::state::{State, RECENTRE_QUANTUM};
use glam::Vec3;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Node `a` minus node `b` during a substep:
/// `(p_a - p_b) + (dx_a - dx_b)`, differences first, so the small
/// displacements keep their precision.
#[inline]
pub fn relative(position: &[[f32; 3]], displacement: &[[f32; 3]], a: usize, b: usize) -> Vec3 {
    (Vec3::from_array(position[a]) - Vec3::from_array(position[b]))
        + (Vec3::from_array(displacement[a]) - Vec3::from_array(displacement[b]))
}

/// Mutable slices of one robot's state (its nodes and its hoops).
pub struct RobotView<'a> {
    /// Robot-local node positions at the start of the substep.
    pub position: &'a mut [[f32; 3]],
    /// Displacement of the substep (what the stages correct).
    pub displacement: &'a mut [[f32; 3]],
    /// Rounding residual of the positions.
    pub position_residual: &'a mut [[f32; 3]],
    /// Velocities.
    pub velocity: &'a mut [[f32; 3]],
    /// Cable tension of the last substep per hoop, N.
    pub hoop_tension: &'a mut [f32],
    /// Path shortening of the last substep per hoop, m.
    pub hoop_shortening: &'a mut [f32],
    /// Target path length per hoop, m.
    pub hoop_target: &'a mut [f32],
    /// Activation per hoop.
    pub hoop_activation: &'a mut [f32],
    /// Target path length of the previous substep per hoop, m.
    pub hoop_prev_target: &'a mut [f32],
    /// The actuators' commands of the control period.
    pub hoop_command: &'a [crate::controller::HoopCommand],
    /// Normal contact force per node, N, summed over the frame's substeps.
    pub contact_force: &'a mut [[f32; 3]],
    /// World origin of the robot.
    pub origin: &'a mut [f64; 3],
    /// World position of the robot's build frame (its origin at rest).
    pub frame_origin: &'a [f64; 3],
    /// Largest normal force of a pipe route's wall on a node this frame, N.
    pub wall_peak_force: &'a mut f32,
}

/// Splits the batch state into one view per robot.
pub fn robot_views<'a>(
    model: &Model,
    state: &'a mut State,
    control: &'a mut Control,
) -> Vec<RobotView<'a>> {
    let mut views = Vec::with_capacity(model.robots.len());
    let mut position = state.position.as_mut_slice();
    let mut displacement = state.displacement.as_mut_slice();
    let mut residual = state.position_residual.as_mut_slice();
    let mut velocity = state.velocity.as_mut_slice();
    let mut tension = state.hoop_tension.as_mut_slice();
    let mut shortening = state.hoop_shortening.as_mut_slice();
    let mut target = control.hoop_target.as_mut_slice();
    let mut activation = state.hoop_activation.as_mut_slice();
    let mut prev_target = state.hoop_prev_target.as_mut_slice();
    let mut command = state.hoop_command.as_slice();
    let mut contact_force = state.contact_force.as_mut_slice();
    let mut origins = state.origin.iter_mut();
    let mut frame_origins = state.frame_origin.iter();
    let mut wall_forces = state.wall_peak_force.iter_mut();
    for robot in &model.robots {
        let n = robot.node_count as usize;
        let k = (robot.hoops.end - robot.hoops.start) as usize;
        let (p, rest) = std::mem::take(&mut position).split_at_mut(n);
        position = rest;
        let (d, rest) = std::mem::take(&mut displacement).split_at_mut(n);
        displacement = rest;
        let (r, rest) = std::mem::take(&mut residual).split_at_mut(n);
        residual = rest;
        let (v, rest) = std::mem::take(&mut velocity).split_at_mut(n);
        velocity = rest;
        let (t, rest) = std::mem::take(&mut tension).split_at_mut(k);
        tension = rest;
        let (s, rest) = std::mem::take(&mut shortening).split_at_mut(k);
        shortening = rest;
        let (g, rest) = std::mem::take(&mut target).split_at_mut(k);
        target = rest;
        let (a, rest) = std::mem::take(&mut activation).split_at_mut(k);
        activation = rest;
        let (pt, rest) = std::mem::take(&mut prev_target).split_at_mut(k);
        prev_target = rest;
        let (c, rest) = command.split_at(k);
        command = rest;
        let (f, rest) = std::mem::take(&mut contact_force).split_at_mut(n);
        contact_force = rest;
        views.push(RobotView {
            position: p,
            displacement: d,
            position_residual: r,
            velocity: v,
            hoop_tension: t,
            hoop_shortening: s,
            hoop_target: g,
            hoop_activation: a,
            hoop_prev_target: pt,
            hoop_command: c,
            contact_force: f,
            origin: origins.next().expect("one origin per robot"),
            frame_origin: frame_origins.next().expect("one frame origin per robot"),
            wall_peak_force: wall_forces.next().expect("one wall force per robot"),
        });
    }
    views
}

/// Control of one substep: the previous targets kept, then the actuators'
/// targets (and lagging activations) at the substep's end time `t_end`
/// (s), `h` (s) after the last ones. Runs before the stage table's stages;
/// on the GPU the hoops stage does it for its own hoops.
pub fn control(model: &Model, robot: &RobotInfo, view: &mut RobotView, t_end: f64, h: f32) {
    view.hoop_prev_target.copy_from_slice(view.hoop_target);
    robot_hoop_targets(
        model,
        robot,
        t_end,
        h as f64,
        view.hoop_command,
        view.hoop_target,
        view.hoop_activation,
    );
}

/// One substep of one robot: control (the hoop targets at the substep's
/// end time `t_end`), then every stage of the stage table
/// ([`crate::stages::SUBSTEP_STAGES`]) in order; returns the number of
/// nodes in contact with the ground or the pipe wall.
pub fn substep(model: &Model, robot: &RobotInfo, view: &mut RobotView, t_end: f64, h: f32) -> u32 {
    control(model, robot, view, t_end, h);
    let ctx = StageContext {
        model,
        robot,
        inv_mass: &model.inv_mass[robot.nodes()],
        h,
    };
    SUBSTEP_STAGES
        .iter()
        .map(|stage| (stage.cpu)(&ctx, view))
        .sum()
}

/// Moves the robot's origin by whole quanta toward its centre (exact in
/// f32); along x only for a robot in a pipe (whose axis is fixed in y).
/// Returns the shift in quanta ([`reduce::recentre_quanta`]).
pub fn recentre(robot: &RobotInfo, view: &mut RobotView) -> [i32; 2] {
    let quanta = reduce::recentre_quanta(view.position, robot.params.pipe.is_some());
    // (the residuals are untouched: they are not part of the shift)
    reduce::apply_shift(view.position, quanta);
    for axis in 0..2 {
        view.origin[axis] += quanta[axis] as f64 * RECENTRE_QUANTUM;
    }
    quanta
}

/// The end of a frame: re-centres the robot and reduces its state, its
/// hoops' frame reports and its `contacts` (node-substeps in contact) into
/// the frame's sample; `step` is the substep counter at the frame's end.
#[allow(clippy::too_many_arguments)]
pub fn end_frame(
    model: &Model,
    robot: &RobotInfo,
    view: &mut RobotView,
    hoop_frames: &[HoopFrame],
    step: u64,
    contacts: u32,
    substeps: u32,
    h: f64,
) -> FrameSample {
    let quanta = recentre(robot, view);
    let inv_mass = &model.inv_mass[robot.nodes()];
    let nodes = reduce::RobotNodes {
        position: view.position,
        position_residual: view.position_residual,
        velocity: view.velocity,
        inv_mass,
    };
    let report = reduce::robot_frame(model, robot, nodes, quanta, step, contacts);
    let mut sample = FrameSample::from_report(
        robot,
        *view.origin,
        reduce::free_mass(inv_mass),
        &report,
        hoop_frames,
        substeps,
        h,
    );
    if let Some(route) = &robot.params.route {
        sample.route = Some(route_progress(route, view, inv_mass, &sample));
    }
    sample
}

/// Where a robot is along its pipe route at the end of a frame: the
/// arclength of its hindmost and foremost free node and of its centre of
/// mass, and the frame's peak wall force.
pub fn route_progress(
    route: &crate::route::Route,
    view: &RobotView,
    inv_mass: &[f32],
    sample: &FrameSample,
) -> RouteSample {
    let frame = glam::DVec3::from_array(*view.frame_origin);
    let shift = glam::DVec3::from_array(*view.origin) - frame;
    let (mut tail, mut head) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, (p, r)) in view
        .position
        .iter()
        .zip(view.position_residual.iter())
        .enumerate()
    {
        if inv_mass[i] == 0.0 {
            continue;
        }
        let q = shift
            + glam::DVec3::from_array(p.map(f64::from))
            + glam::DVec3::from_array(r.map(f64::from));
        let s = route.nearest(q).s;
        tail = tail.min(s);
        head = head.max(s);
    }
    let com = route.nearest(glam::DVec3::from_array(sample.com) - frame).s;
    RouteSample {
        tail_s: tail,
        com_s: com,
        head_s: head,
        peak_wall_force: *view.wall_peak_force,
        // from the frame's sensor report (crate::sim: the Simulation fills it in)
        peak_ring_wall_force: f32::NAN,
    }
}

/// Steps one robot by a frame of `substeps` substeps, starting at substep
/// counter `step0`, and returns its frame sample.
pub fn step_robot_frame(
    model: &Model,
    robot: &RobotInfo,
    view: &mut RobotView,
    step0: u64,
    substeps: u32,
    h: f64,
) -> FrameSample {
    let hf = h as f32;
    *view.wall_peak_force = 0.0;
    let mut hoop_frames = vec![HoopFrame::default(); view.hoop_tension.len()];
    let mut contacts = 0u32;
    view.contact_force.fill([0.0; 3]);
    // the bend constraints and strand chains packed once for the frame
    let _lanes = bend::FrameLanes::hold(model, robot);
    let _chains = stretch::FrameChains::hold(model, robot);
    let _springs = springs::FrameSprings::hold(model, robot);
    for s in 0..substeps {
        let t_end = (step0 + s as u64 + 1) as f64 * h;
        contacts += substep(model, robot, view, t_end, hf);
        for (frame, (&t, &l)) in hoop_frames
            .iter_mut()
            .zip(view.hoop_tension.iter().zip(view.hoop_shortening.iter()))
        {
            reduce::accumulate_hoop(frame, t, l);
        }
    }
    end_frame(
        model,
        robot,
        view,
        &hoop_frames,
        step0 + substeps as u64,
        contacts,
        substeps,
        h,
    )
}

/// Steps the whole batch by one frame on `threads` threads (0 = all cores);
/// returns one frame sample per robot.
pub fn step_frame(
    model: &Model,
    state: &mut State,
    control: &mut Control,
    substeps: u32,
    h: f64,
    threads: usize,
) -> Vec<FrameSample> {
    let step0 = state.step;
    let mut views = robot_views(model, state, control);
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    }
    .min(views.len())
    .max(1);
    let samples = if threads == 1 {
        model
            .robots
            .iter()
            .zip(views.iter_mut())
            .map(|(robot, view)| step_robot_frame(model, robot, view, step0, substeps, h))
            .collect()
    } else {
        // Each worker takes the next robot not yet taken, so a worker that
        // the system holds up leaves its share to the others instead of
        // the whole frame waiting on a fixed half of the batch.
        let slots: Vec<Mutex<&mut RobotView>> = views.iter_mut().map(Mutex::new).collect();
        let next = AtomicUsize::new(0);
        let mut results: Vec<(usize, FrameSample)> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|_| {
                    scope.spawn(|| {
                        let mut done = Vec::new();
                        loop {
                            let i = next.fetch_add(1, Ordering::Relaxed);
                            let Some(slot) = slots.get(i) else {
                                break;
                            };
                            let mut view = slot.lock().expect("robot view lock");
                            let robot = &model.robots[i];
                            done.push((
                                i,
                                step_robot_frame(model, robot, &mut view, step0, substeps, h),
                            ));
                        }
                        done
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("robot thread panicked"))
                .collect()
        });
        results.sort_by_key(|(i, _)| *i);
        results.into_iter().map(|(_, s)| s).collect()
    };
    state.step += substeps as u64;
    samples
}
