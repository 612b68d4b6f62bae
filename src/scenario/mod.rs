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
//!
//! Submodules: [`sections`] (the section structs and their defaults),
//! [`choices`] (the closed sets of values as enums), [`keys`] (the table of
//! every key: unit, default, allowed range, reason), [`ranges`] (the table's
//! types: ranges, rows, their checks and messages), `docs`
//! (`docs/scenario-keys.md` rendered from the table: [`render_markdown`]),
//! `validate` (the checks: the table's rows, then the relations between
//! keys), [`scaling`] (how each key follows a geometric scale factor). The generic TOML helpers are in [`crate::toml_keys`] and
//! re-exported here.

#![warn(missing_docs)]

pub mod choices;
mod docs;
pub mod keys;
pub mod ranges;
pub mod scaling;
pub mod sections;
mod validate;

pub use crate::toml_keys::{line_col, parse_value, set_dotted, value_span};
pub use choices::{
    ActuatorCount, BodyKind, ControllerKind, Direction, HeadingSensor, HoopModeKind, WaveformKind,
    EVERY_RING,
};
pub use docs::render_markdown;
pub use keys::KEYS;
pub use ranges::{Allowed, Bound, DefaultValue, Entry, Range};
pub use sections::{
    Actuation, ControlConfig, Geometry, Ground, MaterialConfig, PipeConfig, RouteSection, Solver,
    Substep, VolumeConfig, AUTO,
};

use crate::builder::{
    ActuatorLayout, Body, BraidedCylinder, Material, PlanarChain, RobotSpec, VolumeSpec,
};
use crate::cam::{TravellingWave, Waveform};
use crate::error::{Error, Result};
use crate::model::{Friction, Pipe, RobotParams};
use crate::route::{Profile, Route, SectionSpec};
use crate::toml_keys::{apply_overrides, location};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The embedded default scenario: the paper's 25 cm prototype.
pub const PROTOTYPE_TOML: &str = include_str!("../../assets/scenarios/prototype.toml");
/// Every ring actuated: the continuous mesh.
pub const CONTINUOUS_TOML: &str = include_str!("../../assets/scenarios/continuous.toml");
/// The paper's 2-D simulation: a planar chain of ten four-bar cells.
pub const SEGMENTED_2D_TOML: &str = include_str!("../../assets/scenarios/segmented_2d.toml");

/// The prototype inside a 30 cm water main.
pub const WATER_MAIN_TOML: &str = include_str!("../../assets/scenarios/water_main.toml");
/// The 1 cm hydrostatic worm with SMA hoops (section IV.A).
pub const SMA_1CM_TOML: &str = include_str!("../../assets/scenarios/sma_1cm.toml");
/// Hydraulic hoops pushing against a contractile mesh (section IV.B).
pub const HYDRAULIC_TOML: &str = include_str!("../../assets/scenarios/hydraulic.toml");
/// The water-main prototype through a 90 degree elbow (a pipe route).
pub const ELBOW_90_TOML: &str = include_str!("../../assets/scenarios/elbow_90.toml");
/// Through an S-bend (two opposite 45 degree arcs).
pub const S_BEND_TOML: &str = include_str!("../../assets/scenarios/s_bend.toml");
/// Through a 180 degree return bend.
pub const U_BEND_TOML: &str = include_str!("../../assets/scenarios/u_bend.toml");
/// Through a taper from 30 to 22 cm.
pub const TAPER_TOML: &str = include_str!("../../assets/scenarios/taper.toml");
/// Through an hourglass waist.
pub const HOURGLASS_TOML: &str = include_str!("../../assets/scenarios/hourglass.toml");
/// In a helical pipe.
pub const SPIRAL_TOML: &str = include_str!("../../assets/scenarios/spiral.toml");

/// Shipped scenarios by name.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("prototype", PROTOTYPE_TOML),
    ("continuous", CONTINUOUS_TOML),
    ("segmented_2d", SEGMENTED_2D_TOML),
    ("water_main", WATER_MAIN_TOML),
    ("sma_1cm", SMA_1CM_TOML),
    ("hydraulic", HYDRAULIC_TOML),
    ("elbow_90", ELBOW_90_TOML),
    ("s_bend", S_BEND_TOML),
    ("u_bend", U_BEND_TOML),
    ("taper", TAPER_TOML),
    ("hourglass", HOURGLASS_TOML),
    ("spiral", SPIRAL_TOML),
];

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
    /// `[control]`, if anything but the open-loop cam commands the
    /// actuators (docs/control.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control: Option<ControlConfig>,
}

