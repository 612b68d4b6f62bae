//! The paper's nine claims (issue 8), each a batch simulation decided by an
//! explicit criterion on its numbers. The tolerance constants below are the
//! criteria's; the report quotes each criterion in words.

use super::batch::{self, duration_for, Outcome};
use super::figures;
use super::quasi_static::{measure_strain, QuasiStaticSetup, StrainPoint};
use super::scale::{scale_scenario, Similarity};
use super::{Claim, Mode, Options, Result, SMA_1CM_TOML};
use crate::metrics::trajectory::{self, smoothed_velocity, VELOCITY_WINDOW};
use crate::scenario::{Scenario, CONTINUOUS_TOML, PROTOTYPE_TOML, SEGMENTED_2D_TOML};
use crate::sweep::Runner;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Claim 1: the reversed robot's speed mirrors the forward one within this fraction.
pub const REVERSAL_TOLERANCE: f64 = 0.10;
/// Claim 2: friction coefficients (`mu_static`) from which the speed must be flat.
pub const FRICTION_FLAT_FROM: f64 = 0.3;
/// Claim 2: the steady speeds at `mu_static >= FRICTION_FLAT_FROM` lie within
/// this fraction of their mean.
pub const FRICTION_FLAT_TOLERANCE: f64 = 0.05;
/// Claim 2: the time to steady speed at the lowest friction exceeds every
/// one at `mu_static >= FRICTION_FLAT_FROM` by at least this fraction of the
/// cycle time.
pub const SETTLING_DIFFERENCE_CYCLES: f64 = 0.1;
/// Claim 2: "steady" = the one-cycle window speed reaches this fraction of
/// the steady speed.
pub const SETTLED_FRACTION: f64 = 0.9;
/// Claim 3: no wave count may be faster than one wave by more than this fraction.
pub const WAVES_SPEEDUP_TOLERANCE: f64 = 0.05;
/// Claim 5: the fitted Q may rise by at most this much from one actuator
/// count to the next denser one.
pub const Q_RISE_TOLERANCE: f64 = 0.005;
/// Claim 6: Quillin's no-slip model must exceed the measured speed by at least this fraction.
pub const QUILLIN_OVERESTIMATE: f64 = 0.10;
/// Claim 6: eq. (12) with the fitted Q matches the measured speed within this fraction.
pub const EQ12_TOLERANCE: f64 = 0.10;
/// Claim 8: body lengths per cycle of the two scales agree within this fraction.
pub const SCALE_TOLERANCE: f64 = 0.10;
/// Claim 9: the peak tension may rise by at most this fraction from one angle to the next wider one.
pub const TENSION_RISE_TOLERANCE: f64 = 0.05;

/// State shared by the claims of one run.
pub struct Context {
    /// Output folder.
    pub out: PathBuf,
    /// Options.
    pub options: Options,
    /// The backend, opened once (device and compiled kernels shared by
    /// every batch).
    pub runner: Runner,
    /// Device that stepped the last batch.
    pub device: String,
    /// Figures written so far.
    pub figures: Vec<String>,
    /// Notes for the report.
    pub notes: Vec<String>,
    /// Fig. 12 points (also claim 9's strain).
    strain_points: Vec<StrainPoint>,
    /// The segmented prototype's run (claim 5), reused by claim 6.
    prototype_run: Option<Outcome>,
    /// The 2-D segmented robot's run (Fig. 13), reused by claim 6.
    segmented_run: Option<Outcome>,
}

impl Context {
    /// A context writing into `out`, with the backend of `options` opened.
    pub fn new(out: &Path, options: Options) -> Result<Self> {
        let runner = Runner::open(options.backend)?;
        let mut notes = Vec::new();
        if let Some(w) = runner.fallback_warning() {
            notes.push(w.to_string());
        }
        Ok(Context {
            out: out.to_path_buf(),
            options,
            runner,
            device: String::new(),
            figures: Vec::new(),
            notes,
            strain_points: Vec::new(),
            prototype_run: None,
            segmented_run: None,
        })
    }

    fn quick(&self) -> bool {
        self.options.mode == Mode::Quick
    }

    /// Steady cycles measured after the one warm-up cycle.
    fn steady_cycles(&self) -> u32 {
        if self.quick() {
            2
        } else {
            3
        }
    }

    /// Actuators of the prototype.
    pub fn base_actuators(&self) -> usize {
        10
    }

    /// Overrides that shrink the prototype in quick mode.
    fn prototype_size(&self) -> Vec<(String, String)> {
        let mut v = vec![("solver.warmup_cycles".to_string(), "1".to_string())];
        if self.quick() {
            for (k, val) in [
                ("geometry.strands_per_family", "8"),
                ("solver.substep", "2.5e-4"),
            ] {
                v.push((k.to_string(), val.to_string()));
            }
        }
        v
    }

    /// The prototype (shrunk in quick mode) with `extra` overrides.
    fn prototype(&self, extra: &[(&str, String)]) -> Result<Scenario> {
        let mut overrides = self.prototype_size();
        overrides.extend(extra.iter().map(|(k, v)| (k.to_string(), v.clone())));
        Ok(Scenario::from_toml_with_overrides(
            PROTOTYPE_TOML,
            "prototype.toml",
            &overrides,
        )?)
    }

    /// Runs `scenarios` for warm-up + steady cycles of the slowest one.
    fn run(&mut self, scenarios: &[Scenario]) -> Result<Vec<Outcome>> {
        let duration = duration_for(scenarios, 1 + self.steady_cycles())?;
        self.run_for(scenarios, duration)
    }

    fn run_for(&mut self, scenarios: &[Scenario], duration: f64) -> Result<Vec<Outcome>> {
        let (outcomes, device) = batch::run(scenarios, duration, &self.runner, &self.options)?;
        self.device = device;
        Ok(outcomes)
    }

    /// Records a figure written into the output folder.
    fn figure(&mut self, name: &str) -> String {
        self.figures.push(name.to_string());
        name.to_string()
    }

    fn path(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }
}

/// `health check failed` per outcome.
fn failed(outcomes: &[Outcome]) -> Vec<bool> {
    outcomes
        .iter()
        .map(|o| o.summary.failure.is_some())
        .collect()
}

/// A one-line note on failed robots, if any.
fn failure_reason(labels: &[String], outcomes: &[Outcome]) -> Option<String> {
    let bad: Vec<String> = labels
        .iter()
        .zip(outcomes)
        .filter_map(|(l, o)| {
            o.summary.failure.as_ref().map(|f| {
                format!(
                    "{l} failed its health check ({}) at t = {:.2} s",
                    f.check, f.time
                )
            })
        })
        .collect();
    (!bad.is_empty()).then(|| bad.join("; "))
}

