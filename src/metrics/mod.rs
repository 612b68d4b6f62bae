//! Per-frame samples and per-variant figures (docs/physics.md, "Metrics").
//!
//! - steady speed: centre-of-mass displacement along +x over whole cycles
//!   after `warmup_cycles`, divided by their duration (m/s, m/min, body
//!   lengths per cycle); stride per cycle = speed x cycle time;
//! - ideal speed: the analytic model with `Q = 0`, `V_wave <eps>` (eqs. 10–11),
//!   `<eps>` the cycle mean of eq. (8) under the robot's own waveform, `d`,
//!   `alpha` and `c_max`; slip ratio `1 - v / v_ideal`;
//! - fitted `Q` (eq. 12): the constant strain loss that gives the measured
//!   mean speed, `Q = <eps> - v / V_wave`;
//! - cost of transport `W / (m g distance)`, `W` the positive work of the
//!   cables (tension x path shortening, summed over substeps);
//! - peak cable tension, mean ground-contact fraction, health (finite state,
//!   largest strand strain).

pub mod steering;
pub mod trajectory;
use crate::analytic::{FourBar, Kinematics};
use crate::layout::{HoopFrame, RobotFrame};
use crate::model::RobotInfo;
use serde::Serialize;

pub mod convergence;
pub mod reduce;
pub mod route;
pub mod timeseries;

/// Strand strain past which a robot is flagged as overstretched.
pub const OVERSTRETCH_LIMIT: f32 = 0.05;

/// What one robot did during one frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameSample {
    /// Time at the end of the frame, s.
    pub time: f64,
    /// World centre of mass at the end of the frame, m.
    pub com: [f64; 3],
    /// World position of the tracked node, m.
    pub tracked_position: [f64; 3],
    /// Velocity of the tracked node, m/s.
    pub tracked_velocity: [f64; 3],
    /// Peak cable tension per hoop during the frame, N: the largest
    /// magnitude, signed (negative: a push-mode hoop's compressive push).
    pub hoop_peak_tension: Vec<f32>,
    /// Mean cable tension per hoop over the frame's substeps, N (signed as
    /// the peak): the tension filtered over one frame (`solver.frame_dt`),
    /// which converges as the substep shrinks where the one-substep peak
    /// does not (docs/physics.md, "Cable tension").
    pub hoop_mean_tension: Vec<f32>,
    /// Positive cable work during the frame, J.
    pub actuator_work: f64,
    /// Mean fraction of nodes in ground contact over the frame's substeps.
    pub contact_fraction: f64,
    /// Largest strand strain `|l - l0| / l0` at the end of the frame.
    pub max_strand_strain: f32,
    /// Every position and velocity is finite.
    pub finite: bool,
    /// Progress along a pipe route (robots in one).
    pub route: Option<RouteSample>,
}

/// Where a robot is along its pipe route at the end of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RouteSample {
    /// Arclength of the hindmost node, m.
    pub tail_s: f64,
    /// Arclength of the centre of mass' nearest centreline point, m.
    pub com_s: f64,
    /// Arclength of the foremost node, m.
    pub head_s: f64,
    /// Largest normal force of the wall on one node in one substep of the
    /// frame, N: `m p / h^2` of the node's penetration `p` in that substep.
    /// A one-substep spike, not a converged force: a node that strikes the
    /// wall is stopped within one substep, so this grows as `1/h` when the
    /// substep shrinks (244 N at the auto substep, 600 N at half of it, in
    /// the steered elbow of docs/physics.md, "Pipe routes"). For the
    /// wall's force use [`RouteSample::peak_ring_wall_force`].
    pub peak_wall_force: f32,
    /// Largest frame-mean normal force of the wall on one ring during the
    /// frame, N: per ring, the sensors' `ring{i}_contact_force_n`
    /// (src/sensors.rs: the sum over the ring's nodes of each node's
    /// normal force averaged over the frame's substeps), the largest of the
    /// robot's rings. A force filtered over one frame (`solver.frame_dt`),
    /// which converges as the substep shrinks where the one-substep node
    /// peak does not. It sums every contact the sensors see, so it is the
    /// wall's alone where `ground.enabled = false` (every shipped route);
    /// with the ground on as well it is ground plus wall. Formed on the
    /// host from the frame's sensor report on either backend
    /// ([`crate::sensors::SensorReport::peak_ring_contact_force`]); NaN
    /// until then (a frame of `cpu::step_frame` outside a `Simulation`).
    pub peak_ring_wall_force: f32,
}