impl Scenario {
    /// Parses and validates a scenario; `origin` names the file in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        Self::parse(text, origin, true)
    }

    fn parse(text: &str, origin: &str, with_lines: bool) -> Result<Self> {
        let at_key = |key: &str| {
            value_span(text, key)
                .filter(|_| with_lines)
                .map(|span| location(origin, text, span.start))
                .unwrap_or_else(|| format!("{origin}: "))
        };
        let scenario: Scenario = crate::toml_keys::from_str_keyed(text).map_err(|keyed| {
            if let Some(choice) = ranges::keyed_error(&keyed) {
                return relocate(choice, at_key);
            }
            let e = keyed.error;
            let location = e
                .span()
                .filter(|_| with_lines)
                .map(|span| location(origin, text, span.start))
                .unwrap_or_else(|| format!("{origin}: "));
            Error::ScenarioSyntax {
                location,
                message: e.message().trim().to_string(),
            }
        })?;
        // (it parsed as a scenario, so it parses as a table)
        let table: toml::Table = toml::from_str(text).unwrap_or_default();
        Self::check_body_keys(&table)
            .and_then(|()| scenario.validate())
            .map_err(|e| relocate(e, at_key))?;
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
        let merged = apply_overrides(text, origin, overrides)?;
        // Line numbers of the merged text would point nowhere the user wrote:
        // a range error of a key the file holds (and no override set) points
        // into the file, one of an overridden key names the overrides.
        Self::parse(&merged, &format!("{origin} with --set overrides"), false).map_err(
            |e| match e {
                Error::InvalidScenario {
                    location: merged_location,
                    key,
                    value,
                    reason,
                } if !overrides.iter().any(|(k, _)| *k == key) => Error::InvalidScenario {
                    location: value_span(text, &key)
                        .map(|span| location(origin, text, span.start))
                        .unwrap_or(merged_location),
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

    /// Simulated time of the whole frames that lie within the warm-up cycles
    /// (`solver.warmup_cycles` wave periods), s: what the runs of a
    /// convergence check can share (`braidworm converge --shared-warmup`,
    /// [`crate::sim::Simulation::refined`]) so that every measured cycle
    /// runs at each run's own substep.
    pub fn shared_warmup_time(&self) -> Result<f64> {
        let period = self.wave(self.body_length())?.period();
        let frame = self.solver.frame_dt;
        let frames = (f64::from(self.solver.warmup_cycles) * period / frame + 1e-9).floor();
        Ok(frames * frame)
    }

    /// The wave of this scenario for a body of length `body_length`.
    pub fn wave(&self, body_length: f64) -> Result<TravellingWave> {
        let a = &self.actuation;
        let waveform = match a.waveform {
            WaveformKind::Cam => Waveform::cam(a.cam_arm_ratio)?,
            WaveformKind::Sine => Waveform::Sine,
            WaveformKind::Table => Waveform::table(a.waveform_table.clone())?,
        };
        let direction = a.direction.into();
        match (a.wave_speed, a.frequency) {
            (Some(v), _) => {
                TravellingWave::from_wave_speed(waveform, a.waves, body_length, v, direction)
            }
            (None, Some(f)) => {
                TravellingWave::from_frequency(waveform, a.waves, body_length, f, direction)
            }
            (None, None) => Err(Error::InvalidScenario {
                location: String::new(),
                key: "actuation.wave_speed".into(),
                value: "(missing)".into(),
                reason: "give wave_speed or frequency".into(),
            }),
        }
    }

    /// The braided cylinder of `[geometry]` (alpha in rad), whatever the
    /// kind: its ring spacing and count ([`BraidedCylinder::ring_spacing`]).
    fn cylinder(&self) -> BraidedCylinder {
        let g = &self.geometry;
        BraidedCylinder {
            rest_radius: g.rest_radius,
            length: g.length,
            strands_per_family: g.strands_per_family,
            alpha: g.alpha_deg.to_radians(),
            segments_per_bar: g.segments_per_bar,
        }
    }

    /// Rings of crossings the braided cylinder will have (the chain's
    /// cell count for a planar chain).
    pub fn ring_count(&self) -> usize {
        match self.geometry.kind {
            BodyKind::BraidedCylinder => self.cylinder().ring_count(),
            BodyKind::PlanarChain => self.geometry.cells,
        }
    }

    /// Body length the robot will have once built (the wave is spread over
    /// it), m.
    pub fn body_length(&self) -> f64 {
        let g = &self.geometry;
        match g.kind {
            BodyKind::BraidedCylinder => {
                let cylinder = self.cylinder();
                (cylinder.ring_count() - 1) as f64 * cylinder.ring_spacing()
            }
            BodyKind::PlanarChain => g.cells as f64 * g.d * (g.alpha_deg.to_radians() * 0.5).tan(),
        }
    }

    /// The robot to build.
    pub fn robot_spec(&self) -> Result<RobotSpec> {
        let g = &self.geometry;
        let body = match g.kind {
            BodyKind::BraidedCylinder => Body::Cylinder(self.cylinder()),
            BodyKind::PlanarChain => Body::Chain(PlanarChain {
                cells: g.cells,
                d: g.d,
                alpha: g.alpha_deg.to_radians(),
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
                ActuatorCount::EveryRing => ActuatorLayout::EveryRing,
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
            auto_strand_passes: self.solver.strand_passes == sections::StrandPasses::Auto,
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
                pipe: self.pipe.as_ref().filter(|p| !p.is_route()).map(|p| Pipe {
                    radius: p.radius as f32,
                    axis: [0.0, p.radius as f32],
                }),
                route: self.route().map(std::sync::Arc::new),
                contact_radius: m.strand_radius as f32,
                wave: self.wave(self.body_length())?,
                c_max_ratio: a.c_max,
                hoop_mode: a.hoop_mode.into(),
                hoop_response_time: a.response_time,
                damping: self.solver.damping as f32,
                bend_iterations: self.solver.bend_iterations,
                strand_passes: match self.solver.strand_passes {
                    sections::StrandPasses::Count(n) => n,
                    sections::StrandPasses::Auto => 0,
                },
                ground_drag: gr.viscous_drag as f32,
                actuation_ramp: self.solver.actuation_ramp_cycles
                    * self.wave(self.body_length())?.period(),
                control: self.control_params(),
            },
        })
    }

    /// The substep this scenario runs at, s: `solver.substep` if it is
    /// set, else the accuracy rule's for the built model
    /// ([`Scenario::substep_choice`]).
    pub fn substep(&self) -> f64 {
        match self.solver.substep {
            Substep::Seconds(h) => h,
            Substep::Auto => self.substep_choice().seconds,
        }
    }

    /// The substep, the accuracy rule's bound for this model and why
    /// (src/substep.rs). Builds the robot's model (about a millisecond).
    pub fn substep_choice(&self) -> crate::substep::SubstepChoice {
        let explicit = self.solver.substep.seconds();
        match self.robot_spec() {
            Ok(spec) => crate::substep::choose(
                &crate::builder::build_batch(&[spec]),
                self.solver.frame_dt,
                explicit,
            ),
            // (a scenario that does not build fails where it is built; its
            // substep is then only the explicit one or the rule's cap)
            Err(_) => crate::substep::choose(
                &crate::model::Model::default(),
                self.solver.frame_dt,
                explicit,
            ),
        }
    }

    /// The robot's control parameters (`[control]`; absent: its defaults,
    /// the cam).
    pub fn control_params(&self) -> crate::controller::ControlParams {
        match &self.control {
            Some(c) => c.params(self.solver.frame_dt),
            None => ControlConfig::default().params(self.solver.frame_dt),
        }
    }

    /// The pipe's radius profile along the arclength.
    pub fn pipe_profile(&self) -> Option<Profile> {
        let p = self.pipe.as_ref()?;
        Some(if let Some(end) = p.end_radius {
            let start = p.taper_start.unwrap_or(f64::NAN);
            let length = p.taper_length.unwrap_or(f64::NAN);
            Profile::Table(vec![(start, p.radius), (start + length, end)])
        } else if let Some(throat) = p.throat_radius {
            Profile::Hourglass {
                radius: p.radius,
                throat,
                centre: p.waist_centre.unwrap_or(f64::NAN),
                length: p.waist_length.unwrap_or(f64::NAN),
            }
        } else if let Some(table) = &p.radius_table {
            Profile::Table(table.iter().map(|&[s, r]| (s, r)).collect())
        } else {
            Profile::Constant(p.radius)
        })
    }

    /// The route's sections as the builder takes them (arcs without their
    /// own radius or angle take `pipe.bend_radius`, `pipe.bend_angle_deg`;
    /// NaN where neither is given, which validation rejects).
    pub fn route_sections(&self) -> Vec<SectionSpec> {
        let Some(p) = self.pipe.as_ref() else {
            return Vec::new();
        };
        p.route
            .iter()
            .map(|sec| match *sec {
                RouteSection::Straight { length, .. } => SectionSpec::Straight { length },
                RouteSection::Arc {
                    bend_radius,
                    angle_deg,
                    azimuth_deg,
                } => SectionSpec::Arc {
                    radius: bend_radius.or(p.bend_radius).unwrap_or(f64::NAN),
                    angle: angle_deg
                        .or(p.bend_angle_deg)
                        .unwrap_or(f64::NAN)
                        .to_radians(),
                    azimuth: azimuth_deg.to_radians(),
                },
                RouteSection::Helix {
                    radius,
                    pitch,
                    turns,
                    azimuth_deg,
                } => SectionSpec::Helix {
                    radius,
                    pitch,
                    turns,
                    azimuth: azimuth_deg.to_radians(),
                },
            })
            .collect()
    }

    /// The pipe route in the robot's build frame, if the pipe is one: it
    /// starts `pipe.start` behind the robot's tail (x = -L / 2: the builder
    /// centres the body on its origin) along +x, its axis at the height of
    /// the radius there (the lowest line at z = 0).
    pub fn route(&self) -> Option<Route> {
        let p = self.pipe.as_ref().filter(|p| p.is_route())?;
        let profile = self.pipe_profile()?;
        let start = p.start.unwrap_or(0.0);
        let height = profile.radius(start).0;
        Some(Route::build(
            DVec3::new(-0.5 * self.body_length() - start, 0.0, height),
            &self.route_sections(),
            profile,
        ))
    }

    /// Substeps per frame.
    pub fn substeps_per_frame(&self) -> u32 {
        crate::substep::substeps_per_frame(self.solver.frame_dt, self.substep())
    }
}

/// The one substep (s) and substeps per frame a batch of `scenarios`
/// steps every robot with: the finest that any `"auto"` scenario needs
/// (finer is as accurate), which an explicit `solver.substep` must equal,
/// in a frame every scenario shares (`render --grid`, Python's `Batch`).
/// `Err(i)`: scenario `i` is the first that does not fit (its explicit
/// substep or its frame differs); `Err(0)` for no scenarios.
pub fn batch_substep<'a>(
    scenarios: impl IntoIterator<Item = &'a Scenario> + Clone,
) -> std::result::Result<(f64, u32), usize> {
    let first = scenarios.clone().into_iter().next().ok_or(0usize)?;
    let frame_dt = first.solver.frame_dt;
    let h = scenarios
        .clone()
        .into_iter()
        .map(Scenario::substep)
        .fold(f64::INFINITY, f64::min);
    match scenarios.into_iter().position(|s| {
        s.solver.substep.seconds().is_some_and(|own| own != h) || s.solver.frame_dt != frame_dt
    }) {
        Some(i) => Err(i),
        None => Ok((h, crate::substep::substeps_per_frame(frame_dt, h))),
    }
}

/// `e` with the location `at_key(key)` when it is about one key.
fn relocate(e: Error, at_key: impl Fn(&str) -> String) -> Error {
    match e {
        Error::InvalidScenario {
            key, value, reason, ..
        } => Error::InvalidScenario {
            location: at_key(&key),
            key,
            value,
            reason,
        },
        other => other,
    }
}

impl ControlConfig {
    /// The controller's parameters of this `[control]` table, its period
    /// counted in frames of `frame_dt` s (one frame where unset).
    pub fn params(&self, frame_dt: f64) -> crate::controller::ControlParams {
        let c = self;
        crate::controller::ControlParams {
            kind: c.controller,
            period_frames: c
                .period
                .map_or(1, |p| (p / frame_dt).round().max(1.0) as u32),
            sectors: c.sectors as u32,
            min_stroke_time: c.min_stroke_time,
            turn: c.turn,
            frequency: c.oscillator_frequency,
            amplitude: c.amplitude,
            direction: c.oscillator_direction.into(),
            goal_heading: c.goal_heading_deg.to_radians(),
            heading_sensor: c.heading_sensor,
            heading_gain: c.heading_gain,
            heading_integral_gain: c.heading_integral_gain,
            contact_gain: c.contact_gain,
            max_turn: c.max_turn,
            max_turn_rate: c.max_turn_rate,
            record_sensors: c.record_sensors,
            cables: c
                .cables
                .iter()
                .filter_map(|cable| {
                    Some(crate::controller::Cable {
                        from_ring: cable.from_ring,
                        to_ring: cable.to_ring,
                        side: crate::controller::CableSide::from_name(&cable.side)?,
                    })
                })
                .collect(),
            cable_stroke: c.cable_stroke,
            cable_slack: c.cable_slack,
        }
    }
}