fn speeds(outcomes: &[Outcome]) -> Vec<f64> {
    outcomes.iter().map(|o| o.summary.speed_m_per_s).collect()
}

/// mm/s with 2 decimals.
fn mm(v: f64) -> String {
    format!("{:.2}", 1000.0 * v)
}

fn list(values: &[f64], f: impl Fn(f64) -> String) -> String {
    values.iter().map(|&v| f(v)).collect::<Vec<_>>().join(", ")
}

/// Strictly decreasing.
fn decreasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] < w[0])
}

/// Strictly increasing.
fn increasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] > w[0])
}

/// Runs every claim and figure; the claims in order 1 to 9.
pub fn run_all(ctx: &mut Context, progress: &mut dyn FnMut(&str)) -> Result<Vec<Claim>> {
    let mut claims = Vec::new();
    progress("Fig. 11: cam waveforms");
    figures::fig11(&ctx.path("fig11_cam_waveforms.png"))?;
    ctx.figure("fig11_cam_waveforms.png");
    progress("Fig. 12: quasi-static strain of simulated meshes");
    fig12(ctx)?;
    progress("claim 1: direction of the wave and of the robot");
    claims.push(claim1(ctx)?);
    progress("claim 2: friction");
    claims.push(claim2(ctx)?);
    progress("claim 3: number of waves");
    claims.push(claim3(ctx)?);
    progress("claim 4: wave speed and strain");
    claims.push(claim4(ctx)?);
    progress("claim 5: actuator count");
    claims.push(claim5(ctx)?);
    progress("Fig. 13: a point of the segmented robot and of the continuous mesh");
    fig13(ctx)?;
    progress("claim 6: Quillin's model and eq. (12)");
    claims.push(claim6(ctx)?);
    progress("claim 7: failed actuators");
    claims.push(claim7(ctx)?);
    progress("claim 8: scale invariance (1 cm and 25 cm)");
    claims.push(claim8(ctx)?);
    progress("claim 9: initial angle, strain and tension");
    claims.push(claim9(ctx)?);
    Ok(claims)
}

/// Angles of Fig. 12's simulated points, degrees.
const FIG12_ALPHAS: &[f64] = &[30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];
/// Fixed contraction of Fig. 12 (the prototype's c_max), c / d.
const FIG12_C_RATIO: f64 = 0.15;

fn fig12(ctx: &mut Context) -> Result<()> {
    let setup = if ctx.quick() {
        QuasiStaticSetup {
            rest_radius: 0.125,
            length: 0.3,
            strands_per_family: 12,
            ramp: 2.0,
            substep: 1.25e-4,
        }
    } else {
        QuasiStaticSetup {
            rest_radius: 0.125,
            length: 0.6,
            strands_per_family: 16,
            ramp: 4.0,
            substep: 6.25e-5,
        }
    };
    ctx.strain_points = measure_strain(
        FIG12_ALPHAS,
        FIG12_C_RATIO,
        &setup,
        &ctx.runner,
        &ctx.options,
    )?;
    ctx.notes.push(format!(
        "Fig. 12 points: free meshes of {} strands per family, {} m long, R = {} m, contracted to c/d = {} over {} s (substep {} s), no gravity, ground or springs",
        setup.strands_per_family, setup.length, setup.rest_radius, FIG12_C_RATIO, setup.ramp, setup.substep
    ));
    figures::fig12(
        &ctx.path("fig12_strain_vs_alpha.png"),
        &ctx.strain_points,
        FIG12_C_RATIO,
    )?;
    ctx.figure("fig12_strain_vs_alpha.png");
    Ok(())
}

fn claim1(ctx: &mut Context) -> Result<Claim> {
    let directions = ["head_to_tail", "tail_to_head"];
    let mut scenarios = directions
        .iter()
        .map(|d| ctx.prototype(&[("actuation.direction", d.to_string())]))
        .collect::<Result<Vec<_>>>()?;
    // a convergence check beside the claim: the forward robot at half the substep
    let h = scenarios[0].solver.substep;
    scenarios.push(ctx.prototype(&[("solver.substep", (0.5 * h).to_string())])?);
    let mut outcomes = ctx.run(&scenarios)?;
    let half = outcomes
        .pop()
        .map(|o| o.summary.speed_m_per_s)
        .unwrap_or(f64::NAN);
    let v = speeds(&outcomes);
    ctx.notes.push(format!(
        "convergence: the prototype's speed is {} mm/s at substep {h} s and {} mm/s at {} s ({:+.1} %); differences between variants smaller than that are within the discretisation error",
        mm(v[0]),
        mm(half),
        0.5 * h,
        100.0 * (half / v[0] - 1.0)
    ));
    // the wave of `head_to_tail` travels toward -x
    let travel: Vec<f64> = outcomes
        .iter()
        .map(|o| -o.robot.params.wave.direction.sign())
        .collect();
    let failed = failed(&outcomes);
    let opposite = v.iter().zip(&travel).all(|(v, t)| v * t < 0.0);
    let mirror = (v[0] + v[1]).abs() <= REVERSAL_TOLERANCE * v[0].abs();
    let verdict = !failed.iter().any(|&f| f) && opposite && mirror;
    let labels: Vec<String> = directions.iter().map(|d| d.to_string()).collect();
    let reason = failure_reason(&labels, &outcomes).unwrap_or_else(|| {
        if verdict {
            format!(
                "each robot moves against its wave; reversing the cam reverses the speed ({} vs {} mm/s)",
                mm(v[0]),
                mm(v[1])
            )
        } else if !opposite {
            "a robot moved with its wave, not against it".to_string()
        } else {
            format!(
                "the reversed speed differs from the mirror image by {:.1} %",
                100.0 * (v[0] + v[1]).abs() / v[0].abs()
            )
        }
    });
    Ok(Claim {
        id: 1,
        title: "Waves travel opposite to the robot; reversing the cam reverses the robot".into(),
        scenario: "prototype".into(),
        parameter: "actuation.direction".into(),
        values: directions.join(", "),
        method: "centre-of-mass speed along +x over the steady cycles, for the wave running head to tail (toward -x) and tail to head (toward +x)".into(),
        criterion: format!(
            "all robots healthy; every speed has the sign opposite to its wave's travel; |v_fwd + v_rev| <= {REVERSAL_TOLERANCE} |v_fwd|"
        ),
        numbers: json!({
            "direction": directions,
            "wave_travel_sign_x": travel,
            "speed_m_per_s": v,
            "failed": failed,
        }),
        headline: format!(
            "wave toward -x: {} mm/s; wave toward +x: {} mm/s",
            mm(v[0]),
            mm(v[1])
        ),
        verdict,
        reason,
        figures: vec![],
    })
}