impl FrameSample {
    /// An empty sample for a robot with `hoops` hoops.
    pub fn begin(_robot: &RobotInfo, hoops: usize) -> Self {
        FrameSample {
            time: 0.0,
            com: [0.0; 3],
            tracked_position: [0.0; 3],
            tracked_velocity: [0.0; 3],
            hoop_peak_tension: vec![0.0; hoops],
            hoop_mean_tension: vec![0.0; hoops],
            actuator_work: 0.0,
            contact_fraction: 0.0,
            max_strand_strain: 0.0,
            finite: true,
            route: None,
        }
    }

    /// The sample of a robot's frame report (the same for the CPU
    /// reference, which reduces with [`reduce`], and the GPU, whose kernel
    /// mirrors it): `origin` is the robot's world origin after the frame's
    /// re-centring, `mass` its free mass (kg, [`reduce::free_mass`]), `hoops`
    /// its hoops' reports, `substeps` the frame's substeps of `h` s.
    pub fn from_report(
        robot: &RobotInfo,
        origin: [f64; 3],
        mass: f64,
        report: &RobotFrame,
        hoops: &[HoopFrame],
        substeps: u32,
        h: f64,
    ) -> Self {
        let mut sample = FrameSample::begin(robot, hoops.len());
        let step = report.step[0] as u64 | (report.step[1] as u64) << 32;
        sample.time = step as f64 * h;
        let mass = mass.max(f64::MIN_POSITIVE);
        for k in 0..3 {
            let moment = report.mass_moment[k] as f64 + report.residual_moment[k] as f64;
            sample.com[k] = origin[k] + moment / mass;
            sample.tracked_position[k] =
                origin[k] + report.tracked_position[k] as f64 + report.tracked_residual[k] as f64;
            sample.tracked_velocity[k] = report.tracked_velocity[k] as f64;
        }
        let mut work = 0.0f64;
        for (local, h) in hoops.iter().enumerate() {
            sample.hoop_peak_tension[local] = h.peak_tension;
            sample.hoop_mean_tension[local] = h.tension_sum / substeps.max(1) as f32;
            work += h.work as f64 - h.work_compensation as f64;
        }
        sample.actuator_work = work;
        sample.max_strand_strain = report.max_strand_strain;
        sample.finite = report.finite == 1;
        sample.contact_fraction =
            report.contact_sum as f64 / (substeps.max(1) as f64 * robot.node_count.max(1) as f64);
        sample
    }
}

/// Why a variant failed, and when.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// Which check failed: `non-finite` or `overstretch`.
    pub check: String,
    /// Simulated time of the first failing frame, s.
    pub time: f64,
    /// Details.
    pub detail: String,
}

/// The one of `peak` and `t` of larger magnitude, sign kept: a cable's
/// peak is its largest pull (positive), a push-mode hoop's its largest
/// push (negative). `peak` wins ties and non-finite `t`.
#[inline]
pub fn peak_by_magnitude(peak: f32, t: f32) -> f32 {
    if t.abs() > peak.abs() {
        t
    } else {
        peak
    }
}

/// Checks a frame sample against the health bounds.
pub fn health_check(sample: &FrameSample) -> Option<Failure> {
    if !sample.finite || !sample.com.iter().all(|x| x.is_finite()) {
        return Some(Failure {
            check: "non-finite".into(),
            time: sample.time,
            detail: "a node position or velocity became NaN or infinite".into(),
        });
    }
    if sample.max_strand_strain > OVERSTRETCH_LIMIT {
        return Some(Failure {
            check: "overstretch".into(),
            time: sample.time,
            detail: format!(
                "strand strain {:.3} exceeds the bound {OVERSTRETCH_LIMIT}",
                sample.max_strand_strain
            ),
        });
    }
    None
}

