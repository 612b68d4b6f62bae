//! Runs a batch: frames of substeps on a backend, frame samples collected
//! per robot, summaries at the end.

use crate::builder::build_batch;
use crate::control::Control;
use crate::cpu;
use crate::error::Result;
use crate::metrics::{health_check, summarise, FrameSample, Summary};
use crate::model::Model;
use crate::scenario::Scenario;
use crate::state::State;

/// A batch simulation on the CPU reference.
pub struct Simulation {
    /// The batch.
    pub model: Model,
    /// Its state.
    pub state: State,
    /// Hoop targets (rewritten every substep).
    pub control: Control,
    /// Substep, s.
    pub h: f64,
    /// Substeps per frame.
    pub substeps_per_frame: u32,
    /// `samples[robot][frame]`.
    pub samples: Vec<Vec<FrameSample>>,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// `(robots,)` true once a robot failed its health check (it is
    /// reported failed; the others go on).
    pub failed: Vec<bool>,
}

impl Simulation {
    /// A simulation of `model` from rest with substep `h` and `substeps_per_frame`.
    pub fn new(model: Model, h: f64, substeps_per_frame: u32) -> Self {
        let state = State::at_rest(&model);
        let control = Control::slack(&model);
        let n = model.robots.len();
        Simulation {
            model,
            state,
            control,
            h,
            substeps_per_frame,
            samples: vec![Vec::new(); n],
            threads: 0,
            failed: vec![false; n],
        }
    }

    /// A simulation whose robots start with their local origins at
    /// `origins` (world m), e.g. the same robot at x = 0 and x = 50 m.
    pub fn with_origins(
        model: Model,
        h: f64,
        substeps_per_frame: u32,
        origins: &[[f64; 3]],
    ) -> Self {
        let mut sim = Self::new(model, h, substeps_per_frame);
        sim.state = State::at_rest_with_origins(&sim.model, origins);
        sim
    }

    /// A single-robot simulation of a scenario.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self> {
        let spec = scenario.robot_spec()?;
        Ok(Self::new(
            build_batch(&[spec]),
            scenario.solver.substep,
            scenario.substeps_per_frame(),
        ))
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.state.time(self.h)
    }

    /// Advances one frame.
    pub fn step_frame(&mut self) {
        let frame = cpu::step_frame(
            &self.model,
            &mut self.state,
            &mut self.control,
            self.substeps_per_frame,
            self.h,
            self.threads,
        );
        for (r, sample) in frame.into_iter().enumerate() {
            if health_check(&sample).is_some() {
                self.failed[r] = true;
            }
            self.samples[r].push(sample);
        }
    }

    /// Runs until `duration` (s) of simulated time have passed.
    pub fn run_for(&mut self, duration: f64) {
        let frames = (duration / (self.h * self.substeps_per_frame as f64)).round() as u64;
        for _ in 0..frames {
            self.step_frame();
        }
    }

    /// Summaries per robot.
    pub fn summaries(&self, warmup_cycles: u32) -> Vec<Summary> {
        self.model
            .robots
            .iter()
            .zip(&self.samples)
            .map(|(robot, samples)| summarise(robot, samples, warmup_cycles))
            .collect()
    }
}
