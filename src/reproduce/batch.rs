//! Runs a list of scenarios as batches: scenarios with the same substep and
//! frame interval share one [`Simulation`](crate::sim::Simulation) (robots
//! stepped on all cores, or in one GPU dispatch); different groups run side
//! by side on the CPU.

use super::{Options, Result};
use crate::builder::build_batch;
use crate::metrics::trajectory::{self, PointFit};
use crate::metrics::{summarise, FrameSample, Summary};
use crate::model::RobotInfo;
use crate::scenario::Scenario;
use crate::sim::Device;

/// What one robot of a batch did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Steady-state figures (warm-up cycles of its own scenario skipped).
    pub summary: Summary,
    /// Its frame samples from t = 0.
    pub samples: Vec<FrameSample>,
    /// Its entry of the model (cell geometry, wave, rings).
    pub robot: RobotInfo,
    /// Rest axial position of the tracked node, m from the tail (the `z`
    /// of its wave phase).
    pub tracked_z: f64,
}

impl Outcome {
    /// Start and end of the steady cycles (after the warm-up), s.
    pub fn steady_window(&self) -> (f64, f64) {
        let period = self.summary.cycle_time_s;
        let t0 = self.summary.warmup_cycles as f64 * period;
        (t0, t0 + self.summary.steady_cycles as f64 * period)
    }

    /// The tracked point's forward and backward travel per steady cycle
    /// along the crawl direction, m ([`trajectory::point_travel`]).
    pub fn point_travel(&self) -> (f64, f64) {
        let (t0, t1) = self.steady_window();
        trajectory::point_travel(
            &self.samples,
            t0,
            t1,
            self.summary.steady_cycles,
            self.robot.params.wave.direction.sign(),
        )
    }

    /// Eq. (12) fitted to the tracked point over the steady cycles
    /// ([`trajectory::point_fit`]).
    pub fn point_fit(&self) -> Result<PointFit> {
        let (t0, t1) = self.steady_window();
        Ok(trajectory::point_fit(
            &self.robot,
            self.tracked_z,
            &self.samples,
            t0,
            t1,
        )?)
    }
}

/// The simulated time that holds `cycles` whole cycles of the slowest
/// scenario, with two frames to spare so the last cycle is complete.
pub fn duration_for(scenarios: &[Scenario], cycles: u32) -> Result<f64> {
    let mut longest: f64 = 0.0;
    let mut frame: f64 = 0.0;
    for s in scenarios {
        longest = longest.max(s.wave(s.body_length())?.period());
        frame = frame.max(s.solver.frame_dt);
    }
    Ok(cycles as f64 * longest + 2.0 * frame)
}

/// Runs every scenario for `duration` s on `backend`; the outcomes
/// come back in order, and the name of the device that stepped them.
pub fn run(
    scenarios: &[Scenario],
    duration: f64,
    backend: &Device,
    options: &Options,
) -> Result<(Vec<Outcome>, String)> {
    // group by (substep, frame interval)
    let mut groups: Vec<((u64, u64), Vec<usize>)> = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        let key = (s.substep().to_bits(), s.solver.frame_dt.to_bits());
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    let run_group = |members: &[usize]| -> Result<(Vec<Outcome>, String)> {
        let group: Vec<&Scenario> = members.iter().map(|&i| &scenarios[i]).collect();
        let specs = group
            .iter()
            .map(|s| s.robot_spec())
            .collect::<crate::Result<Vec<_>>>()?;
        let first = group[0];
        let model = build_batch(&specs);
        let mut sim = backend.simulation(model, first.substep(), first.substeps_per_frame())?;
        sim.threads = options.threads;
        // (progress::run_for steps the same frames, counting robot-seconds)
        crate::progress::run_for(&mut sim, duration, |_| ())?;
        let device = format!("{} ({})", sim.backend_name(), sim.device());
        let outcomes = group
            .iter()
            .enumerate()
            .map(|(r, s)| {
                let robot = sim.model.robots[r].clone();
                let nodes = robot.nodes();
                let min_x = sim.model.rest_position[nodes]
                    .iter()
                    .map(|p| p[0] as f64)
                    .fold(f64::INFINITY, f64::min);
                let tracked_z =
                    sim.model.rest_position[robot.tracked_node as usize][0] as f64 - min_x;
                let samples = std::mem::take(&mut sim.samples[r]);
                Outcome {
                    summary: summarise(&robot, &samples, s.solver.warmup_cycles),
                    samples,
                    robot,
                    tracked_z,
                }
            })
            .collect();
        Ok((outcomes, device))
    };
    let results: Vec<Result<(Vec<Outcome>, String)>> = if backend.backend_name() == "cpu" {
        // CPU groups side by side (each steps its robots on all cores)
        std::thread::scope(|scope| {
            let handles: Vec<_> = groups
                .iter()
                .map(|(_, members)| scope.spawn(|| run_group(members)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a batch thread panicked"))
                .collect()
        })
    } else {
        groups
            .iter()
            .map(|(_, members)| run_group(members))
            .collect()
    };
    let mut slots: Vec<Option<Outcome>> = vec![None; scenarios.len()];
    let mut device = String::new();
    for ((_, members), result) in groups.iter().zip(results) {
        let (outcomes, dev) = result?;
        device = dev;
        for (&i, o) in members.iter().zip(outcomes) {
            slots[i] = Some(o);
        }
    }
    Ok((
        slots
            .into_iter()
            .map(|o| o.expect("every scenario ran"))
            .collect(),
        device,
    ))
}