/// The analytic ideal (`Q = 0`) of a robot: mean strain and ideal speed.
pub fn ideal_mean_strain(robot: &RobotInfo) -> Option<f64> {
    let cell = FourBar::new(robot.cell.d, robot.cell.alpha).ok()?;
    let c_max = robot.params.c_max_ratio * robot.cell.d;
    let k = Kinematics::new(cell, c_max, robot.params.wave.clone(), 0.0).ok()?;
    Some(k.mean_strain())
}

/// Per-variant figures of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Mean forward (+x) speed of the centre of mass over the steady cycles, m/s.
    pub speed_m_per_s: f64,
    /// The same in m/min.
    pub speed_m_per_min: f64,
    /// Body lengths per cycle.
    pub body_lengths_per_cycle: f64,
    /// Stride per cycle, m.
    pub stride_per_cycle_m: f64,
    /// Analytic ideal speed `V_wave <eps>` (Q = 0), m/s, signed with the
    /// wave direction (head-to-tail wave = forward = positive).
    pub ideal_speed_m_per_s: f64,
    /// `1 - v / v_ideal` (0 = no slip).
    pub slip_ratio: f64,
    /// Fitted strain loss `Q = <eps> - |v| / V_wave` (eq. 12).
    pub fitted_q: f64,
    /// Mean strain `<eps>` of the waveform (eq. 8 averaged over a cycle).
    pub mean_strain: f64,
    /// Wave speed, m/s.
    pub wave_speed_m_per_s: f64,
    /// Cycle time, s.
    pub cycle_time_s: f64,
    /// Cost of transport `W / (m g |distance|)` over the steady cycles (-).
    pub cost_of_transport: f64,
    /// Positive actuator work over the steady cycles, J.
    pub actuator_work_j: f64,
    /// Peak cable tension over the steady cycles (the whole run when there
    /// are none), N: the largest magnitude, signed (negative for push-mode
    /// hoops, whose force is a compressive push), of the tension filtered
    /// over one frame (the mean over each frame's substeps, a window of
    /// `solver.frame_dt`). This figure converges as the substep shrinks.
    pub peak_cable_tension_n: f64,
    /// 99th percentile of the frame-filtered tension's magnitude over every
    /// hoop and frame of the steady cycles, N (signed as the peak).
    pub p99_cable_tension_n: f64,
    /// The largest one-substep tension of the run, N (signed): a spike of
    /// the solver's multiplier that grows as the substep shrinks; reported
    /// for diagnosis, not as a result (docs/physics.md, "Cable tension").
    pub peak_substep_cable_tension_n: f64,
    /// Mean ground-contact fraction of nodes over the steady cycles.
    pub contact_fraction: f64,
    /// Largest strand strain seen.
    pub max_strand_strain: f64,
    /// Warm-up cycles skipped.
    pub warmup_cycles: u32,
    /// Steady cycles measured.
    pub steady_cycles: u32,
    /// Robot mass, kg.
    pub mass_kg: f64,
    /// Body length, m.
    pub body_length_m: f64,
    /// Node count.
    pub nodes: u32,
    /// Health failure, if any (then the speeds are not meaningful and NaN-free zeros).
    pub failure: Option<Failure>,
    /// Pipe route: the centre of mass' speed along the route over the
    /// steady cycles, m/s (NaN without a route).
    #[serde(skip_serializing_if = "is_nan")]
    pub route_speed_m_per_s: f64,
    /// Pipe route: the centre of mass' arclength gained over the run, m.
    #[serde(skip_serializing_if = "is_nan")]
    pub route_progress_m: f64,
    /// Pipe route: when the tail passed the end of the route's last bend
    /// or helix (or radius change), s; NaN when it did not.
    #[serde(skip_serializing_if = "is_nan")]
    pub traverse_time_s: f64,
    /// Pipe route: when it got stuck ([`route::Stuck`]), s; NaN when not.
    #[serde(skip_serializing_if = "is_nan")]
    pub stuck_time_s: f64,
    /// Pipe route: the largest normal force of the wall on one node in one
    /// substep, N: a one-substep spike (`m p / h^2`) that grows as `1/h`
    /// when the substep shrinks, for diagnosis, not a result
    /// ([`RouteSample::peak_wall_force`]; docs/physics.md, "Pipe routes").
    #[serde(skip_serializing_if = "is_nan")]
    pub peak_wall_force_n: f64,
    /// Pipe route: the largest frame-mean normal force of the wall on one
    /// ring over the run, N ([`RouteSample::peak_ring_wall_force`]): the
    /// converged wall force.
    #[serde(skip_serializing_if = "is_nan")]
    pub peak_ring_wall_force_n: f64,
    /// Pipe route: the 99th percentile over the frames of the frame's
    /// largest ring wall force, N.
    #[serde(skip_serializing_if = "is_nan")]
    pub p99_ring_wall_force_n: f64,
    /// Pipe route: progress per section, stuck, peak wall force.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub route: Option<route::RouteSummary>,
}

