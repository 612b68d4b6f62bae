//! The sections of a scenario file, `[geometry]` to `[solver]`, with their
//! defaults. Ranges and reasons of every key are in [`super::keys::KEYS`].

use super::choices::{
    ActuatorCount, BodyKind, ControllerKind, Direction, HeadingSensor, HoopModeKind, WaveformKind,
};
use serde::{Deserialize, Serialize};

/// `[geometry]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// `braided_cylinder` or `planar_chain`.
    pub kind: BodyKind,
    /// Rest (maximum) radius, m (cylinder).
    #[serde(default = "d_rest_radius")]
    pub rest_radius: f64,
    /// Body length, m (cylinder).
    #[serde(default = "d_length")]
    pub length: f64,
    /// Strands per helix family (cylinder).
    #[serde(default = "d_strands")]
    pub strands_per_family: usize,
    /// Vertex angle alpha at the ends of d, degrees.
    pub alpha_deg: f64,
    /// Pieces each bar between crossings is split into.
    #[serde(default = "d_segments")]
    pub segments_per_bar: usize,
    /// Cells in the chain (planar chain).
    #[serde(default = "d_cells")]
    pub cells: usize,
    /// Actuated diagonal of a chain cell, m (planar chain).
    #[serde(default = "d_chain_d")]
    pub d: f64,
}

fn d_rest_radius() -> f64 {
    0.125
}
fn d_length() -> f64 {
    0.6
}
fn d_strands() -> usize {
    16
}
fn d_segments() -> usize {
    2
}
fn d_cells() -> usize {
    10
}
fn d_chain_d() -> f64 {
    0.25
}

/// `[material]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    /// Strand radius, m (also the contact radius).
    pub strand_radius: f64,
    /// Strand linear density, kg/m.
    pub linear_density: f64,
    /// Young's modulus of the strands, Pa.
    pub youngs_modulus: f64,
    /// Factor on the strand bending stiffness E I.
    #[serde(default = "one")]
    pub bend_stiffness_scale: f64,
    /// Return-spring stiffness per spring, N/m (0 = none).
    #[serde(default)]
    pub spring_stiffness: f64,
    /// Pre-strain of the return springs: their rest length is the rest gap
    /// divided by `1 + spring_preload`, so they pull the mesh shorter and
    /// wider (presses a robot against a pipe wall); 0 = slack at rest.
    #[serde(default)]
    pub spring_preload: f64,
    /// Stiffness of the contractile bands around every ring, N/m per band
    /// (between neighbouring crossings; tension-only, rest length the fully
    /// contracted chord `d (1 - c_max)`): the contractile mesh that
    /// hydraulic hoops push against. 0 = none.
    #[serde(default)]
    pub ring_spring_stiffness: f64,
    /// Hardware mass per hoop, kg.
    #[serde(default)]
    pub hoop_mass: f64,
    /// Head mass, kg.
    #[serde(default)]
    pub head_mass: f64,
    /// Tail mass, kg.
    #[serde(default)]
    pub tail_mass: f64,
}

fn one() -> f64 {
    1.0
}

/// `[actuation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuation {
    /// Number of hoop actuators, or `"every_ring"`.
    pub actuators: ActuatorCount,
    /// Explicit actuator rings (tail = 0); overrides `actuators` when set.
    #[serde(default)]
    pub actuator_rings: Vec<usize>,
    /// Actuators (0-based, tail to head) that stay slack.
    #[serde(default)]
    pub failed_actuators: Vec<usize>,
    /// Waves on the body.
    pub waves: f64,
    /// Wave speed, m/s (give this or `frequency`).
    #[serde(default)]
    pub wave_speed: Option<f64>,
    /// Wave frequency, Hz (give this or `wave_speed`).
    #[serde(default)]
    pub frequency: Option<f64>,
    /// `head_to_tail` (robot crawls forward, +x) or `tail_to_head`.
    #[serde(default)]
    pub direction: Direction,
    /// `cam`, `sine` or `table`.
    #[serde(default)]
    pub waveform: WaveformKind,
    /// Cam arm ratio b / a in (0, 1).
    #[serde(default = "d_arm_ratio")]
    pub cam_arm_ratio: f64,
    /// Samples of a `table` waveform over one cycle, each in [0, 1].
    #[serde(default)]
    pub waveform_table: Vec<f64>,
    /// Maximum contraction per cell, c / d, in [0, 1).
    pub c_max: f64,
    /// `pull` (cables, the prototype) or `push` (hydraulic hoops that
    /// expand against a contractile mesh).
    #[serde(default)]
    pub hoop_mode: HoopModeKind,
    /// First-order response time of the actuators, s (SMA coils); 0 = none.
    #[serde(default)]
    pub response_time: f64,
    /// Stiffness of each actuator along its path, N/m: an SMA coil is a
    /// spring; 0 = rigid (a cable on a cam).
    #[serde(default)]
    pub hoop_stiffness: f64,
}