/// First frame time at which the one-cycle window speed reaches
/// [`SETTLED_FRACTION`] of the steady speed (the end of the run if never).
fn settling_time(o: &Outcome) -> f64 {
    trajectory::settling_time(
        &o.samples,
        o.summary.cycle_time_s,
        o.summary.speed_m_per_s,
        SETTLED_FRACTION,
    )
}

fn claim2(ctx: &mut Context) -> Result<Claim> {
    let mu_s = [0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2];
    let mu_k = [0.015, 0.04, 0.08, 0.15, 0.25, 0.4, 0.6, 1.0];
    let scenarios = mu_s
        .iter()
        .zip(&mu_k)
        .map(|(s, k)| {
            ctx.prototype(&[
                ("ground.mu_static", s.to_string()),
                ("ground.mu_kinetic", k.to_string()),
            ])
        })
        .collect::<Result<Vec<_>>>()?;
    let outcomes = ctx.run(&scenarios)?;
    let v = speeds(&outcomes);
    let t_steady: Vec<f64> = outcomes.iter().map(settling_time).collect();
    let travel: Vec<(f64, f64)> = outcomes.iter().map(Outcome::point_travel).collect();
    let forward: Vec<f64> = travel.iter().map(|t| t.0).collect();
    let backward: Vec<f64> = travel.iter().map(|t| t.1).collect();
    let period = outcomes[0].summary.cycle_time_s;
    let failed = failed(&outcomes);
    let flat: Vec<f64> = mu_s
        .iter()
        .zip(&v)
        .filter(|(m, _)| **m >= FRICTION_FLAT_FROM)
        .map(|(_, v)| *v)
        .collect();
    let mean = flat.iter().sum::<f64>() / flat.len() as f64;
    let spread = flat
        .iter()
        .map(|x| (x / mean - 1.0).abs())
        .fold(0.0, f64::max);
    let speed_flat = mean > 0.0 && spread <= FRICTION_FLAT_TOLERANCE;
    // the lowest friction against the slowest-settling robot of the flat range
    let flat_settle = mu_s
        .iter()
        .zip(&t_steady)
        .filter(|(m, _)| **m >= FRICTION_FLAT_FROM)
        .map(|(_, t)| *t)
        .fold(f64::NEG_INFINITY, f64::max);
    let settle_gap = t_steady[0] - flat_settle;
    let settling_depends = settle_gap >= SETTLING_DIFFERENCE_CYCLES * period;
    let verdict = !failed.iter().any(|&f| f) && speed_flat && settling_depends;
    let labels: Vec<String> = mu_s.iter().map(|m| format!("mu_s = {m}")).collect();
    // the time the friction-limited acceleration mu_k g needs to reach the
    // steady speed at the lowest friction of the sweep
    let g = scenarios[0].ground.gravity;
    let t_friction = v[0].abs() / (mu_k[0] * g).max(1e-12);
    let (flat_min, flat_max) = flat
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let reason = failure_reason(&labels, &outcomes).unwrap_or_else(|| {
        let speed_part = if speed_flat {
            format!(
                "speed flat within {:.1} % from mu_s = {FRICTION_FLAT_FROM}",
                100.0 * spread
            )
        } else {
            format!(
                "speeds at mu_s >= {FRICTION_FLAT_FROM} range {}-{} mm/s, {:.1} % from their mean (more than {:.0} %); per cycle the tracked point advances {} mm and slides back {} mm at mu_s {}",
                mm(flat_min),
                mm(flat_max),
                100.0 * spread,
                100.0 * FRICTION_FLAT_TOLERANCE,
                list(&forward, |x| format!("{:.1}", 1000.0 * x)),
                list(&backward, |x| format!("{:.1}", 1000.0 * x)),
                list(&mu_s, |m| m.to_string())
            )
        };
        let settle_part = if settling_depends {
            format!(
                "steady {:.2} s later at mu_s = {} than at any mu_s >= {FRICTION_FLAT_FROM}",
                settle_gap, mu_s[0]
            )
        } else {
            format!(
                "the time to steady speed at mu_s = {} exceeds the flat range's by only {:.2} s ({:.2} cycles): even at mu_k = {} the friction-limited acceleration mu_k g reaches the steady speed in {:.3} s, far less than the half-cycle actuation ramp",
                mu_s[0],
                settle_gap,
                settle_gap / period,
                mu_k[0],
                t_friction
            )
        };
        format!("{speed_part}; {settle_part}")
    });
    let fig = "speed_vs_friction.png";
    figures::xy_stacked(
        &ctx.path(fig),
        "Claim 2: friction",
        "static friction coefficient μ_s (−); μ_k paired",
        &[
            (
                "steady speed (mm/s)",
                vec![(
                    "simulation".into(),
                    mu_s.iter().zip(&v).map(|(m, v)| (*m, 1000.0 * v)).collect(),
                    false,
                )],
            ),
            (
                "time to 90 % of steady speed (s)",
                vec![(
                    "simulation".into(),
                    mu_s.iter().zip(&t_steady).map(|(m, t)| (*m, *t)).collect(),
                    false,
                )],
            ),
        ],
    )?;
    let fig = ctx.figure(fig);
    Ok(Claim {
        id: 2,
        title: "Friction limits acceleration, not speed".into(),
        scenario: "prototype".into(),
        parameter: "ground.mu_static / ground.mu_kinetic (paired)".into(),
        values: mu_s
            .iter()
            .zip(&mu_k)
            .map(|(s, k)| format!("{s}/{k}"))
            .collect::<Vec<_>>()
            .join(", "),
        method: format!(
            "steady speed over the steady cycles; time to steady speed = first time the centre of mass's speed over the last cycle reaches {:.0} % of the steady speed",
            100.0 * SETTLED_FRACTION
        ),
        criterion: format!(
            "all robots healthy; the speeds at mu_s >= {FRICTION_FLAT_FROM} lie within {:.0} % of their mean; the time to steady speed at the lowest mu_s exceeds every one at mu_s >= {FRICTION_FLAT_FROM} by >= {SETTLING_DIFFERENCE_CYCLES} cycle",
            100.0 * FRICTION_FLAT_TOLERANCE
        ),
        numbers: json!({
            "mu_static": mu_s,
            "mu_kinetic": mu_k,
            "speed_m_per_s": v,
            "t_steady_s": t_steady,
            "cycle_time_s": period,
            "friction_limited_time_at_lowest_mu_s": t_friction,
            "point_forward_per_cycle_m": forward,
            "point_backward_per_cycle_m": backward,
            "failed": failed,
        }),
        headline: format!(
            "speed (mm/s) at mu_s {}: {}; time to steady (s): {}",
            list(&mu_s, |m| m.to_string()),
            list(&v, mm),
            list(&t_steady, |t| format!("{t:.2}"))
        ),
        verdict,
        reason,
        figures: vec![fig],
    })
}

