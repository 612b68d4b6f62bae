//! The substep a model needs (`solver.substep = "auto"`, docs/physics.md
//! "Choosing the substep").
//!
//! Each compliant constraint `k` (compliance `alpha_k`, gradient `grad C_k`)
//! is a spring of stiffness `1 / alpha_k` on the nodes it moves, with the
//! angular frequency `omega_k = sqrt(sum_i w_i |grad_i C_k|^2 / alpha_k)`
//! (`w_i` the inverse masses, the gradients at the rest positions). XPBD
//! with a few Gauss-Seidel sweeps resolves a set only while `omega h` stays
//! below about one: at `omega h` ~ 1 the time-scaled compliance
//! `alpha / h^2` is no larger than the inverse mass and the sweeps leave the
//! set soft (docs/physics.md "Bending: more sweeps"). So the rule is
//! `h <= C / omega_max` over the elastic sets (strand and ring bending,
//! return springs, hoops with a spring), with `C` measured on the shipped
//! scenarios ([`OMEGA_H`]), and never above [`MAX_AUTO_SUBSTEP`] (the
//! rigid sets: strand stretch, cables, contact, volume, are solved per
//! substep, and the strand strain they leave falls like `h^2`; see the
//! docs for the figures). The frame must hold a whole number of substeps,
//! so the chosen `h` is `frame_dt / ceil(frame_dt / h_bound)`.
//!
//! Where the bound is the cap, `solver.strand_passes = "auto"` adds one
//! strand solve and hoop projection after the hoops
//! ([`auto_strand_passes`], src/cpu/repass.rs): there the rigid cables'
//! pull after the strands' solve sets the error, not bending.
//!
//! A longitudinal cable (`control.cables`) is rigid: pulling at full
//! stroke it leaves the most strain of the rigid sets, so a robot with
//! cables has its own cap, [`MAX_AUTO_SUBSTEP_CABLES`].
//!
//! Strand stretch is left out of `omega_max`: its chains are solved
//! directly (src/cpu/stretch.rs), as stiff as they are. Volume chambers are
//! left out too: one chamber is one constraint solved in one step, as near
//! rigid as water is.

use crate::model::{Model, RobotInfo};
use glam::Vec3;

/// `omega_max h` at the auto substep. Measured (docs/physics.md "Choosing
/// the substep"): at `omega h` = 1.0 the prototype's speed is within 1 % of
/// its h -> 0 limit and its largest strand strain below 0.5 %.
pub const OMEGA_H: f64 = 0.75;

/// The largest substep "auto" chooses, s, however soft the mesh. The rigid
/// sets (cables, contact) move strand nodes after the strands' own solve,
/// and the strain this leaves falls like `h^2`, whatever the bending: the
/// prototype with one segment per bar (omega h = 0.56 at 2.5e-4 s) strains
/// its strands by 2.1 % at 2.5e-4 s, and the planar chain converges to
/// 0.3 % in speed with 0.06 % strain at 1e-4 s (docs/physics.md "Choosing
/// the substep").
pub const MAX_AUTO_SUBSTEP: f64 = 1e-4;

/// The largest substep "auto" chooses for a robot with longitudinal cables
/// (`control.cables`), s. A cable pulling at full stroke is rigid and
/// projected after the strands' solve; the strand strain it leaves falls
/// like `h^1.5..2`. Measured on the small robot of tests/steering.rs (one
/// segment per bar, its cable pulling with 70-80 N, 22 s, December 2026,
/// with the bend sweeps' multipliers accumulated): max strand strain 2.0 %,
/// 0.56 %, 0.22 %, 0.14 % at 1e-4, 5e-5, 2.5e-5, 1.25e-5 s; this cap is the
/// first below the rule's 0.5 % (docs/control.md, "Steering with cables").
pub const MAX_AUTO_SUBSTEP_CABLES: f64 = 2.5e-5;

/// `omega_max h` at the auto substep of a hydrostat (a body with volume
/// chambers). The fluid is as near rigid as water (its own `omega h` is
/// ~100 at any usable step, so it is solved as a rigid constraint): it
/// holds each cross-section, and what the chamber's one-step projection
/// pushes into the skin the strands and bending take up only in later
/// substeps. Measured on `sma_1cm` (docs/physics.md "Choosing the
/// substep"): it overstretches its strands (5 %) at `omega h` = 1.0 and
/// converges at 0.44.
pub const OMEGA_H_HYDROSTAT: f64 = 0.2;