fn d_arm_ratio() -> f64 {
    0.6
}

/// `[ground]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ground {
    /// Whether the plane z = 0 exists.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Static friction coefficient.
    #[serde(default = "d_mu_s")]
    pub mu_static: f64,
    /// Kinetic friction coefficient.
    #[serde(default = "d_mu_k")]
    pub mu_kinetic: f64,
    /// Gravitational acceleration, m/s^2 (0 = none).
    #[serde(default = "d_gravity")]
    pub gravity: f64,
    /// Slope of the ground about the y axis, degrees (positive = uphill toward +x).
    /// Tilts gravity; a pipe tilts with it.
    #[serde(default)]
    pub incline_deg: f64,
    /// Static coefficient for motion toward the tail (-x), setae-like
    /// anisotropic friction; unset = `mu_static` (`mu_static` is forward).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_static_backward: Option<f64>,
    /// Kinetic coefficient for motion toward the tail; unset = `mu_kinetic`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_kinetic_backward: Option<f64>,
    /// Static coefficient across the body; unset = `mu_static`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_static_lateral: Option<f64>,
    /// Kinetic coefficient across the body; unset = `mu_kinetic`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_kinetic_lateral: Option<f64>,
    /// Viscous drag rate of the ground on a node touching it, 1/s (a wet
    /// or muddy substrate: tangential force `-m b v`); 0 = none.
    #[serde(default)]
    pub viscous_drag: f64,
}

/// `[pipe]`: the robot crawls inside a pipe, whose lowest line is at z = 0
/// at the robot's tail. The wall has the ground's friction. With `radius`
/// alone the pipe is straight along the robot's axis (x); a `route`, a
/// radius profile (`taper`, `hourglass`, `radius_table`) or `start` make
/// it a route (src/route.rs, docs/physics.md "Pipe routes").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeConfig {
    /// Inner radius of the pipe, m (at the start; a profile changes it).
    pub radius: f64,
    /// Arclength of the robot's tail along the route at rest, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// Bend radius of the arcs that give none, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend_radius: Option<f64>,
    /// Bend angle of the arcs that give none, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend_angle_deg: Option<f64>,
    /// The centreline's sections from the start, along +x at first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub route: Vec<RouteSection>,
    /// A linear taper: the radius changes from `radius` to `end_radius`
    /// over `[taper_start, taper_start + taper_length]` (m of arclength).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_radius: Option<f64>,
    /// Arclength where the taper begins, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub taper_start: Option<f64>,
    /// Length of the taper, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub taper_length: Option<f64>,
    /// An hourglass waist: the radius narrows from `radius` to
    /// `throat_radius` at `waist_centre` and back over `waist_length` (a
    /// raised cosine).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub throat_radius: Option<f64>,
    /// Arclength of the waist's centre, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waist_centre: Option<f64>,
    /// Length of the waist, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waist_length: Option<f64>,
    /// The radius as `[[s, radius], ...]` pairs, s increasing (m, m),
    /// linear between them and constant beyond.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_table: Option<Vec<[f64; 2]>>,
}

impl PipeConfig {
    /// Whether the pipe is a route (any key beyond `radius`).
    pub fn is_route(&self) -> bool {
        self.start.is_some()
            || self.bend_radius.is_some()
            || self.bend_angle_deg.is_some()
            || !self.route.is_empty()
            || self.end_radius.is_some()
            || self.taper_start.is_some()
            || self.taper_length.is_some()
            || self.throat_radius.is_some()
            || self.waist_centre.is_some()
            || self.waist_length.is_some()
            || self.radius_table.is_some()
    }
}