fn claim3(ctx: &mut Context) -> Result<Claim> {
    let waves = [1.0, 2.0, 3.0];
    let scenarios = waves
        .iter()
        .map(|w| ctx.prototype(&[("actuation.waves", w.to_string())]))
        .collect::<Result<Vec<_>>>()?;
    let outcomes = ctx.run(&scenarios)?;
    let v = speeds(&outcomes);
    let stride: Vec<f64> = outcomes
        .iter()
        .map(|o| o.summary.stride_per_cycle_m)
        .collect();
    let q: Vec<f64> = outcomes.iter().map(|o| o.summary.fitted_q).collect();
    let per_wave: Vec<f64> = outcomes
        .iter()
        .zip(&waves)
        .map(|(o, w)| (o.robot.hoops.end - o.robot.hoops.start) as f64 / w)
        .collect();
    // where the stride goes: the tracked point's forward and backward travel
    // per cycle against the designed (no-slip) stride lambda <eps>
    let travel: Vec<(f64, f64)> = outcomes.iter().map(Outcome::point_travel).collect();
    let forward: Vec<f64> = travel.iter().map(|t| t.0).collect();
    let backward: Vec<f64> = travel.iter().map(|t| t.1).collect();
    let designed: Vec<f64> = outcomes
        .iter()
        .map(|o| o.summary.ideal_speed_m_per_s * o.summary.cycle_time_s)
        .collect();
    let failed = failed(&outcomes);
    let shorter = decreasing(&stride);
    let fastest = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let no_speedup = fastest <= (1.0 + WAVES_SPEEDUP_TOLERANCE) * v[0];
    let verdict = !failed.iter().any(|&f| f) && shorter && no_speedup;
    let labels: Vec<String> = waves.iter().map(|w| format!("{w} waves")).collect();
    let reason = failure_reason(&labels, &outcomes).unwrap_or_else(|| match (shorter, no_speedup) {
        (true, true) => "stride shortens with more waves and the speed does not rise".into(),
        (_, false) => format!(
            "more waves made the robot faster: {} mm/s with {} waves against {} mm/s with 1 (+{:.0} %); fitted Q {} with {} actuators per wave; per cycle the tracked point advances {} % of the designed stride and slides back {} %",
            mm(fastest),
            waves[v.iter().position(|&x| x == fastest).unwrap_or(0)],
            mm(v[0]),
            100.0 * (fastest / v[0] - 1.0),
            list(&q, |x| format!("{x:.3}")),
            list(&per_wave, |x| format!("{x:.1}")),
            list(&forward.iter().zip(&designed).map(|(f, d)| f / d).collect::<Vec<_>>(), |x| format!("{:.0}", 100.0 * x)),
            list(&backward.iter().zip(&designed).map(|(b, d)| b / d).collect::<Vec<_>>(), |x| format!("{:.0}", 100.0 * x))
        ),
        (false, true) => "the stride did not shorten with every added wave".into(),
    });
    let fig = "waves.png";
    figures::xy_stacked(
        &ctx.path(fig),
        "Claim 3: waves on the body at a fixed wave speed",
        "waves on the body (−)",
        &[
            (
                "stride per cycle (mm)",
                vec![(
                    "simulation".into(),
                    waves
                        .iter()
                        .zip(&stride)
                        .map(|(w, s)| (*w, 1000.0 * s))
                        .collect(),
                    false,
                )],
            ),
            (
                "steady speed (mm/s)",
                vec![
                    (
                        "simulation".into(),
                        waves
                            .iter()
                            .zip(&v)
                            .map(|(w, v)| (*w, 1000.0 * v))
                            .collect(),
                        false,
                    ),
                    (
                        "analytic ideal (Q = 0)".into(),
                        waves
                            .iter()
                            .zip(&outcomes)
                            .map(|(w, o)| (*w, 1000.0 * o.summary.ideal_speed_m_per_s))
                            .collect(),
                        true,
                    ),
                ],
            ),
        ],
    )?;
    let fig = ctx.figure(fig);
    Ok(Claim {
        id: 3,
        title: "More waves at the same wave speed shorten the stride but do not speed the robot up".into(),
        scenario: "prototype, wave speed 0.15 m/s".into(),
        parameter: "actuation.waves".into(),
        values: list(&waves, |w| w.to_string()),
        method: "stride per cycle and steady speed of the centre of mass at each wave count".into(),
        criterion: format!(
            "all robots healthy; stride strictly decreasing with waves; no speed above (1 + {WAVES_SPEEDUP_TOLERANCE}) x the one-wave speed"
        ),
        numbers: json!({
            "waves": waves,
            "speed_m_per_s": v,
            "stride_per_cycle_m": stride,
            "fitted_q": q,
            "actuators_per_wave": per_wave,
            "designed_stride_m": designed,
            "point_forward_per_cycle_m": forward,
            "point_backward_per_cycle_m": backward,
            "failed": failed,
        }),
        headline: format!(
            "stride (mm) {}; speed (mm/s) {}",
            list(&stride, |s| format!("{:.1}", 1000.0 * s)),
            list(&v, mm)
        ),
        verdict,
        reason,
        figures: vec![fig],
    })
}