/// The stiffest mode of each elastic constraint set of one robot, rad/s
/// (0 where the robot has none).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StiffestModes {
    /// Strand and ring bending (sagitta triples).
    pub bend: f64,
    /// Return springs and contractile ring bands.
    pub springs: f64,
    /// Hoop actuators with a spring (SMA coils); cables are rigid.
    pub hoops: f64,
    /// Volume chambers (the fluid's bulk modulus against the skin's nodes);
    /// reported, not in the rule (see [`OMEGA_H_HYDROSTAT`]).
    pub volume: f64,
    /// Longitudinal cables (`control.cables`): rigid, not a mode; they
    /// lower the cap to [`MAX_AUTO_SUBSTEP_CABLES`].
    pub cables: u32,
}

impl StiffestModes {
    /// The largest of the sets, rad/s, and the set's name.
    pub fn max(&self) -> (f64, &'static str) {
        [
            (self.bend, "bending"),
            (self.springs, "return springs"),
            (self.hoops, "hoop springs"),
        ]
        .into_iter()
        .fold((0.0, "none"), |best, m| if m.0 > best.0 { m } else { best })
    }
}

/// The substep "auto" chose and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SubstepChoice {
    /// The substep, s (a whole fraction of the frame).
    pub seconds: f64,
    /// The rule's bound before it is fitted to the frame, s.
    pub bound: f64,
    /// True when the scenario asked for "auto".
    pub auto: bool,
    /// The stiffest modes the bound comes from.
    pub modes: StiffestModes,
    /// The f32 precision floor, s ([`precision_floor`]; `None` without
    /// gravity or strands): a finer substep loses gravity to round-off.
    pub floor: Option<f64>,
    /// One line: the substep and where it comes from.
    pub reason: String,
}

/// Substeps per frame of substep `h` in a frame of `frame_dt` s: the
/// nearest whole number, at least 1 (an auto substep is already a whole
/// fraction of the frame; an explicit one is rounded to one).
pub fn substeps_per_frame(frame_dt: f64, h: f64) -> u32 {
    (frame_dt / h).round().max(1.0) as u32
}

impl SubstepChoice {
    /// Substeps per frame of this substep in a frame of `frame_dt` s.
    pub fn substeps_per_frame(&self, frame_dt: f64) -> u32 {
        substeps_per_frame(frame_dt, self.seconds)
    }

    /// One warning line when the substep is below the f32 precision floor
    /// ([`precision_floor`]), or when an explicit one is coarser than the
    /// rule's bound, naming the bound and the error to expect there.
    pub fn warning(&self) -> Option<String> {
        if let Some(floor) = self.floor.filter(|&f| self.seconds < f) {
            return Some(format!(
                "warning: solver.substep = {:e} s is below the f32 precision floor {floor:.3e} s \
                 (gravity's fall in one substep, g h^2, is smaller than the rounding of the \
                 longest strand segment): light contacts then slip on round-off and the speed \
                 drifts low (docs/physics.md \"The precision floor\")",
                self.seconds
            ));
        }
        if self.auto || self.seconds <= self.bound * (1.0 + 1e-9) {
            return None;
        }
        let ratio = self.seconds / self.bound;
        Some(format!(
            "warning: solver.substep = {:e} s is coarser than the accuracy bound {:.3e} s \
             ({}); expect the speed and tensions to be off by more than 1 % (about {:.0} % at \
             {:.1}x the bound; the error grows like h^2)",
            self.seconds,
            self.bound,
            self.modes_text(),
            (ratio * ratio).min(100.0),
            ratio
        ))
    }

    fn modes_text(&self) -> String {
        let (omega, set) = self.modes.max();
        let omega_h = self.modes.omega_h();
        let hydrostat = if self.modes.volume > 0.0 {
            ", a hydrostat"
        } else {
            ""
        };
        let cap = self.modes.cap();
        if omega * cap <= omega_h {
            if self.modes.cables > 0 {
                format!("the largest auto substep of a robot with longitudinal cables, {cap:e} s")
            } else {
                format!("the largest auto substep, {cap:e} s")
            }
        } else {
            format!("{set} omega_max = {omega:.4e} rad/s, omega h <= {omega_h}{hydrostat}")
        }
    }
}

