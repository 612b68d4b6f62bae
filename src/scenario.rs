//! Scenario files (TOML, docs/physics.md, "Scenarios and sweeps"): sections `[geometry]`,
//! `[material]`, `[actuation]`, `[ground]`, `[solver]`, and the optional
//! `[pipe]` (in-pipe locomotion) and `[volume]` (hydrostatic skeleton).
//! Unknown keys, wrong
//! types and out-of-range values are errors that name the key, the value,
//! the allowed range and the reason. Degrees are only in keys ending `_deg`.
//!
//! `c_max` is the maximum hoop contraction per cell as a fraction of the
//! cell's circumferential diagonal, `c / d` (eq. 4); `c_max >= 1` would close
//! the cell completely and lock the mesh.

use crate::builder::{
    ActuatorLayout, Body, BraidedCylinder, Material, PlanarChain, RobotSpec, VolumeSpec,
};
use crate::cam::{TravellingWave, WaveDirection, Waveform};
use crate::cpu::volume::MAX_VOLUME_RINGS;
use crate::error::{Error, Result};
use crate::model::{Friction, HoopMode, Pipe, RobotParams};
use serde::{Deserialize, Serialize};

/// The embedded default scenario: the paper's 25 cm prototype.
pub const PROTOTYPE_TOML: &str = include_str!("../assets/scenarios/prototype.toml");
/// Every ring actuated: the continuous mesh.
pub const CONTINUOUS_TOML: &str = include_str!("../assets/scenarios/continuous.toml");
/// The paper's 2-D simulation: a planar chain of ten four-bar cells.
pub const SEGMENTED_2D_TOML: &str = include_str!("../assets/scenarios/segmented_2d.toml");

/// The prototype inside a 30 cm water main.
pub const WATER_MAIN_TOML: &str = include_str!("../assets/scenarios/water_main.toml");
/// The 1 cm hydrostatic worm with SMA hoops (section IV.A).
pub const SMA_1CM_TOML: &str = include_str!("../assets/scenarios/sma_1cm.toml");
/// Hydraulic hoops pushing against a contractile mesh (section IV.B).
pub const HYDRAULIC_TOML: &str = include_str!("../assets/scenarios/hydraulic.toml");

/// Shipped scenarios by name.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("prototype", PROTOTYPE_TOML),
    ("continuous", CONTINUOUS_TOML),
    ("segmented_2d", SEGMENTED_2D_TOML),
    ("water_main", WATER_MAIN_TOML),
    ("sma_1cm", SMA_1CM_TOML),
    ("hydraulic", HYDRAULIC_TOML),
];

/// Body kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// The braided cylinder.
    BraidedCylinder,
    /// The planar chain of four-bar cells (2-D model).
    PlanarChain,
}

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

/// Actuator count or `"every_ring"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ActuatorCount {
    /// This many, evenly spread.
    Count(usize),
    /// `"every_ring"`.
    Named(String),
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
    #[serde(default = "d_direction")]
    pub direction: String,
    /// `cam`, `sine` or `table`.
    #[serde(default = "d_waveform")]
    pub waveform: String,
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
    #[serde(default = "d_hoop_mode")]
    pub hoop_mode: String,
    /// First-order response time of the actuators, s (SMA coils); 0 = none.
    #[serde(default)]
    pub response_time: f64,
    /// Stiffness of each actuator along its path, N/m: an SMA coil is a
    /// spring; 0 = rigid (a cable on a cam).
    #[serde(default)]
    pub hoop_stiffness: f64,
}

fn d_hoop_mode() -> String {
    "pull".into()
}

fn d_direction() -> String {
    "head_to_tail".into()
}
fn d_waveform() -> String {
    "cam".into()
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
}

/// `[pipe]`: the robot crawls inside a straight pipe along its axis (x),
/// whose lowest line is at z = 0. The wall has the ground's friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeConfig {
    /// Inner radius of the pipe, m.
    pub radius: f64,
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
        }
    }
}