fn claim4(ctx: &mut Context) -> Result<Claim> {
    let wave_speeds = [0.075, 0.15, 0.3];
    let c_max = [0.10, 0.15, 0.20];
    let mut scenarios = wave_speeds
        .iter()
        .map(|v| ctx.prototype(&[("actuation.wave_speed", v.to_string())]))
        .collect::<Result<Vec<_>>>()?;
    for c in [c_max[0], c_max[2]] {
        scenarios.push(ctx.prototype(&[("actuation.c_max", c.to_string())])?);
    }
    let outcomes = ctx.run(&scenarios)?;
    let v = speeds(&outcomes);
    let by_speed = v[0..3].to_vec();
    let ideal: Vec<f64> = outcomes[0..3]
        .iter()
        .map(|o| o.summary.ideal_speed_m_per_s)
        .collect();
    let by_c = vec![v[3], v[1], v[4]];
    let ideal_c = vec![
        outcomes[3].summary.ideal_speed_m_per_s,
        outcomes[1].summary.ideal_speed_m_per_s,
        outcomes[4].summary.ideal_speed_m_per_s,
    ];
    let failed = failed(&outcomes);
    let grows_v = increasing(&by_speed);
    let grows_c = increasing(&by_c);
    let verdict = !failed.iter().any(|&f| f) && grows_v && grows_c;
    let mut labels: Vec<String> = wave_speeds
        .iter()
        .map(|v| format!("wave speed {v} m/s"))
        .collect();
    labels.push(format!("c_max {}", c_max[0]));
    labels.push(format!("c_max {}", c_max[2]));
    let reason = failure_reason(&labels, &outcomes).unwrap_or_else(|| match (grows_v, grows_c) {
        (true, true) => format!(
            "speed rises with wave speed ({} mm/s) and with c_max ({} mm/s)",
            list(&by_speed, mm),
            list(&by_c, mm)
        ),
        (false, _) => "speed did not rise with every step of the wave speed".into(),
        (true, false) => "speed did not rise with every step of c_max".into(),
    });
    let fig = "speed_vs_wave_speed.png";
    figures::xy_stacked(
        &ctx.path(fig),
        "Claim 4: wave speed and waveform strain",
        "",
        &[
            (
                "speed (mm/s) vs wave speed V_wave (m/s)",
                vec![
                    (
                        "simulation".into(),
                        wave_speeds
                            .iter()
                            .zip(&by_speed)
                            .map(|(w, v)| (*w, 1000.0 * v))
                            .collect(),
                        false,
                    ),
                    (
                        "analytic ideal (Q = 0)".into(),
                        wave_speeds
                            .iter()
                            .zip(&ideal)
                            .map(|(w, v)| (*w, 1000.0 * v))
                            .collect(),
                        true,
                    ),
                ],
            ),
            (
                "speed (mm/s) vs contraction c_max (c/d)",
                vec![
                    (
                        "simulation".into(),
                        c_max
                            .iter()
                            .zip(&by_c)
                            .map(|(c, v)| (*c, 1000.0 * v))
                            .collect(),
                        false,
                    ),
                    (
                        "analytic ideal (Q = 0)".into(),
                        c_max
                            .iter()
                            .zip(&ideal_c)
                            .map(|(c, v)| (*c, 1000.0 * v))
                            .collect(),
                        true,
                    ),
                ],
            ),
        ],
    )?;
    let fig = ctx.figure(fig);
    Ok(Claim {
        id: 4,
        title: "Speed grows with wave speed (and with the strain of the waveform)".into(),
        scenario: "prototype".into(),
        parameter: "actuation.wave_speed; actuation.c_max".into(),
        values: format!(
            "wave speed {} m/s (c_max 0.15); c_max {} (0.15 m/s)",
            list(&wave_speeds, |v| v.to_string()),
            list(&c_max, |c| c.to_string())
        ),
        method: "steady speed at each wave speed, and at each peak contraction (more contraction = more strain per cycle, eq. 8)".into(),
        criterion: "all robots healthy; speed strictly increasing in wave speed and in c_max".into(),
        numbers: json!({
            "wave_speed_m_per_s": wave_speeds,
            "speed_vs_wave_speed_m_per_s": by_speed,
            "ideal_vs_wave_speed_m_per_s": ideal,
            "c_max": c_max,
            "speed_vs_c_max_m_per_s": by_c,
            "ideal_vs_c_max_m_per_s": ideal_c,
            "failed": failed,
        }),
        headline: format!(
            "speed (mm/s) at V_wave {} m/s: {}; at c_max {}: {}",
            list(&wave_speeds, |v| v.to_string()),
            list(&by_speed, mm),
            list(&c_max, |c| c.to_string()),
            list(&by_c, mm)
        ),
        verdict,
        reason,
        figures: vec![fig],
    })
}

fn claim5(ctx: &mut Context) -> Result<Claim> {
    let counts: Vec<&str> = if ctx.quick() {
        vec!["4", "6", "10", "14", "every_ring"]
    } else {
        vec!["4", "6", "8", "10", "14", "20", "every_ring"]
    };
    let base = ctx.base_actuators().to_string();
    let segmented = counts.iter().position(|c| *c == base).unwrap_or(0);
    let scenarios = counts
        .iter()
        .map(|c| ctx.prototype(&[("actuation.actuators", c.to_string())]))
        .collect::<Result<Vec<_>>>()?;
    let outcomes = ctx.run(&scenarios)?;
    let hoops: Vec<f64> = outcomes
        .iter()
        .map(|o| (o.robot.hoops.end - o.robot.hoops.start) as f64)
        .collect();
    let v = speeds(&outcomes);
    let ideal: Vec<f64> = outcomes
        .iter()
        .map(|o| o.summary.ideal_speed_m_per_s)
        .collect();
    let q: Vec<f64> = outcomes.iter().map(|o| o.summary.fitted_q).collect();
    let failed = failed(&outcomes);
    let last = counts.len() - 1;
    let faster = v[last] > v[segmented];
    let closer =
        (1.0 - v[last] / ideal[last]).abs() < (1.0 - v[segmented] / ideal[segmented]).abs();
    let q_falls = q[last] < q[0] && q.windows(2).all(|w| w[1] <= w[0] + Q_RISE_TOLERANCE);
    let verdict = !failed.iter().any(|&f| f) && faster && closer && q_falls;
    let labels: Vec<String> = counts.iter().map(|c| format!("{c} actuators")).collect();
    let reason = failure_reason(&labels, &outcomes).unwrap_or_else(|| {
        if verdict {
            format!(
                "continuous mesh {} mm/s ({:.0} % of ideal) vs segmented {} mm/s ({:.0} %); Q falls from {:.3} to {:.3}",
                mm(v[last]),
                100.0 * v[last] / ideal[last],
                mm(v[segmented]),
                100.0 * v[segmented] / ideal[segmented],
                q[0],
                q[last]
            )
        } else if !faster {
            "the continuous mesh was not faster than the segmented prototype".into()
        } else if !closer {
            "the continuous mesh was not closer to the analytic ideal".into()
        } else {
            format!("the fitted Q did not fall with actuator density: {}", list(&q, |x| format!("{x:.3}")))
        }
    });
    ctx.prototype_run = Some(outcomes[segmented].clone());
    let fig = "speed_vs_actuators.png";
    figures::xy_stacked(
        &ctx.path(fig),
        "Claim 5: hoop actuators on the prototype mesh (the last point: every ring)",
        "hoop actuators (−)",
        &[
            (
                "steady speed (mm/s)",
                vec![
                    (
                        "simulation".into(),
                        hoops
                            .iter()
                            .zip(&v)
                            .map(|(h, v)| (*h, 1000.0 * v))
                            .collect(),
                        false,
                    ),
                    (
                        "analytic ideal (Q = 0)".into(),
                        hoops
                            .iter()
                            .zip(&ideal)
                            .map(|(h, v)| (*h, 1000.0 * v))
                            .collect(),
                        true,
                    ),
                ],
            ),
            (
                "fitted Q (eq. 12) (−)",
                vec![(
                    "simulation".into(),
                    hoops.iter().zip(&q).map(|(h, q)| (*h, *q)).collect(),
                    false,
                )],
            ),
        ],
    )?;
    let fig = ctx.figure(fig);
    Ok(Claim {
        id: 5,
        title: "The continuous mesh is faster and closer to the ideal; Q falls as actuators get denser".into(),
        scenario: "prototype mesh".into(),
        parameter: "actuation.actuators".into(),
        values: counts.join(", "),
        method: format!(
            "steady speed, analytic ideal V_wave <eps> and fitted Q = <eps> - v / V_wave at each actuator count; segmented = the prototype's {base} actuators, continuous = every ring ({} hoops)",
            hoops[last]
        ),
        criterion: format!(
            "all robots healthy; v(every ring) > v(segmented); |1 - v/v_ideal| smaller for every ring; Q(every ring) < Q(fewest) and Q never rises by more than {Q_RISE_TOLERANCE} from one count to the next"
        ),
        numbers: json!({
            "actuators": counts,
            "hoops": hoops,
            "segmented_index": segmented,
            "speed_m_per_s": v,
            "ideal_speed_m_per_s": ideal,
            "fitted_q": q,
            "failed": failed,
        }),
        headline: format!(
            "speed (mm/s) {} for {} hoops (ideal {}); Q {}",
            list(&v, mm),
            list(&hoops, |h| h.to_string()),
            mm(ideal[last]),
            list(&q, |x| format!("{x:.3}"))
        ),
        verdict,
        reason,
        figures: vec![fig],
    })
}