/// Whether a summary figure is NaN (a pipe route's figure of a robot in none).
fn is_nan(v: &f64) -> bool {
    v.is_nan()
}

/// Linear interpolation of the COM x at time `t` in a sample series.
fn com_x_at(samples: &[FrameSample], t: f64) -> f64 {
    let i = samples.partition_point(|s| s.time < t);
    if i == 0 {
        return samples[0].com[0];
    }
    if i >= samples.len() {
        return samples[samples.len() - 1].com[0];
    }
    let (a, b) = (&samples[i - 1], &samples[i]);
    let f = (t - a.time) / (b.time - a.time).max(1e-300);
    a.com[0] + f * (b.com[0] - a.com[0])
}

/// The peak (by magnitude, signed) and the 99th percentile of the
/// magnitude (signed as the peak) of the frame-mean hoop tensions of
/// `frames`, N.
fn filtered_tension(frames: &[&FrameSample]) -> (f64, f64) {
    let peak = frames
        .iter()
        .flat_map(|s| s.hoop_mean_tension.iter())
        .filter(|t| t.is_finite())
        .fold(0.0f32, |a, &b| peak_by_magnitude(a, b)) as f64;
    let mut magnitudes: Vec<f32> = frames
        .iter()
        .flat_map(|s| s.hoop_mean_tension.iter())
        .filter(|t| t.is_finite())
        .map(|t| t.abs())
        .collect();
    if magnitudes.is_empty() {
        return (peak, 0.0);
    }
    magnitudes.sort_by(f32::total_cmp);
    // nearest rank: the smallest value with at least 99 % of values at or below it
    let rank = ((0.99 * magnitudes.len() as f64).ceil() as usize).clamp(1, magnitudes.len());
    let p99 = magnitudes[rank - 1] as f64 * if peak < 0.0 { -1.0 } else { 1.0 };
    (peak, p99)
}

