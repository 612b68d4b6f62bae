//! The closed sets of values of a scenario, as serde enums: each spelling a
//! file may use is the variant's `snake_case` name. A spelling outside the
//! set is reported with the key, the value, the allowed spellings and why
//! (the row of the key in [`super::KEYS`]).

use crate::cam::WaveDirection;
use crate::model::HoopMode;
use serde::{Deserialize, Serialize};

/// `geometry.kind`: which body is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// `braided_cylinder`: the braided cylinder.
    BraidedCylinder,
    /// `planar_chain`: the planar chain of four-bar cells (2-D model).
    PlanarChain,
}

/// `actuation.direction`: which way the contraction wave travels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// `head_to_tail`: the wave runs toward the tail, the robot crawls
    /// forward (+x).
    #[default]
    HeadToTail,
    /// `tail_to_head`: the wave runs toward the head, the robot backs up.
    TailToHead,
}

impl From<Direction> for WaveDirection {
    fn from(d: Direction) -> Self {
        match d {
            Direction::HeadToTail => WaveDirection::HeadToTail,
            Direction::TailToHead => WaveDirection::TailToHead,
        }
    }
}

/// `actuation.waveform`: the shape of each actuator's contraction over one
/// cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaveformKind {
    /// `cam`: the prototype's law-of-cosines cam (`actuation.cam_arm_ratio`).
    #[default]
    Cam,
    /// `sine`: `w = (1 + cos(2 pi phase)) / 2`.
    Sine,
    /// `table`: the samples of `actuation.waveform_table`.
    Table,
}

/// `actuation.hoop_mode`: how a hoop actuator acts on its ring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HoopModeKind {
    /// `pull`: cables that pull the ring in (the prototype).
    #[default]
    Pull,
    /// `push`: hydraulic hoops that expand against a contractile mesh.
    Push,
}

impl From<HoopModeKind> for HoopMode {
    fn from(m: HoopModeKind) -> Self {
        match m {
            HoopModeKind::Pull => HoopMode::Pull,
            HoopModeKind::Push => HoopMode::Push,
        }
    }
}

/// `actuation.actuators`: a count of hoop actuators or `"every_ring"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorCount {
    /// This many, evenly spread.
    Count(usize),
    /// `"every_ring"`: one actuator on every ring (the continuous mesh).
    EveryRing,
}

/// The spelling of [`ActuatorCount::EveryRing`].
pub const EVERY_RING: &str = "every_ring";

impl Serialize for ActuatorCount {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            ActuatorCount::Count(n) => serializer.serialize_u64(*n as u64),
            ActuatorCount::EveryRing => serializer.serialize_str(EVERY_RING),
        }
    }
}

impl<'de> Deserialize<'de> for ActuatorCount {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = ActuatorCount;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a count of actuators or \"{EVERY_RING}\"")
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> Result<ActuatorCount, E> {
                usize::try_from(n)
                    .map(ActuatorCount::Count)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(n), &self))
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> Result<ActuatorCount, E> {
                u64::try_from(n)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(n), &self))
                    .and_then(|n| self.visit_u64(n))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<ActuatorCount, E> {
                if s == EVERY_RING {
                    Ok(ActuatorCount::EveryRing)
                } else {
                    Err(E::unknown_variant(s, &[EVERY_RING]))
                }
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// `control.controller`: what commands the actuators every control period
/// (docs/control.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// `cam`: the open-loop travelling wave of `[actuation]` (today's
    /// behaviour), with an optional constant left/right difference
    /// (`control.turn`).
    #[default]
    Cam,
    /// `oscillator`: a phase oscillator whose frequency, amplitude and
    /// direction are commanded (`control.oscillator_frequency`,
    /// `control.amplitude`, `control.oscillator_direction`).
    Oscillator,
    /// `heading`: the cam's wave, steered toward `control.goal_heading_deg`.
    Heading,
    /// `contact_turning`: the cam's wave, turning away from a wall with an
    /// intensity scaled by the head's contact force.
    ContactTurning,
}

/// `control.heading_sensor`: which direction of the body the heading
/// controller holds at its goal (docs/control.md, "Controllers").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeadingSensor {
    /// `body`: the tail-to-head centroid line (`heading_rad`).
    #[default]
    Body,
    /// `cycle_mean`: the body's heading averaged over the last wave
    /// cycle of control periods (the mean direction of its unit vectors),
    /// so that the gait's rocking of the tail-to-head line within a cycle
    /// does not modulate the command.
    CycleMean,
}