fn fig13(ctx: &mut Context) -> Result<()> {
    let segmented = Scenario::from_toml_with_overrides(
        SEGMENTED_2D_TOML,
        "segmented_2d.toml",
        &[("solver.warmup_cycles".into(), "1".into())],
    )?;
    let continuous = if ctx.quick() {
        ctx.prototype(&[
            ("actuation.actuators", "every_ring".to_string()),
            ("material.hoop_mass", "0.005".to_string()),
        ])?
    } else {
        Scenario::from_toml_with_overrides(
            CONTINUOUS_TOML,
            "continuous.toml",
            &[("solver.warmup_cycles".into(), "1".into())],
        )?
    };
    let duration = duration_for(std::slice::from_ref(&segmented), 1 + ctx.steady_cycles())?;
    let outcomes = ctx.run_for(&[segmented, continuous], duration)?;
    let seg = outcomes[0].point_fit()?;
    // the continuous mesh's point over the same time span
    let cont = &outcomes[1];
    let t0 = outcomes[0].summary.warmup_cycles as f64 * outcomes[0].summary.cycle_time_s;
    let t1 = t0 + seg.time.last().copied().unwrap_or(0.0);
    let cont_window: Vec<_> = cont
        .samples
        .iter()
        .filter(|s| s.time >= t0 - 1e-9 && s.time <= t1 + 1e-9)
        .collect();
    let cx0 = cont_window.first().map_or(0.0, |s| s.tracked_position[0]);
    let cont_pos: Vec<(f64, f64)> = cont_window
        .iter()
        .map(|s| (s.time - t0, s.tracked_position[0] - cx0))
        .collect();
    let cont_times: Vec<f64> = cont_pos.iter().map(|p| p.0).collect();
    let cont_x: Vec<f64> = cont_pos.iter().map(|p| p.1).collect();
    let cont_vel: Vec<(f64, f64)> = cont_times
        .iter()
        .copied()
        .zip(smoothed_velocity(&cont_times, &cont_x, VELOCITY_WINDOW))
        .collect();
    figures::fig13(
        &ctx.path("fig13_point_kinematics.png"),
        &seg,
        &cont_pos,
        &cont_vel,
    )?;
    ctx.figure("fig13_point_kinematics.png");
    ctx.notes.push(format!(
        "Fig. 13: the tracked point (a bottom vertex at mid length) of segmented_2d.toml over its steady cycles (fitted Q = {:.4}), and of the continuous mesh ({}) over the same times",
        seg.q,
        if ctx.quick() { "the shrunk prototype with every ring actuated" } else { "continuous.toml" }
    ));
    ctx.segmented_run = Some(outcomes[0].clone());
    Ok(())
}

fn claim6(ctx: &mut Context) -> Result<Claim> {
    let mut runs = Vec::new();
    let mut names = Vec::new();
    if let Some(o) = ctx.segmented_run.clone() {
        runs.push(o);
        names.push("segmented_2d".to_string());
    }
    if let Some(o) = ctx.prototype_run.clone() {
        runs.push(o);
        names.push(format!("prototype ({} actuators)", ctx.base_actuators()));
    }
    let fits = runs
        .iter()
        .map(Outcome::point_fit)
        .collect::<Result<Vec<_>>>()?;
    let v = speeds(&runs);
    let quillin: Vec<f64> = fits.iter().map(|f| f.quillin_speed).collect();
    let eq12: Vec<f64> = fits.iter().map(|f| f.eq12_speed).collect();
    let q: Vec<f64> = fits.iter().map(|f| f.q).collect();
    let rms_fit: Vec<f64> = fits.iter().map(|f| f.rms_fit).collect();
    let rms_ideal: Vec<f64> = fits.iter().map(|f| f.rms_ideal).collect();
    let failed = failed(&runs);
    let over = (0..runs.len()).all(|i| quillin[i] >= (1.0 + QUILLIN_OVERESTIMATE) * v[i]);
    let fits_speed = (0..runs.len()).all(|i| (eq12[i] / v[i] - 1.0).abs() <= EQ12_TOLERANCE);
    let fits_path = (0..runs.len()).all(|i| rms_fit[i] < rms_ideal[i]);
    let verdict = !runs.is_empty() && !failed.iter().any(|&f| f) && over && fits_speed && fits_path;
    let reason = failure_reason(&names, &runs).unwrap_or_else(|| {
        if verdict {
            format!(
                "Quillin's no-slip model gives {} mm/s against measured {} mm/s; eq. (12) with the fitted Q gives {} mm/s",
                list(&quillin, mm),
                list(&v, mm),
                list(&eq12, mm)
            )
        } else if !over {
            "Quillin's no-slip model did not overestimate the speed by the margin".into()
        } else if !fits_speed {
            "eq. (12) with Q fitted to the tracked point missed the centre of mass's speed".into()
        } else {
            "eq. (12) with the fitted Q did not follow the point's path better than Q = 0".into()
        }
    });
    Ok(Claim {
        id: 6,
        title: "Quillin's model with the designed stride overestimates the segmented robot; eq. (12) with the fitted Q fits it".into(),
        scenario: names.join("; "),
        parameter: "(model compared)".into(),
        values: "Quillin (eq. 1) with stride lambda <eps>; eq. (12) with Q fitted to the tracked point".into(),
        method: "the tracked point's path over the steady cycles fitted by least squares with eq. (12) (Q and an offset); Quillin's speed = designed stride / cycle time; both against the centre of mass's measured speed".into(),
        criterion: format!(
            "all robots healthy; for every robot: v_Quillin >= (1 + {QUILLIN_OVERESTIMATE}) v; |v_eq12 / v - 1| <= {EQ12_TOLERANCE}; RMS path error of eq. (12) < that of Q = 0"
        ),
        numbers: json!({
            "robot": names,
            "speed_m_per_s": v,
            "quillin_speed_m_per_s": quillin,
            "eq12_speed_m_per_s": eq12,
            "fitted_q": q,
            "rms_eq12_m": rms_fit,
            "rms_q0_m": rms_ideal,
            "failed": failed,
        }),
        headline: format!(
            "measured {} mm/s; Quillin {} mm/s; eq. (12) {} mm/s (Q {})",
            list(&v, mm),
            list(&quillin, mm),
            list(&eq12, mm),
            list(&q, |x| format!("{x:.3}"))
        ),
        verdict,
        reason,
        figures: vec!["fig13_point_kinematics.png".into()],
    })
}