/// The stiffest modes of robot `robot` of `model`.
pub fn stiffest_modes(model: &Model, robot: &RobotInfo) -> StiffestModes {
    let nodes = robot.nodes();
    let inside = |i: u32| nodes.contains(&(i as usize));
    let w = |i: u32| f64::from(model.inv_mass[i as usize]);
    let x = |i: u32| Vec3::from(model.rest_position[i as usize]);
    let omega = |w_eff: f64, compliance: f32| {
        if compliance > 0.0 && w_eff > 0.0 {
            (w_eff / f64::from(compliance)).sqrt()
        } else {
            0.0
        }
    };
    let mut modes = StiffestModes::default();
    for b in model.bend.iter().filter(|b| inside(b.b)) {
        // C = |x_b - (x_a + x_c) / 2| - s0: gradient n at b, -n / 2 at a and c.
        let w_eff = w(b.b) + 0.25 * (w(b.a) + w(b.c));
        modes.bend = modes.bend.max(omega(w_eff, b.compliance));
    }
    for s in model.springs.iter().filter(|s| inside(s.a)) {
        modes.springs = modes.springs.max(omega(w(s.a) + w(s.b), s.compliance));
    }
    for hoop in &model.hoops[robot.hoops.start as usize..robot.hoops.end as usize] {
        if hoop.compliance <= 0.0 {
            continue;
        }
        // C = path length - target: node i's gradient is t_{i-1} - t_i
        // (unit tangents of the path's segments on either side).
        let path =
            &model.hoop_nodes[hoop.path_start as usize..(hoop.path_start + hoop.path_len) as usize];
        let n = path.len();
        let segments = if hoop.closed { n } else { n - 1 };
        let tangent = |k: usize| (x(path[(k + 1) % n]) - x(path[k])).normalize_or_zero();
        let mut w_eff = 0.0;
        for (i, &node) in path.iter().enumerate() {
            let before = if i > 0 || hoop.closed {
                tangent((i + n - 1) % n)
            } else {
                Vec3::ZERO
            };
            let after = if i < segments { tangent(i) } else { Vec3::ZERO };
            w_eff += w(node) * f64::from((before - after).length_squared());
        }
        modes.hoops = modes.hoops.max(omega(w_eff, hoop.compliance));
    }
    for chamber in &model.chambers[robot.chambers.start as usize..robot.chambers.end as usize] {
        let w_eff = volume_gradient_weight(robot, chamber, &x, &w);
        modes.volume = modes.volume.max(omega(w_eff, chamber.compliance));
    }
    modes.cables = robot.cable_count() as u32;
    modes
}

/// `sum_j w_j |grad_j V|^2` of a chamber at rest, with the volume's
/// gradient of src/cpu/volume.rs (the trapezoid tube through its rings).
fn volume_gradient_weight(
    robot: &RobotInfo,
    chamber: &crate::model::VolumeChamber,
    x: &dyn Fn(u32) -> Vec3,
    w: &dyn Fn(u32) -> f64,
) -> f64 {
    let rings = &robot.rings[chamber.first_ring as usize..=chamber.last_ring as usize];
    let area = |ring: &[u32]| -> f64 {
        let n = ring.len();
        let o = x(ring[0]);
        let mut twice = 0.0;
        for j in 1..n.saturating_sub(1) {
            let q = x(ring[j]) - o;
            let r = x(ring[j + 1]) - o;
            twice += f64::from(q.y * r.z - r.y * q.z);
        }
        0.5 * twice
    };
    let gap = |a: &[u32], b: &[u32]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(&p, &q)| f64::from(x(q).x - x(p).x))
            .sum::<f64>()
            / a.len() as f64
    };
    let areas: Vec<f64> = rings.iter().map(|r| area(r)).collect();
    let gaps: Vec<f64> = rings.windows(2).map(|p| gap(&p[0], &p[1])).collect();
    let last = rings.len() - 1;
    let mut total = 0.0;
    for (i, ring) in rings.iter().enumerate() {
        let n = ring.len();
        let before = if i > 0 {
            (areas[i - 1] + areas[i]) / 2.0
        } else {
            0.0
        };
        let after = if i < last {
            (areas[i] + areas[i + 1]) / 2.0
        } else {
            0.0
        };
        let gx = (before - after) / n as f64;
        let share =
            (if i > 0 { gaps[i - 1] } else { 0.0 } + if i < last { gaps[i] } else { 0.0 }) / 2.0;
        for j in 0..n {
            let prev = x(ring[(j + n - 1) % n]);
            let next = x(ring[(j + 1) % n]);
            let gy = share * f64::from(next.z - prev.z) / 2.0;
            let gz = share * f64::from(prev.y - next.y) / 2.0;
            total += w(ring[j]) * (gx * gx + gy * gy + gz * gz);
        }
    }
    total
}

impl StiffestModes {
    /// The rule's `omega_max h`: [`OMEGA_H`], or [`OMEGA_H_HYDROSTAT`] for
    /// a body with volume chambers.
    pub fn omega_h(&self) -> f64 {
        if self.volume > 0.0 {
            OMEGA_H_HYDROSTAT
        } else {
            OMEGA_H
        }
    }

    /// The largest substep the rule allows, s: [`MAX_AUTO_SUBSTEP`], or
    /// [`MAX_AUTO_SUBSTEP_CABLES`] with longitudinal cables.
    pub fn cap(&self) -> f64 {
        if self.cables > 0 {
            MAX_AUTO_SUBSTEP_CABLES
        } else {
            MAX_AUTO_SUBSTEP
        }
    }
}

