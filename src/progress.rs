//! Progress of long simulations, for the command line's progress bars.
//!
//! The `braidworm` binary switches progress on ([`enable`]) only when its
//! standard error is a terminal, so that pipes and CI logs stay quiet.
//! While it is on, [`run_for`] steps a simulation in chunks (the same frames
//! as [`Simulation::try_run_for`], so the same results) and reports after
//! each; every chunk also adds its robot-seconds to a process-wide count
//! ([`simulated_robot_seconds`]) that a bar can show without a handle on
//! the simulation (the batches of `braidworm reproduce`). While it is off,
//! [`run_for`] is one call of [`Simulation::try_step_frames`].

use crate::gpu::GpuError;
use crate::sim::Simulation;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Whether progress is reported.
static ENABLED: AtomicBool = AtomicBool::new(false);

/// Simulated robot-microseconds of every [`run_for`] while enabled.
static SIMULATED_US: AtomicU64 = AtomicU64::new(0);

/// Chunks of a [`run_for`] with progress (at most).
const CHUNKS: u64 = 200;

/// Switches progress reporting on or off (the binary: on when stderr is a
/// terminal).
pub fn enable(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// Whether progress is reported.
pub fn enabled() -> bool {
    ENABLED.load(Ordering::Relaxed)
}

/// Robot-seconds simulated by [`run_for`] in this process while progress
/// was on (a robot of a batch of 8 stepped for 1 s counts 8).
pub fn simulated_robot_seconds() -> f64 {
    SIMULATED_US.load(Ordering::Relaxed) as f64 * 1e-6
}

/// The frames [`Simulation::try_run_for`] steps for `duration` s.
pub fn frames_for(sim: &Simulation, duration: f64) -> u64 {
    (duration / (sim.h * sim.substeps_per_frame as f64)).round() as u64
}

/// Runs `sim` for `duration` s of simulated time, exactly as
/// [`Simulation::try_run_for`]; with progress on, in up to 200 chunks,
/// calling `report(sim)` after each.
pub fn run_for(
    sim: &mut Simulation,
    duration: f64,
    mut report: impl FnMut(&Simulation),
) -> Result<(), GpuError> {
    let frames = frames_for(sim, duration);
    if !enabled() {
        return sim.try_step_frames(frames);
    }
    let chunk = frames.div_ceil(CHUNKS).max(1);
    let frame_robot_us =
        sim.h * sim.substeps_per_frame as f64 * sim.model.robots.len() as f64 * 1e6;
    let mut done = 0;
    while done < frames {
        let step = chunk.min(frames - done);
        sim.try_step_frames(step)?;
        done += step;
        SIMULATED_US.fetch_add(
            (step as f64 * frame_robot_us).round() as u64,
            Ordering::Relaxed,
        );
        report(sim);
    }
    Ok(())
}