fn claim7(ctx: &mut Context) -> Result<Claim> {
    let n = ctx.base_actuators();
    // the actuators farthest along the body (the paper: "the most distant
    // actuators" slip out of the cam first), taken at the head end
    let sets: Vec<Vec<usize>> = (0..=3).map(|k| ((n - k)..n).collect()).collect();
    let scenarios = sets
        .iter()
        .map(|s| ctx.prototype(&[("actuation.failed_actuators", format!("{s:?}"))]))
        .collect::<Result<Vec<_>>>()?;
    let outcomes = ctx.run(&scenarios)?;
    let v = speeds(&outcomes);
    let failed = failed(&outcomes);
    let forward = v.iter().all(|&x| x > 0.0);
    let slower = v[1..].iter().all(|&x| x < v[0]);
    let verdict = !failed.iter().any(|&f| f) && forward && slower;
    let labels: Vec<String> = sets.iter().map(|s| format!("failed {s:?}")).collect();
    let reason = failure_reason(&labels, &outcomes).unwrap_or_else(|| match (forward, slower) {
        (true, true) => format!(
            "still forward with 1-3 failed, slower: {} mm/s",
            list(&v, mm)
        ),
        (false, _) => "a robot with failed actuators did not move forward".into(),
        (true, false) => "a robot with failed actuators was not slower than the intact one".into(),
    });
    let fig = "speed_vs_failed.png";
    let k: Vec<f64> = (0..=3).map(|k| k as f64).collect();
    figures::xy_stacked(
        &ctx.path(fig),
        "Claim 7: failed actuators (the ones at the head end)",
        "failed actuators (−)",
        &[(
            "steady speed (mm/s)",
            vec![(
                "simulation".into(),
                k.iter().zip(&v).map(|(k, v)| (*k, 1000.0 * v)).collect(),
                false,
            )],
        )],
    )?;
    let fig = ctx.figure(fig);
    Ok(Claim {
        id: 7,
        title: "With failed actuators the robot still moves forward, more slowly".into(),
        scenario: format!("prototype ({n} actuators)"),
        parameter: "actuation.failed_actuators".into(),
        values: sets.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>().join(", "),
        method: "steady speed with 0 to 3 slack actuators (0-based, tail to head)".into(),
        criterion: "all robots healthy; every speed > 0; every robot with failed actuators slower than the intact one".into(),
        numbers: json!({
            "failed_actuators": sets,
            "speed_m_per_s": v,
            "failed": failed,
        }),
        headline: format!("speed (mm/s) with 0, 1, 2, 3 failed: {}", list(&v, mm)),
        verdict,
        reason,
        figures: vec![fig],
    })
}