/// Summarises one robot's frame samples (all frames from t = 0).
pub fn summarise(robot: &RobotInfo, samples: &[FrameSample], warmup_cycles: u32) -> Summary {
    let wave = &robot.params.wave;
    let period = wave.period();
    let wave_speed = wave.wave_speed();
    let t_end = samples.last().map_or(0.0, |s| s.time);
    let total_cycles = (t_end / period + 1e-9).floor() as u32;
    let warmup = warmup_cycles.min(total_cycles.saturating_sub(1));
    let steady = total_cycles.saturating_sub(warmup);
    let failure = samples.iter().find_map(health_check);
    let mean_strain = ideal_mean_strain(robot).unwrap_or(0.0);
    let ideal = wave.direction.sign() * wave_speed * mean_strain;
    let mass = robot.total_mass;
    let mut summary = Summary {
        speed_m_per_s: 0.0,
        speed_m_per_min: 0.0,
        body_lengths_per_cycle: 0.0,
        stride_per_cycle_m: 0.0,
        ideal_speed_m_per_s: ideal,
        slip_ratio: 0.0,
        fitted_q: 0.0,
        mean_strain,
        wave_speed_m_per_s: wave_speed,
        cycle_time_s: period,
        cost_of_transport: 0.0,
        actuator_work_j: 0.0,
        peak_cable_tension_n: 0.0,
        p99_cable_tension_n: 0.0,
        peak_substep_cable_tension_n: 0.0,
        contact_fraction: 0.0,
        max_strand_strain: samples
            .iter()
            .map(|s| s.max_strand_strain as f64)
            .filter(|s| s.is_finite())
            .fold(0.0, f64::max),
        warmup_cycles: warmup,
        steady_cycles: steady,
        mass_kg: mass,
        body_length_m: robot.cell.body_length,
        nodes: robot.node_count,
        failure,
        route_speed_m_per_s: f64::NAN,
        route_progress_m: f64::NAN,
        traverse_time_s: f64::NAN,
        stuck_time_s: f64::NAN,
        peak_wall_force_n: f64::NAN,
        peak_ring_wall_force_n: f64::NAN,
        p99_ring_wall_force_n: f64::NAN,
        route: None,
    };
    if let (Some(r), false) = (&robot.params.route, samples.is_empty()) {
        let rs = route::summarise_route(r, samples, period, robot.cell.body_length);
        let feature = route::feature_end(r);
        summary.traverse_time_s = samples
            .iter()
            .find(|s| s.route.is_some_and(|p| p.tail_s >= feature))
            .map_or(f64::NAN, |s| s.time);
        summary.route_progress_m = rs.final_com_s_m - route::com_s_at(samples, 0.0);
        summary.stuck_time_s = rs.stuck.map_or(f64::NAN, |s| s.time_s);
        summary.peak_wall_force_n = rs.peak_wall_force_n;
        summary.peak_ring_wall_force_n = rs.peak_ring_wall_force_n;
        summary.p99_ring_wall_force_n = rs.p99_ring_wall_force_n;
        if steady > 0 {
            let t0 = warmup as f64 * period;
            let t1 = (warmup + steady) as f64 * period;
            summary.route_speed_m_per_s =
                (route::com_s_at(samples, t1) - route::com_s_at(samples, t0)) / (t1 - t0);
        }
        summary.route = Some(rs);
    }
    if summary.failure.is_some() || samples.is_empty() {
        return summary;
    }
    summary.peak_substep_cable_tension_n = samples
        .iter()
        .flat_map(|s| s.hoop_peak_tension.iter())
        .fold(0.0f32, |a, &b| peak_by_magnitude(a, b))
        as f64;
    let t0 = warmup as f64 * period;
    let t1 = (warmup + steady) as f64 * period;
    let tension_window: Vec<&FrameSample> = if steady == 0 {
        samples.iter().collect()
    } else {
        samples
            .iter()
            .filter(|s| s.time > t0 && s.time <= t1 + 1e-12)
            .collect()
    };
    let (peak, p99) = filtered_tension(&tension_window);
    summary.peak_cable_tension_n = peak;
    summary.p99_cable_tension_n = p99;
    if steady == 0 {
        return summary;
    }
    let distance = com_x_at(samples, t1) - com_x_at(samples, t0);
    let speed = distance / (t1 - t0);
    let in_window: Vec<&FrameSample> = samples
        .iter()
        .filter(|s| s.time > t0 && s.time <= t1 + 1e-12)
        .collect();
    let work: f64 = in_window.iter().map(|s| s.actuator_work).sum();
    let contact =
        in_window.iter().map(|s| s.contact_fraction).sum::<f64>() / in_window.len().max(1) as f64;
    let g = {
        let g = robot.params.gravity;
        ((g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) as f64).sqrt()
    };
    summary.speed_m_per_s = speed;
    summary.speed_m_per_min = speed * 60.0;
    summary.stride_per_cycle_m = speed * period;
    summary.body_lengths_per_cycle = speed * period / robot.cell.body_length;
    summary.slip_ratio = if ideal != 0.0 {
        1.0 - speed / ideal
    } else {
        0.0
    };
    summary.fitted_q = mean_strain - speed * wave.direction.sign() / wave_speed;
    summary.actuator_work_j = work;
    summary.cost_of_transport = if distance.abs() > 0.0 && g > 0.0 {
        work / (mass * g * distance.abs())
    } else {
        0.0
    };
    summary.contact_fraction = contact;
    summary
}