/// One section of a pipe route (`[[pipe.route]]`, by `kind`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RouteSection {
    /// A straight run.
    Straight {
        /// Length, m.
        length: f64,
        /// The direction it runs (any length), if given: it must be the
        /// route's tangent there (a different one is a kink).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        direction: Option<[f64; 3]>,
    },
    /// A circular arc.
    Arc {
        /// Bend radius of the centreline, m (default `pipe.bend_radius`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bend_radius: Option<f64>,
        /// Bend angle, degrees (default `pipe.bend_angle_deg`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle_deg: Option<f64>,
        /// Which way it bends about the tangent, degrees: 0 toward the
        /// start frame's +y, 90 toward its +z (up).
        #[serde(default)]
        azimuth_deg: f64,
    },
    /// A helical turn, its axis on the side `azimuth_deg`.
    Helix {
        /// Helix radius, m.
        radius: f64,
        /// Advance per turn along the helix axis, m.
        pitch: f64,
        /// Turns.
        turns: f64,
        /// The side of the helix axis about the tangent, degrees.
        #[serde(default)]
        azimuth_deg: f64,
    },
}

/// `[volume]`: a hydrostatic skeleton. The fluid between the mesh (skin)
/// and a rigid payload is incompressible, so the volume the mesh encloses
/// stays at its rest value: over the whole body (`chambers = 1`, fluid
/// flows freely, squeezing one section expands the others) or per chamber
/// (septa, as an earthworm's segments).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VolumeConfig {
    /// Chambers of equal length along the body.
    #[serde(default = "d_chambers")]
    pub chambers: usize,
    /// Bulk modulus of the fluid, Pa (water: 2.2e9).
    #[serde(default = "d_bulk_modulus")]
    pub bulk_modulus: f64,
}

fn d_chambers() -> usize {
    1
}
fn d_bulk_modulus() -> f64 {
    2.2e9
}

fn yes() -> bool {
    true
}
fn d_mu_s() -> f64 {
    0.8
}
fn d_mu_k() -> f64 {
    0.6
}
fn d_gravity() -> f64 {
    9.81
}

impl Default for Ground {
    fn default() -> Self {
        Ground {
            enabled: true,
            mu_static: d_mu_s(),
            mu_kinetic: d_mu_k(),
            gravity: d_gravity(),
            incline_deg: 0.0,
            mu_static_backward: None,
            mu_kinetic_backward: None,
            mu_static_lateral: None,
            mu_kinetic_lateral: None,
            viscous_drag: 0.0,
        }
    }
}

/// `solver.strand_passes`: `"auto"` or a count.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum StrandPasses {
    /// One pass where the auto substep is the cap
    /// ([`crate::substep::auto_strand_passes`]), else none.
    #[default]
    Auto,
    /// This many passes.
    Count(u32),
}

impl Serialize for StrandPasses {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            StrandPasses::Auto => serializer.serialize_str(AUTO),
            StrandPasses::Count(n) => serializer.serialize_u32(*n),
        }
    }
}

impl<'de> Deserialize<'de> for StrandPasses {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = StrandPasses;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a whole number of passes or \"{AUTO}\"")
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> Result<StrandPasses, E> {
                u32::try_from(n)
                    .map(StrandPasses::Count)
                    .map_err(|_| E::custom(format!("{n} passes: allowed 0 to 4 or \"{AUTO}\"")))
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> Result<StrandPasses, E> {
                u32::try_from(n)
                    .map(StrandPasses::Count)
                    .map_err(|_| E::custom(format!("{n} passes: allowed 0 to 4 or \"{AUTO}\"")))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<StrandPasses, E> {
                if s == AUTO {
                    Ok(StrandPasses::Auto)
                } else {
                    Err(E::unknown_variant(s, &[AUTO]))
                }
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// `solver.substep`: `"auto"` or a substep in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Substep {
    /// The accuracy rule's substep for the built model (src/substep.rs).
    #[default]
    Auto,
    /// This many seconds.
    Seconds(f64),
}

/// The spelling of [`Substep::Auto`].
pub const AUTO: &str = "auto";

impl Substep {
    /// The explicit substep, s, if one is set.
    pub fn seconds(self) -> Option<f64> {
        match self {
            Substep::Auto => None,
            Substep::Seconds(h) => Some(h),
        }
    }
}

impl Serialize for Substep {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Substep::Auto => serializer.serialize_str(AUTO),
            Substep::Seconds(h) => serializer.serialize_f64(*h),
        }
    }
}