fn claim8(ctx: &mut Context) -> Result<Claim> {
    let origin = "assets/scenarios/sma_1cm.toml";
    // Quick mode runs the worm as it is: it is small (588 nodes, ~6 s of
    // CPU for its 8 s), and a coarser mesh is another robot: at 8 strands
    // per family the hydrostat hardly crawls (-0.0011 body lengths per
    // cycle against 0.0075 at its 12).
    let overrides = [("solver.warmup_cycles".to_string(), "1".to_string())];
    // the overrides go into the text, so the scaled copies inherit them
    let mut table: toml::Table =
        toml::from_str(SMA_1CM_TOML).map_err(|e| crate::Error::ScenarioSyntax {
            location: format!("{origin}: "),
            message: e.message().to_string(),
        })?;
    for (k, v) in &overrides {
        crate::scenario::set_dotted(&mut table, k, crate::scenario::parse_value(k, v)?)?;
    }
    let small_text = toml::to_string(&table).map_err(|e| crate::Error::InvalidScenario {
        location: format!("{origin}: "),
        key: "(overrides)".into(),
        value: String::new(),
        reason: e.to_string(),
    })?;
    let small = Scenario::from_toml_str(&small_text, origin)?;
    let diameter = 2.0 * small.geometry.rest_radius;
    let factor = 0.25 / diameter;
    let elastic = scale_scenario(&small_text, origin, factor, Similarity::Elastic)?;
    let same = scale_scenario(&small_text, origin, factor, Similarity::SameMaterial)?;
    let describe = |keys: &[(String, f64)]| {
        keys.iter()
            .map(|(k, e)| format!("{k} (s^{e})"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    ctx.notes.push(format!(
        "claim 8: sma_1cm.toml scaled by s = {factor:.4} to 25 cm with elastic similarity: {}; the same-material copy (reported beside it): {}",
        describe(&elastic.scaled_keys),
        describe(&same.scaled_keys)
    ));
    let scenarios = [
        small.clone(),
        elastic.scenario.clone(),
        same.scenario.clone(),
    ];
    let outcomes = ctx.run(&scenarios)?;
    let bl_all: Vec<f64> = outcomes
        .iter()
        .map(|o| o.summary.body_lengths_per_cycle)
        .collect();
    let contact: Vec<f64> = outcomes
        .iter()
        .map(|o| o.summary.contact_fraction)
        .collect();
    let v_all = speeds(&outcomes);
    let failed_all = failed(&outcomes);
    let bl = bl_all[0..2].to_vec();
    let failed = failed_all[0..2].to_vec();
    let diameters = [diameter, 2.0 * elastic.scenario.geometry.rest_radius];
    let substeps = [
        small.solver.substep,
        elastic.scenario.solver.substep,
        same.scenario.solver.substep,
    ];
    let moving = bl.iter().all(|&b| b > 0.0);
    let ratio = bl[0] / bl[1];
    let agree = moving && (ratio - 1.0).abs() <= SCALE_TOLERANCE;
    let verdict = !failed.iter().any(|&f| f) && agree;
    let same_note = match &outcomes[2].summary.failure {
        Some(f) => format!(
            "the same-material 25 cm copy failed its health check ({})",
            f.check
        ),
        None => format!(
            "the same-material 25 cm copy moves {:.4} body lengths per cycle",
            bl_all[2]
        ),
    };
    let labels = vec!["1 cm worm".to_string(), "25 cm elastic copy".to_string()];
    let reason = failure_reason(&labels, &outcomes[0..2]).unwrap_or_else(|| {
        if verdict {
            format!(
                "{:.4} vs {:.4} body lengths per cycle ({:+.1} %) with the mesh's stiffness scaled with its size; {same_note}",
                bl[0],
                bl[1],
                100.0 * (ratio - 1.0)
            )
        } else if !moving {
            format!("a robot did not move forward; {same_note}")
        } else {
            format!(
                "{:.4} vs {:.4} body lengths per cycle differ by {:+.1} %; {same_note}",
                bl[0],
                bl[1],
                100.0 * (ratio - 1.0)
            )
        }
    });
    Ok(Claim {
        id: 8,
        title: "Kinematics are scale invariant: 1 cm and 25 cm robots move the same body lengths per cycle".into(),
        scenario: format!("{origin} and its copy scaled x{factor:.1}"),
        parameter: "scale (every length)".into(),
        values: format!("diameter {} m, {} m", diameters[0], diameters[1]),
        method: "body lengths per cycle of the centre of mass over the steady cycles; same angle, waves, contraction and cycle time; the 25 cm copy elastically similar (lengths x s, masses x s^3, Young's modulus x s, springs x s^2, substep x sqrt(s)); a same-material copy (modulus kept, springs x s) is reported beside it".into(),
        criterion: format!(
            "the 1 cm worm and its elastically similar 25 cm copy healthy and moving forward; their body lengths per cycle within {:.0} % of each other",
            100.0 * SCALE_TOLERANCE
        ),
        numbers: json!({
            "diameter_m": diameters,
            "scale_factor": factor,
            "body_lengths_per_cycle": bl,
            "speed_m_per_s": v_all[0..2].to_vec(),
            "contact_fraction": contact[0..2].to_vec(),
            "failed": failed,
            "same_material_body_lengths_per_cycle": bl_all[2],
            "same_material_contact_fraction": contact[2],
            "same_material_failed": failed_all[2],
            "substep_s": substeps,
        }),
        headline: format!(
            "body lengths per cycle: 1 cm {:.4}, 25 cm (stiffness scaled) {:.4}, 25 cm (same material) {}",
            bl[0],
            bl[1],
            if failed_all[2] { "failed".to_string() } else { format!("{:.4}", bl_all[2]) }
        ),
        verdict,
        reason,
        figures: vec![],
    })
}

fn claim9(ctx: &mut Context) -> Result<Claim> {
    let alphas = [40.0, 50.0, 60.0, 70.0, 80.0];
    let scenarios = alphas
        .iter()
        .map(|a| ctx.prototype(&[("geometry.alpha_deg", a.to_string())]))
        .collect::<Result<Vec<_>>>()?;
    let outcomes = ctx.run(&scenarios)?;
    let tension: Vec<f64> = outcomes
        .iter()
        .map(|o| o.summary.peak_cable_tension_n)
        .collect();
    let pick = |a: f64| ctx.strain_points.iter().find(|p| p.alpha_deg == a).copied();
    let points: Vec<StrainPoint> = alphas.iter().filter_map(|&a| pick(a)).collect();
    let strain_sim: Vec<f64> = points.iter().map(|p| p.simulated).collect();
    let strain_eq8: Vec<f64> = points.iter().map(|p| p.analytic).collect();
    let failed = failed(&outcomes);
    let strain_falls = strain_sim.len() == alphas.len() && decreasing(&strain_sim);
    let tension_falls = tension[0] > tension[tension.len() - 1]
        && tension
            .windows(2)
            .all(|w| w[1] <= (1.0 + TENSION_RISE_TOLERANCE) * w[0]);
    let verdict = !failed.iter().any(|&f| f) && strain_falls && tension_falls;
    let labels: Vec<String> = alphas.iter().map(|a| format!("alpha {a} deg")).collect();
    let reason =
        failure_reason(&labels, &outcomes).unwrap_or_else(|| match (strain_falls, tension_falls) {
            (true, true) => format!(
                "alpha {} -> {} deg: strain {:.3} -> {:.3}, peak tension {:.1} -> {:.1} N",
                alphas[0], alphas[4], strain_sim[0], strain_sim[4], tension[0], tension[4]
            ),
            (false, _) => "the simulated strain did not fall with every wider angle".into(),
            (true, false) => format!(
                "strain falls with alpha but the peak cable tension does not ({} N)",
                list(&tension, |t| format!("{t:.1}"))
            ),
        });
    let fig = "tension_vs_alpha.png";
    figures::xy_stacked(
        &ctx.path(fig),
        "Claim 9: initial angle α — strain and cable tension",
        "initial vertex angle α (deg)",
        &[
            (
                "axial strain at c/d = 0.15 (−)",
                vec![
                    (
                        "simulated mesh (quasi-static)".into(),
                        alphas
                            .iter()
                            .zip(&strain_sim)
                            .map(|(a, s)| (*a, *s))
                            .collect(),
                        false,
                    ),
                    (
                        "eq. (8)".into(),
                        alphas
                            .iter()
                            .zip(&strain_eq8)
                            .map(|(a, s)| (*a, *s))
                            .collect(),
                        true,
                    ),
                ],
            ),
            (
                "peak cable tension, crawling (N)",
                vec![(
                    "simulation".into(),
                    alphas.iter().zip(&tension).map(|(a, t)| (*a, *t)).collect(),
                    false,
                )],
            ),
        ],
    )?;
    let fig = ctx.figure(fig);
    Ok(Claim {
        id: 9,
        title: "Small initial angles give more strain but need more hoop tension".into(),
        scenario: "prototype (tension); free mesh at c/d = 0.15 (strain, Fig. 12)".into(),
        parameter: "geometry.alpha_deg".into(),
        values: list(&alphas, |a| a.to_string()),
        method: "quasi-static strain of a free mesh contracted to c/d = 0.15 (Fig. 12's points) and the peak cable tension of the crawling prototype at each angle".into(),
        criterion: format!(
            "all robots healthy; simulated strain strictly decreasing in alpha; peak tension at the smallest angle > at the widest, never rising by more than {:.0} % from one angle to the next",
            100.0 * TENSION_RISE_TOLERANCE
        ),
        numbers: json!({
            "alpha_deg": alphas,
            "strain_simulated": strain_sim,
            "strain_eq8": strain_eq8,
            "peak_tension_n": tension,
            "failed": failed,
        }),
        headline: format!(
            "alpha {} deg: strain {}; peak tension {} N",
            list(&alphas, |a| a.to_string()),
            list(&strain_sim, |s| format!("{s:.3}")),
            list(&tension, |t| format!("{t:.1}"))
        ),
        verdict,
        reason,
        figures: vec![fig, "fig12_strain_vs_alpha.png".into()],
    })
}