/// `[solver]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Substep h, s.
    #[serde(default = "d_substep")]
    pub substep: f64,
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
}

fn d_ramp() -> f64 {
    0.5
}

fn d_substep() -> f64 {
    1.25e-4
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
            substep: d_substep(),
            frame_dt: d_frame(),
            duration: d_duration(),
            warmup_cycles: d_warmup(),
            damping: 0.0,
            actuation_ramp_cycles: d_ramp(),
        }
    }
}

/// One robot scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name.
    #[serde(default)]
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// `[geometry]`.
    pub geometry: Geometry,
    /// `[material]`.
    pub material: MaterialConfig,
    /// `[actuation]`.
    pub actuation: Actuation,
    /// `[ground]`.
    #[serde(default)]
    pub ground: Ground,
    /// `[solver]`.
    #[serde(default)]
    pub solver: Solver,
    /// `[pipe]`, if the robot is in a pipe.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pipe: Option<PipeConfig>,
    /// `[volume]`, if the body is a hydrostat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub volume: Option<VolumeConfig>,
}

fn invalid(key: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Error {
    Error::InvalidScenario {
        location: String::new(),
        key: key.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

fn check_range(key: &str, v: f64, lo: f64, hi: f64, open_lo: bool, why: &str) -> Result<()> {
    let ok = v.is_finite() && (if open_lo { v > lo } else { v >= lo }) && v <= hi;
    if ok {
        Ok(())
    } else {
        let lo_s = if open_lo { "(" } else { "[" };
        Err(invalid(
            key,
            v,
            format!("allowed range {lo_s}{lo}, {hi}]; {why}"),
        ))
    }
}

impl Scenario {
    /// Parses and validates a scenario; `origin` names the file in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        Self::parse(text, origin, true)
    }

    fn parse(text: &str, origin: &str, with_lines: bool) -> Result<Self> {
        let scenario: Scenario = toml::from_str(text).map_err(|e| {
            let location = e
                .span()
                .filter(|_| with_lines)
                .map(|span| {
                    let (line, col) = line_col(text, span.start);
                    format!("{origin}:{line}:{col}: ")
                })
                .unwrap_or_else(|| format!("{origin}: "));
            Error::ScenarioSyntax {
                location,
                message: e.message().trim().to_string(),
            }
        })?;
        scenario.validate().map_err(|e| match e {
            Error::InvalidScenario {
                key, value, reason, ..
            } => Error::InvalidScenario {
                location: value_span(text, &key)
                    .filter(|_| with_lines)
                    .map(|span| {
                        let (line, col) = line_col(text, span.start);
                        format!("{origin}:{line}:{col}: ")
                    })
                    .unwrap_or_else(|| format!("{origin}: ")),
                key,
                value,
                reason,
            },
            other => other,
        })?;
        Ok(scenario)
    }

    /// Parses a scenario with `overrides` (dotted key, TOML value text, e.g.
    /// `("geometry.alpha_deg", "45")`) applied on top of the file.
    pub fn from_toml_with_overrides(
        text: &str,
        origin: &str,
        overrides: &[(String, String)],
    ) -> Result<Self> {
        if overrides.is_empty() {
            return Self::from_toml_str(text, origin);
        }
        let mut table: toml::Table = toml::from_str(text).map_err(|e| {
            let location = e
                .span()
                .map(|span| {
                    let (line, col) = line_col(text, span.start);
                    format!("{origin}:{line}:{col}: ")
                })
                .unwrap_or_else(|| format!("{origin}: "));
            Error::ScenarioSyntax {
                location,
                message: e.message().trim().to_string(),
            }
        })?;
        for (key, value) in overrides {
            set_dotted(&mut table, key, parse_value(key, value)?)?;
        }
        let merged =
            toml::to_string(&table).map_err(|e| invalid("(overrides)", "", e.to_string()))?;
        // Line numbers of the merged text would point nowhere the user wrote:
        // a range error of a key the file holds (and no override set) points
        // into the file, one of an overridden key names the overrides.
        Self::parse(&merged, &format!("{origin} with --set overrides"), false).map_err(
            |e| match e {
                Error::InvalidScenario {
                    location,
                    key,
                    value,
                    reason,
                } if !overrides.iter().any(|(k, _)| *k == key) => Error::InvalidScenario {
                    location: value_span(text, &key)
                        .map(|span| {
                            let (line, col) = line_col(text, span.start);
                            format!("{origin}:{line}:{col}: ")
                        })
                        .unwrap_or(location),
                    key,
                    value,
                    reason,
                },
                other => other,
            },
        )
    }

    /// Loads a scenario file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The embedded prototype.
    pub fn prototype() -> Self {
        Self::from_toml_str(PROTOTYPE_TOML, "prototype.toml").expect("embedded scenario is valid")
    }

    /// An embedded scenario by name (`prototype`, `continuous`, `segmented_2d`).
    pub fn embedded(name: &str) -> Option<Self> {
        EMBEDDED.iter().find(|(n, _)| *n == name).map(|(n, text)| {
            Self::from_toml_str(text, &format!("{n}.toml")).expect("embedded scenario is valid")
        })
    }

    /// Checks every value's range.
    pub fn validate(&self) -> Result<()> {
        let g = &self.geometry;
        check_range(
            "geometry.alpha_deg",
            g.alpha_deg,
            0.0,
            179.0,
            true,
            "the braid angle must open the cell (0 < alpha < 180 deg)",
        )?;
        if g.alpha_deg < 10.0 {
            return Err(invalid(
                "geometry.alpha_deg",
                g.alpha_deg,
                "allowed range [10, 179]; below 10 deg the rings nearly coincide",
            ));
        }
        if !(1..=8).contains(&g.segments_per_bar) {
            return Err(invalid(
                "geometry.segments_per_bar",
                g.segments_per_bar,
                "allowed range 1..=8 pieces per bar",
            ));
        }
        match g.kind {
            BodyKind::BraidedCylinder => {
                check_range(
                    "geometry.rest_radius",
                    g.rest_radius,
                    0.0,
                    10.0,
                    true,
                    "a radius in m",
                )?;
                check_range(
                    "geometry.length",
                    g.length,
                    0.0,
                    100.0,
                    true,
                    "a length in m",
                )?;
                if !(3..=64).contains(&g.strands_per_family) {
                    return Err(invalid(
                        "geometry.strands_per_family",
                        g.strands_per_family,
                        "allowed range 3..=64 (a hoop path holds at most 64 nodes)",
                    ));
                }
                let dz = self.cylinder_ring_spacing();
                if g.length / dz < 2.0 {
                    return Err(invalid(
                        "geometry.length",
                        g.length,
                        format!(
                            "must be at least two ring spacings ({:.4} m) long",
                            2.0 * dz
                        ),
                    ));
                }
            }
            BodyKind::PlanarChain => {
                if !(1..=1000).contains(&g.cells) {
                    return Err(invalid("geometry.cells", g.cells, "allowed range 1..=1000"));
                }
                check_range(
                    "geometry.d",
                    g.d,
                    0.0,
                    10.0,
                    true,
                    "the cell's actuated diagonal in m",
                )?;
            }
        }
        let m = &self.material;
        check_range(
            "material.strand_radius",
            m.strand_radius,
            0.0,
            0.1,
            true,
            "a strand radius in m",
        )?;
        check_range(
            "material.linear_density",
            m.linear_density,
            0.0,
            100.0,
            true,
            "kg/m; every node needs mass",
        )?;
        check_range(
            "material.youngs_modulus",
            m.youngs_modulus,
            0.0,
            1e13,
            true,
            "Pa",
        )?;
        check_range(
            "material.bend_stiffness_scale",
            m.bend_stiffness_scale,
            0.0,
            1e6,
            true,
            "a factor on E I",
        )?;
        check_range(
            "material.spring_stiffness",
            m.spring_stiffness,
            0.0,
            1e9,
            false,
            "N/m, 0 = no return springs",
        )?;
        check_range(
            "material.spring_preload",
            m.spring_preload,
            0.0,
            0.5,
            false,
            "pre-strain of the return springs (rest gap / (1 + preload))",
        )?;
        check_range(
            "material.ring_spring_stiffness",
            m.ring_spring_stiffness,
            0.0,
            1e9,
            false,
            "N/m per contractile band, 0 = none",
        )?;
        if m.ring_spring_stiffness > 0.0 && g.kind == BodyKind::PlanarChain {
            return Err(invalid(
                "material.ring_spring_stiffness",
                m.ring_spring_stiffness,
                "allowed only for a braided_cylinder (a planar chain has no rings)",
            ));
        }
        for (k, v) in [
            ("material.hoop_mass", m.hoop_mass),
            ("material.head_mass", m.head_mass),
            ("material.tail_mass", m.tail_mass),
        ] {
            check_range(k, v, 0.0, 1e4, false, "kg")?;
        }
        let a = &self.actuation;
        check_range(
            "actuation.c_max",
            a.c_max,
            0.0,
            0.95,
            false,
            "c / d; c_max >= 1 (c >= d) closes the cell and locks the mesh",
        )?;
        check_range(
            "actuation.waves",
            a.waves,
            0.0,
            100.0,
            true,
            "waves on the body",
        )?;
        match (a.wave_speed, a.frequency) {
            (Some(v), None) => check_range(
                "actuation.wave_speed",
                v,
                0.0,
                100.0,
                true,
                "m/s; the sign is set by `direction`",
            )?,
            (None, Some(f)) => check_range("actuation.frequency", f, 0.0, 1000.0, true, "Hz")?,
            (Some(_), Some(f)) => {
                return Err(invalid(
                    "actuation.frequency",
                    f,
                    "give either wave_speed or frequency, not both",
                ))
            }
            (None, None) => {
                return Err(invalid(
                    "actuation.wave_speed",
                    "(missing)",
                    "give wave_speed (m/s) or frequency (Hz)",
                ))
            }
        }
        if !matches!(a.direction.as_str(), "head_to_tail" | "tail_to_head") {
            return Err(invalid(
                "actuation.direction",
                &a.direction,
                "one of head_to_tail, tail_to_head",
            ));
        }
        match a.waveform.as_str() {
            "cam" => check_range(
                "actuation.cam_arm_ratio",
                a.cam_arm_ratio,
                0.0,
                0.999,
                true,
                "b / a of the cam; b < a",
            )?,
            "sine" => {}
            "table" => {
                Waveform::table(a.waveform_table.clone()).map_err(|e| {
                    invalid(
                        "actuation.waveform_table",
                        format!("{:?}", a.waveform_table),
                        e.to_string(),
                    )
                })?;
            }
            other => {
                return Err(invalid(
                    "actuation.waveform",
                    other,
                    "one of cam, sine, table",
                ))
            }
        }
        if !matches!(a.hoop_mode.as_str(), "pull" | "push") {
            return Err(invalid(
                "actuation.hoop_mode",
                &a.hoop_mode,
                "one of pull (cables), push (hydraulic hoops)",
            ));
        }
        check_range(
            "actuation.response_time",
            a.response_time,
            0.0,
            100.0,
            false,
            "s, the actuators' first-order time constant (0 = none)",
        )?;
        check_range(
            "actuation.hoop_stiffness",
            a.hoop_stiffness,
            0.0,
            1e9,
            false,
            "N/m along the hoop's path, 0 = rigid",
        )?;
        if let ActuatorCount::Named(s) = &a.actuators {
            if s != "every_ring" {
                return Err(invalid(
                    "actuation.actuators",
                    s,
                    "a count >= 1 or \"every_ring\"",
                ));
            }
        } else if let ActuatorCount::Count(0) = a.actuators {
            return Err(invalid("actuation.actuators", 0, "at least 1 actuator"));
        }
        let gr = &self.ground;
        check_range(
            "ground.mu_static",
            gr.mu_static,
            0.0,
            10.0,
            false,
            "Coulomb coefficient",
        )?;
        check_range(
            "ground.mu_kinetic",
            gr.mu_kinetic,
            0.0,
            10.0,
            false,
            "Coulomb coefficient",
        )?;
        if gr.mu_kinetic > gr.mu_static {
            return Err(invalid(
                "ground.mu_kinetic",
                gr.mu_kinetic,
                format!("must not exceed mu_static = {}", gr.mu_static),
            ));
        }
        for (dir, st, ki) in [
            ("backward", gr.mu_static_backward, gr.mu_kinetic_backward),
            ("lateral", gr.mu_static_lateral, gr.mu_kinetic_lateral),
        ] {
            let st_key = format!("ground.mu_static_{dir}");
            let ki_key = format!("ground.mu_kinetic_{dir}");
            let st = st.unwrap_or(gr.mu_static);
            let ki = ki.unwrap_or(gr.mu_kinetic);
            check_range(&st_key, st, 0.0, 10.0, false, "Coulomb coefficient")?;
            check_range(&ki_key, ki, 0.0, 10.0, false, "Coulomb coefficient")?;
            if ki > st {
                return Err(invalid(
                    &ki_key,
                    ki,
                    format!("must not exceed {st_key} = {st}"),
                ));
            }
        }
        check_range("ground.gravity", gr.gravity, 0.0, 100.0, false, "m/s^2")?;
        if let Some(pipe) = &self.pipe {
            check_range(
                "pipe.radius",
                pipe.radius,
                0.0,
                10.0,
                true,
                "the pipe's inner radius in m",
            )?;
            if g.kind == BodyKind::PlanarChain {
                return Err(invalid(
                    "pipe.radius",
                    pipe.radius,
                    "a pipe needs a braided_cylinder (the planar chain has no circumference)",
                ));
            }
            let outer = g.rest_radius + m.strand_radius;
            if outer > pipe.radius * (1.0 + 1e-9) {
                return Err(invalid(
                    "pipe.radius",
                    pipe.radius,
                    format!(
                        "allowed range [{outer}, 10]: the robot (rest radius + strand radius \
                         = {outer} m) must fit inside the pipe at rest"
                    ),
                ));
            }
        }
        if let Some(v) = &self.volume {
            if g.kind == BodyKind::PlanarChain {
                return Err(invalid(
                    "volume.chambers",
                    v.chambers,
                    "a volume needs a braided_cylinder (the planar chain encloses none)",
                ));
            }
            let rings = self.ring_count();
            if v.chambers < 1 || v.chambers > rings - 1 {
                return Err(invalid(
                    "volume.chambers",
                    v.chambers,
                    format!(
                        "allowed range 1..={} (one ring spacing at least per chamber)",
                        rings - 1
                    ),
                ));
            }
            if rings > MAX_VOLUME_RINGS {
                return Err(invalid(
                    "volume.chambers",
                    v.chambers,
                    format!(
                        "a hydrostatic body may have at most {MAX_VOLUME_RINGS} rings; this one has {rings}"
                    ),
                ));
            }
            check_range(
                "volume.bulk_modulus",
                v.bulk_modulus,
                0.0,
                1e12,
                true,
                "Pa (water 2.2e9)",
            )?;
        }
        check_range(
            "ground.incline_deg",
            gr.incline_deg.abs(),
            0.0,
            89.0,
            false,
            "slope in degrees, |incline| <= 89",
        )?;
        let s = &self.solver;
        check_range(
            "solver.substep",
            s.substep,
            1e-7,
            1e-2,
            false,
            "s; XPBD with small steps needs h <= 1e-2 s",
        )?;
        check_range(
            "solver.frame_dt",
            s.frame_dt,
            s.substep,
            10.0,
            false,
            "s, at least one substep",
        )?;
        let ratio = s.frame_dt / s.substep;
        if (ratio - ratio.round()).abs() > 1e-6 * ratio {
            return Err(invalid(
                "solver.frame_dt",
                s.frame_dt,
                format!(
                    "must be a whole number of substeps (substep = {})",
                    s.substep
                ),
            ));
        }
        check_range("solver.duration", s.duration, 0.0, 1e5, true, "s")?;
        check_range(
            "solver.actuation_ramp_cycles",
            s.actuation_ramp_cycles,
            0.0,
            100.0,
            false,
            "cycles",
        )?;
        Ok(())
    }

    /// The wave of this scenario for a body of length `body_length`.
    pub fn wave(&self, body_length: f64) -> Result<TravellingWave> {
        let a = &self.actuation;
        let waveform = match a.waveform.as_str() {
            "cam" => Waveform::cam(a.cam_arm_ratio)?,
            "sine" => Waveform::Sine,
            _ => Waveform::table(a.waveform_table.clone())?,
        };
        let direction = if a.direction == "tail_to_head" {
            WaveDirection::TailToHead
        } else {
            WaveDirection::HeadToTail
        };
        match (a.wave_speed, a.frequency) {
            (Some(v), _) => {
                TravellingWave::from_wave_speed(waveform, a.waves, body_length, v, direction)
            }
            (None, Some(f)) => {
                TravellingWave::from_frequency(waveform, a.waves, body_length, f, direction)
            }
            (None, None) => Err(invalid(
                "actuation.wave_speed",
                "(missing)",
                "give wave_speed or frequency",
            )),
        }
    }

    /// Axial ring spacing `dz = (d / 2) tan(alpha / 2)` of the braided
    /// cylinder, with `d = 2 R sin(pi / N)` (builder.rs, eq. 7), m.
    fn cylinder_ring_spacing(&self) -> f64 {
        let g = &self.geometry;
        let d = 2.0 * g.rest_radius * (std::f64::consts::PI / g.strands_per_family as f64).sin();
        0.5 * d * (g.alpha_deg.to_radians() * 0.5).tan()
    }

    /// Rings of crossings the braided cylinder will have (the chain's
    /// cell count for a planar chain).
    pub fn ring_count(&self) -> usize {
        let g = &self.geometry;
        match g.kind {
            BodyKind::BraidedCylinder => {
                ((g.length / self.cylinder_ring_spacing()).round() as usize + 1).max(3)
            }
            BodyKind::PlanarChain => g.cells,
        }
    }

    /// Body length the robot will have once built (the wave is spread over it).
    pub fn body_length(&self) -> f64 {
        let g = &self.geometry;
        match g.kind {
            BodyKind::BraidedCylinder => {
                (self.ring_count() - 1) as f64 * self.cylinder_ring_spacing()
            }
            BodyKind::PlanarChain => g.cells as f64 * g.d * (g.alpha_deg.to_radians() * 0.5).tan(),
        }
    }

    /// The robot to build.
    pub fn robot_spec(&self) -> Result<RobotSpec> {
        let g = &self.geometry;
        let alpha = g.alpha_deg.to_radians();
        let body = match g.kind {
            BodyKind::BraidedCylinder => Body::Cylinder(BraidedCylinder {
                rest_radius: g.rest_radius,
                length: g.length,
                strands_per_family: g.strands_per_family,
                alpha,
                segments_per_bar: g.segments_per_bar,
            }),
            BodyKind::PlanarChain => Body::Chain(PlanarChain {
                cells: g.cells,
                d: g.d,
                alpha,
                segments_per_bar: g.segments_per_bar,
            }),
        };
        let m = &self.material;
        let a = &self.actuation;
        let actuators = if !a.actuator_rings.is_empty() {
            ActuatorLayout::Rings(a.actuator_rings.clone())
        } else {
            match &a.actuators {
                ActuatorCount::Count(n) => ActuatorLayout::Count(*n),
                ActuatorCount::Named(_) => ActuatorLayout::EveryRing,
            }
        };
        let gr = &self.ground;
        let incline = gr.incline_deg.to_radians();
        let gravity = [
            (-gr.gravity * incline.sin()) as f32,
            0.0,
            (-gr.gravity * incline.cos()) as f32,
        ];
        Ok(RobotSpec {
            body,
            material: Material {
                strand_radius: m.strand_radius,
                linear_density: m.linear_density,
                youngs_modulus: m.youngs_modulus,
                bend_stiffness_scale: m.bend_stiffness_scale,
                spring_stiffness: m.spring_stiffness,
                spring_preload: m.spring_preload,
                ring_spring_stiffness: m.ring_spring_stiffness,
                hoop_mass: m.hoop_mass,
                head_mass: m.head_mass,
                tail_mass: m.tail_mass,
            },
            actuators,
            failed_actuators: a.failed_actuators.clone(),
            hoop_stiffness: a.hoop_stiffness,
            volume: self.volume.as_ref().map(|v| VolumeSpec {
                chambers: v.chambers,
                bulk_modulus: v.bulk_modulus,
            }),
            params: RobotParams {
                gravity,
                ground: gr.enabled,
                mu_static: gr.mu_static as f32,
                mu_kinetic: gr.mu_kinetic as f32,
                friction: Some(Friction {
                    static_forward: gr.mu_static as f32,
                    static_backward: gr.mu_static_backward.unwrap_or(gr.mu_static) as f32,
                    static_lateral: gr.mu_static_lateral.unwrap_or(gr.mu_static) as f32,
                    kinetic_forward: gr.mu_kinetic as f32,
                    kinetic_backward: gr.mu_kinetic_backward.unwrap_or(gr.mu_kinetic) as f32,
                    kinetic_lateral: gr.mu_kinetic_lateral.unwrap_or(gr.mu_kinetic) as f32,
                })
                .filter(Friction::is_anisotropic),
                pipe: self.pipe.as_ref().map(|p| Pipe {
                    radius: p.radius as f32,
                    axis: [0.0, p.radius as f32],
                }),
                contact_radius: m.strand_radius as f32,
                wave: self.wave(self.body_length())?,
                c_max_ratio: a.c_max,
                hoop_mode: if a.hoop_mode == "push" {
                    HoopMode::Push
                } else {
                    HoopMode::Pull
                },
                hoop_response_time: a.response_time,
                damping: self.solver.damping as f32,
                actuation_ramp: self.solver.actuation_ramp_cycles
                    * self.wave(self.body_length())?.period(),
            },
        })
    }

    /// Substeps per frame.
    pub fn substeps_per_frame(&self) -> u32 {
        (self.solver.frame_dt / self.solver.substep)
            .round()
            .max(1.0) as u32
    }
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Byte range of the value of `dotted_key` (e.g. `geometry.alpha_deg`) in
/// the TOML document `text`, for `file:line:column` in error messages;
/// `None` when the text does not parse or does not hold the key. A key whose
/// value is a table (`[geometry]`) gives the span of its header.
pub fn value_span(text: &str, dotted_key: &str) -> Option<std::ops::Range<usize>> {
    let document = toml::de::DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    let mut parts = dotted_key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (_, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        if parts.peek().is_none() {
            return Some(value.span());
        }
        match value.get_ref() {
            toml::de::DeValue::Table(inner) => table = inner,
            _ => return None,
        }
    }
    None
}

/// Parses a TOML value written on its own (`45`, `"sine"`, `[1, 2]`, `true`);
/// a bare word is taken as a string.
pub fn parse_value(key: &str, text: &str) -> Result<toml::Value> {
    let doc = format!("v = {text}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => Ok(t
            .remove("v")
            .unwrap_or(toml::Value::String(text.to_string()))),
        Err(_)
            if !text.is_empty() && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') =>
        {
            Ok(toml::Value::String(text.to_string()))
        }
        Err(e) => Err(invalid(
            key,
            text,
            format!("not a TOML value: {}", e.message()),
        )),
    }
}

/// Sets `section.key` (dotted, any depth) in a TOML table, creating
/// sections as needed.
pub fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<()> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(invalid(key, "", "a dotted key such as geometry.alpha_deg"));
    }
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            _ => return Err(invalid(key, part, "is a value, not a section")),
        };
    }
    current.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}