impl<'de> Deserialize<'de> for Substep {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Substep;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a substep in seconds or \"{AUTO}\"")
            }
            fn visit_f64<E: serde::de::Error>(self, h: f64) -> Result<Substep, E> {
                Ok(Substep::Seconds(h))
            }
            fn visit_i64<E: serde::de::Error>(self, h: i64) -> Result<Substep, E> {
                Ok(Substep::Seconds(h as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, h: u64) -> Result<Substep, E> {
                Ok(Substep::Seconds(h as f64))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<Substep, E> {
                if s == AUTO {
                    Ok(Substep::Auto)
                } else {
                    Err(E::unknown_variant(s, &[AUTO]))
                }
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// `[solver]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Substep h: `"auto"` (the accuracy rule of src/substep.rs, from the
    /// built model) or seconds.
    #[serde(default)]
    pub substep: Substep,
    /// Frame (sample) interval, s; a whole number of substeps.
    #[serde(default = "d_frame")]
    pub frame_dt: f64,
    /// Simulated duration, s.
    #[serde(default = "d_duration")]
    pub duration: f64,
    /// Cycles skipped before steady-state metrics.
    #[serde(default = "d_warmup")]
    pub warmup_cycles: u32,
    /// Velocity damping rate, 1/s (0 = none).
    #[serde(default)]
    pub damping: f64,
    /// Cycles over which the contraction ramps in at the start.
    #[serde(default = "d_ramp")]
    pub actuation_ramp_cycles: f64,
    /// Gauss-Seidel sweeps of the bend constraints per substep.
    #[serde(default = "d_bend_iterations")]
    pub bend_iterations: u32,
    /// Strand solves and hoop projections again after the hoops, per
    /// substep: `"auto"` (the default) or a count.
    #[serde(default)]
    pub strand_passes: StrandPasses,
}

fn d_bend_iterations() -> u32 {
    2
}

fn d_ramp() -> f64 {
    0.5
}

fn d_frame() -> f64 {
    0.01
}
fn d_duration() -> f64 {
    6.0
}
fn d_warmup() -> u32 {
    1
}

impl Default for Solver {
    fn default() -> Self {
        Solver {
            substep: Substep::Auto,
            frame_dt: d_frame(),
            duration: d_duration(),
            warmup_cycles: d_warmup(),
            damping: 0.0,
            actuation_ramp_cycles: d_ramp(),
            bend_iterations: d_bend_iterations(),
            strand_passes: StrandPasses::Auto,
        }
    }
}

/// `[control]`: who commands the actuators, how often, and the actuators'
/// own limits (docs/control.md). Absent: the open-loop cam.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    /// `cam`, `oscillator`, `heading` or `contact_turning`.
    #[serde(default)]
    pub controller: ControllerKind,
    /// Control period, s (a whole number of frames; default one frame).
    #[serde(default)]
    pub period: Option<f64>,
    /// Sectors each hoop is split into along its path, each its own
    /// actuator (1, 2 = left/right, 4 = quadrants).
    #[serde(default = "one_usize")]
    pub sectors: usize,
    /// Servo rate limit: the least time of a full stroke (activation 0 to
    /// 1), s; 0 = none.
    #[serde(default)]
    pub min_stroke_time: f64,
    /// Left/right difference of the wave's amplitude: the right sectors'
    /// gain is `1 - turn` for `turn > 0`, the left's `1 + turn` for
    /// `turn < 0` (cam controller; the heading and contact controllers
    /// command it).
    #[serde(default)]
    pub turn: f64,
    /// Oscillator frequency, Hz (default: the wave's).
    #[serde(default)]
    pub oscillator_frequency: Option<f64>,
    /// Oscillator amplitude, activation at the wave's crest.
    #[serde(default = "one")]
    pub amplitude: f64,
    /// Oscillator direction.
    #[serde(default)]
    pub oscillator_direction: Direction,
    /// Heading controller: the goal direction in the ground plane, deg
    /// from +x toward +y.
    #[serde(default)]
    pub goal_heading_deg: f64,
    /// Heading controller: which direction of the body it holds.
    #[serde(default)]
    pub heading_sensor: HeadingSensor,
    /// Heading controller: turn per radian of heading error.
    #[serde(default = "d_heading_gain")]
    pub heading_gain: f64,
    /// Heading controller: turn per radian-second of integrated heading
    /// error (0 = proportional only).
    #[serde(default)]
    pub heading_integral_gain: f64,
    /// Contact-feedback turning: turn per newton of head contact force
    /// across the body, 1/N.
    #[serde(default = "d_contact_gain")]
    pub contact_gain: f64,
    /// The largest turn the heading and contact controllers command.
    #[serde(default = "d_max_turn")]
    pub max_turn: f64,
    /// The largest change of the heading and contact controllers' turn
    /// per second (0 = no limit).
    #[serde(default)]
    pub max_turn_rate: f64,
    /// Write the sensors and commands into `timeseries.csv` (always for a
    /// controller other than the cam or sectored hoops).
    #[serde(default)]
    pub record_sensors: bool,
    /// Longitudinal cables, each from one ring to another along a side of
    /// the body, each its own actuator (docs/control.md, "Longitudinal
    /// cables").
    #[serde(default)]
    pub cables: Vec<CableConfig>,
    /// A longitudinal cable's shortening at full activation, a fraction of
    /// its rest length.
    #[serde(default = "d_cable_stroke")]
    pub cable_stroke: f64,
    /// A longitudinal cable's free length at activation 0 beyond its rest
    /// length, a fraction of its rest length (so that it does not hold the
    /// body's side at its rest length while the gait lengthens it).
    #[serde(default = "d_cable_slack")]
    pub cable_slack: f64,
}

/// One longitudinal cable of `control.cables`: from ring `from_ring` to
/// ring `to_ring` (tail = 0) along `side`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CableConfig {
    /// First ring (tail = 0).
    pub from_ring: usize,
    /// Last ring.
    pub to_ring: usize,
    /// `left` (+y), `right` (-y), `top` or `bottom`.
    pub side: String,
}

/// The default stroke and slack of a longitudinal cable: slack enough that
/// the prototype's straight gait never pulls it taut (at 0.1 the gait's
/// lengthening of the sides does, and the robot crawls 15 % slower; at 0.25
/// and 0.5 it runs the same bits as without cables; a bent body's convex
/// side lengthens more, and 0.25 was taut there: docs/control.md,
/// "Longitudinal cables"), and a stroke that pulls it taut from a third of
/// full activation on (`cable_slack / cable_stroke`).
fn d_cable_stroke() -> f64 {
    0.9
}
fn d_cable_slack() -> f64 {
    0.5
}

fn one_usize() -> usize {
    1
}
fn d_heading_gain() -> f64 {
    2.0
}
fn d_contact_gain() -> f64 {
    0.5
}
fn d_max_turn() -> f64 {
    0.8
}

impl Default for ControlConfig {
    fn default() -> Self {
        ControlConfig {
            controller: ControllerKind::Cam,
            period: None,
            sectors: 1,
            min_stroke_time: 0.0,
            turn: 0.0,
            oscillator_frequency: None,
            amplitude: 1.0,
            oscillator_direction: Direction::HeadToTail,
            goal_heading_deg: 0.0,
            heading_sensor: HeadingSensor::Body,
            heading_gain: d_heading_gain(),
            heading_integral_gain: 0.0,
            contact_gain: d_contact_gain(),
            max_turn: d_max_turn(),
            max_turn_rate: 0.0,
            record_sensors: false,
            cables: Vec::new(),
            cable_stroke: d_cable_stroke(),
            cable_slack: d_cable_slack(),
        }
    }
}