/// The f32 precision floor of robot `robot`'s substep, s:
/// `sqrt(L_max eps / (2 g))`, where gravity's fall in one substep,
/// `g h^2`, equals the rounding of the longest strand segment's length
/// `L_max` in f32 (half an ulp, `L_max eps / 2`, `eps` = 2^-23). Every
/// constraint sees `|x_a - x_b|` rounded to that; below the floor the
/// weight a node carries in one substep is smaller than the noise of its
/// strands' corrections, friction loses the lightly loaded contacts to
/// round-off, and the speed drifts low as the substep falls (measured on
/// sma_1cm and on the prototype with one segment per bar, docs/physics.md
/// "The precision floor"). `None` without gravity or strands.
pub fn precision_floor(model: &Model, robot: &RobotInfo) -> Option<f64> {
    let g = f64::from(Vec3::from(robot.params.gravity).length());
    let nodes = robot.nodes();
    let longest = model
        .stretch
        .iter()
        .filter(|c| nodes.contains(&(c.a as usize)))
        .map(|c| f64::from(c.rest_length))
        .fold(0.0, f64::max);
    (g > 0.0 && longest > 0.0).then(|| (longest * f64::from(f32::EPSILON) / (2.0 * g)).sqrt())
}

/// `solver.strand_passes = "auto"` for robot `robot` of `model`: one
/// pass ([`crate::cpu::repass`]) where its auto substep is the cap
/// [`MAX_AUTO_SUBSTEP`] (a mesh soft enough that bending does not set the
/// step: there the rigid cables' pull after the strands' solve, not
/// bending, sets the error: one segment per bar's peak tension is 3.8 %
/// low at 1e-4 s without it, 0.5 % with it, docs/physics.md "Choosing the
/// substep"), else none. It depends on the mesh only, not on the substep
/// a run uses, so that `converge`'s finer runs solve the same stages.
/// Robots with longitudinal cables have their own, smaller cap and no
/// pass; a robot without hoops has nothing to pass again.
pub fn auto_strand_passes(model: &Model, robot: &RobotInfo) -> u32 {
    let modes = stiffest_modes(model, robot);
    let hoops = robot.hoops.end > robot.hoops.start;
    if hoops && modes.cables == 0 && bound(&modes) >= MAX_AUTO_SUBSTEP {
        1
    } else {
        0
    }
}

/// `"; N strand pass(es) after the hoops"` where a robot of `model` has
/// any (`solver.strand_passes`), else nothing.
fn passes_text(model: &Model) -> String {
    match model.robots.iter().map(|r| r.params.strand_passes).max() {
        Some(1) => "; one strand pass after the hoops".to_string(),
        Some(n) if n > 1 => format!("; {n} strand passes after the hoops"),
        _ => String::new(),
    }
}

/// The rule's substep bound for one robot, s.
pub fn bound(modes: &StiffestModes) -> f64 {
    let (omega, _) = modes.max();
    if omega > 0.0 {
        (modes.omega_h() / omega).min(modes.cap())
    } else {
        modes.cap()
    }
}

/// The substep for a one-robot `model` sampled every `frame_dt` seconds:
/// `explicit` if given (with the bound, for the warning), else the rule's
/// bound fitted to a whole number of substeps per frame.
pub fn choose(model: &Model, frame_dt: f64, explicit: Option<f64>) -> SubstepChoice {
    let modes = model.robots.iter().map(|r| stiffest_modes(model, r)).fold(
        StiffestModes::default(),
        |a, b| StiffestModes {
            bend: a.bend.max(b.bend),
            springs: a.springs.max(b.springs),
            hoops: a.hoops.max(b.hoops),
            volume: a.volume.max(b.volume),
            cables: a.cables.max(b.cables),
        },
    );
    let h_bound = bound(&modes);
    let floor = model
        .robots
        .iter()
        .filter_map(|r| precision_floor(model, r))
        .reduce(f64::max);
    let mut choice = SubstepChoice {
        seconds: h_bound,
        bound: h_bound,
        auto: explicit.is_none(),
        modes,
        floor,
        reason: String::new(),
    };
    match explicit {
        Some(h) => {
            choice.seconds = h;
            choice.reason = format!(
                "substep {h:e} s (set in the scenario; the accuracy bound is {h_bound:.3e} s{})",
                passes_text(model)
            );
        }
        None => {
            let per_frame = (frame_dt / h_bound * (1.0 - 1e-12)).ceil().max(1.0);
            choice.seconds = frame_dt / per_frame;
            choice.reason = format!(
                "substep {:.4e} s = frame_dt / {per_frame} (auto: {}{})",
                choice.seconds,
                choice.modes_text(),
                passes_text(model)
            );
        }
    }
    choice
}
