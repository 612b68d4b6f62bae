//! What is drawn, built once from a [`Model`]: every strand segment (the
//! stretch constraints' node pairs), every hoop cable segment (consecutive
//! nodes of a hoop's path) and every crossing (the nodes of the robot's
//! rings) becomes one [`TubeInstance`]; styles give each its colour and
//! radius. Per frame only the hoops' styles change (their colour shows the
//! actuator's state, as the paper's Fig. 5 does, paled by how far its
//! command reaches). Every actuator is its own style: with
//! `control.sectors` = 2 or 4 each sector of a hoop (a cable of its own,
//! its own [`crate::model::Hoop`]) is coloured by its own state and command.
//!
//! Tubes are ordered robot by robot, so a tile draws its robot's
//! contiguous range.

use crate::model::Model;
use bytemuck::{Pod, Zeroable};
use std::ops::Range;

/// One tube with round ends: the segment between global nodes `a` and `b`
/// (`a == b`: a sphere) drawn in style `style`. Mirrors `Tube` in `shaders/render/tubes.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct TubeInstance {
    /// First node (global index).
    pub a: u32,
    /// Second node (global index).
    pub b: u32,
    /// Index into the style table.
    pub style: u32,
    /// What it is: [`TUBE_STRAND`], [`TUBE_HOOP`] or [`TUBE_CROSSING`].
    pub kind: u32,
}

/// [`TubeInstance::kind`] of a strand segment.
pub const TUBE_STRAND: u32 = 0;
/// [`TubeInstance::kind`] of a hoop cable segment.
pub const TUBE_HOOP: u32 = 1;
/// [`TubeInstance::kind`] of a crossing (a sphere).
pub const TUBE_CROSSING: u32 = 2;

/// Colour and radius of a set of tubes. Mirrors `Style` in tubes.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct Style {
    /// Linear RGB; alpha: specular strength.
    pub colour: [f32; 4],
    /// x: radius, m.
    pub radius: [f32; 4],
}

/// The state of one hoop actuator as drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HoopState {
    /// The cable is being pulled in (activation rising): dark red.
    Contracting,
    /// The cable is paid out (activation falling): orange.
    Expanding,
    /// At rest, activation ~ 0: grey.
    Slack,
    /// A failed actuator (cable slipped out of the cam head): dark grey.
    Failed,
}

impl HoopState {
    /// Activation below which a hoop counts as slack.
    pub const SLACK_ACTIVATION: f32 = 0.02;

    /// The sRGB colour of this state.
    pub fn srgb(self) -> [u8; 3] {
        match self {
            HoopState::Contracting => [150, 18, 22],
            HoopState::Expanding => [255, 140, 20],
            HoopState::Slack => [165, 165, 165],
            HoopState::Failed => [85, 85, 85],
        }
    }

    /// The sRGB colour of this state for an actuator whose command reaches
    /// `drive` (0..1, [`super::hoop_drives`]): the state's colour mixed
    /// toward the slack grey by `1 - drive`, so a sector commanded
    /// weaker than its neighbour (a turn, docs/control.md) is paler. A
    /// failed hoop keeps its dark grey.
    pub fn shaded_srgb(self, drive: f32) -> [u8; 3] {
        let full = self.srgb();
        if self == HoopState::Failed || !drive.is_finite() {
            return full;
        }
        let d = drive.clamp(0.0, 1.0);
        let grey = HoopState::Slack.srgb();
        std::array::from_fn(|k| {
            (grey[k] as f32 + d * (full[k] as f32 - grey[k] as f32)).round() as u8
        })
    }

    /// Every state with its legend text.
    pub const LEGEND: [(HoopState, &'static str); 4] = [
        (HoopState::Contracting, "contracting"),
        (HoopState::Expanding, "expanding"),
        (HoopState::Slack, "slack"),
        (HoopState::Failed, "failed"),
    ];
}

/// sRGB byte to linear.
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear RGB of an sRGB colour, with `alpha` in the fourth place.
pub fn linear(rgb: [u8; 3], alpha: f32) -> [f32; 4] {
    [
        srgb_to_linear(rgb[0]),
        srgb_to_linear(rgb[1]),
        srgb_to_linear(rgb[2]),
        alpha,
    ]
}

/// sRGB colours of the robot's parts.
pub mod palette {
    /// Strands of the "+" helix family.
    pub const STRAND_PLUS: [u8; 3] = [52, 84, 138];
    /// Strands of the "-" helix family.
    pub const STRAND_MINUS: [u8; 3] = [78, 96, 112];
    /// Crossings (pin joints).
    pub const CROSSING: [u8; 3] = [214, 214, 220];
    /// The sky behind everything (and the fog's colour).
    pub const BACKGROUND: [u8; 3] = [226, 232, 238];
}

/// Radii of a robot's crossings relative to its drawn strand radius.
pub const CROSSING_RADIUS_SCALE: f32 = 1.35;
/// Hoop cables are drawn thicker than strands so their colour reads.
pub const HOOP_RADIUS_SCALE: f32 = 1.6;

/// The tubes and styles of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneGeometry {
    /// Every tube, robot by robot (strands, hoops, crossings).
    pub tubes: Vec<TubeInstance>,
    /// `(robots,)` range of each robot's tubes in `tubes`.
    pub robot_tubes: Vec<Range<u32>>,
    /// The style table: per robot a "+" strand, a "-" strand and a crossing
    /// style (`3 r .. 3 r + 3`), then one style per hoop from `hoop_style_base`.
    pub styles: Vec<Style>,
    /// Index of hoop 0's style.
    pub hoop_style_base: u32,
    /// `(robots,)` drawn strand radius, m.
    pub strand_radius: Vec<f32>,
    /// `(robots,)` box of the rest positions (robot-local, m), tube radii included.
    pub rest_bounds: Vec<([f32; 3], [f32; 3])>,
}

/// The radius a robot's strands are drawn with: the strand (contact)
/// radius, but never thinner than 3 % of the cell's hoop diagonal `d` (so a
/// fine mesh stays visible) nor thicker than 12 % of it.
pub fn drawn_strand_radius(contact_radius: f64, d: f64) -> f32 {
    let (lo, hi) = (0.03 * d, 0.12 * d);
    if d > 0.0 && d.is_finite() {
        contact_radius.clamp(lo, hi) as f32
    } else {
        contact_radius as f32
    }
}

impl SceneGeometry {
    /// The tubes of `model`.
    pub fn new(model: &Model) -> SceneGeometry {
        let robots = model.robots.len();
        let hoop_style_base = 3 * robots as u32;
        let mut styles = Vec::with_capacity(3 * robots + model.hoops.len());
        let mut strand_radius = Vec::with_capacity(robots);
        let mut tubes = Vec::new();
        let mut robot_tubes = Vec::with_capacity(robots);
        let mut rest_bounds = Vec::with_capacity(robots);
        for (r, robot) in model.robots.iter().enumerate() {
            let radius = drawn_strand_radius(robot.params.contact_radius as f64, robot.cell.d);
            strand_radius.push(radius);
            let style = |rgb: [u8; 3], spec: f32, scale: f32| Style {
                colour: linear(rgb, spec),
                radius: [radius * scale, 0.0, 0.0, 0.0],
            };
            styles.push(style(palette::STRAND_PLUS, 0.35, 1.0));
            styles.push(style(palette::STRAND_MINUS, 0.35, 1.0));
            styles.push(style(palette::CROSSING, 0.5, CROSSING_RADIUS_SCALE));
            let start = tubes.len() as u32;
            let nodes = robot.nodes();
            // Strand segments: stretch constraints whose nodes are this robot's.
            let stretch: Vec<_> = robot
                .stretch_colours
                .iter()
                .flat_map(|c| c.start as usize..c.end as usize)
                .filter_map(|i| model.stretch.get(i))
                .filter(|c| nodes.contains(&(c.a as usize)) && nodes.contains(&(c.b as usize)))
                .collect();
            let rest = &model.rest_position[nodes.clone()];
            let axis_z = rest.iter().map(|p| p[2]).sum::<f32>() / rest.len().max(1) as f32;
            for c in stretch {
                let family = strand_family(model, robot.planar, axis_z, c.a, c.b);
                tubes.push(TubeInstance {
                    a: c.a,
                    b: c.b,
                    style: 3 * r as u32 + family,
                    kind: TUBE_STRAND,
                });
            }
            // Hoop cables: consecutive nodes of each path (closed paths wrap).
            for k in robot.hoops.start..robot.hoops.end {
                let Some(hoop) = model.hoops.get(k as usize) else {
                    continue;
                };
                let path_range = hoop.path_start as usize
                    ..(hoop.path_start as usize + hoop.path_len as usize)
                        .min(model.hoop_nodes.len());
                let Some(path) = model.hoop_nodes.get(path_range) else {
                    continue;
                };
                let segments = if hoop.closed {
                    path.len()
                } else {
                    path.len().saturating_sub(1)
                };
                for j in 0..segments {
                    if path.len() < 2 {
                        break;
                    }
                    tubes.push(TubeInstance {
                        a: path[j],
                        b: path[(j + 1) % path.len()],
                        style: hoop_style_base + k,
                        kind: TUBE_HOOP,
                    });
                }
            }
            // Crossings: every node of every ring, once.
            let mut seen = std::collections::HashSet::new();
            for ring in &robot.rings {
                for &n in ring {
                    if nodes.contains(&(n as usize)) && seen.insert(n) {
                        tubes.push(TubeInstance {
                            a: n,
                            b: n,
                            style: 3 * r as u32 + 2,
                            kind: TUBE_CROSSING,
                        });
                    }
                }
            }
            robot_tubes.push(start..tubes.len() as u32);
            let pad = radius * HOOP_RADIUS_SCALE;
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in &model.rest_position[nodes] {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k] - pad);
                    hi[k] = hi[k].max(p[k] + pad);
                }
            }
            if !lo[0].is_finite() {
                lo = [0.0; 3];
                hi = [0.0; 3];
            }
            rest_bounds.push((lo, hi));
        }
        for (k, hoop) in model.hoops.iter().enumerate() {
            let radius = model
                .robots
                .iter()
                .zip(&strand_radius)
                .find(|(robot, _)| robot.hoops.contains(&(k as u32)))
                .map_or(0.0, |(_, &r)| r);
            let state = if hoop.failed {
                HoopState::Failed
            } else {
                HoopState::Slack
            };
            styles.push(Style {
                colour: linear(state.srgb(), 0.45),
                radius: [radius * HOOP_RADIUS_SCALE, 0.0, 0.0, 0.0],
            });
        }
        SceneGeometry {
            tubes,
            robot_tubes,
            styles,
            hoop_style_base,
            strand_radius,
            rest_bounds,
        }
    }

    /// Robot `robot`'s rest box (robot-local, m) as f64 corners.
    pub fn rest_box(&self, robot: usize) -> (glam::DVec3, glam::DVec3) {
        let (lo, hi) = self
            .rest_bounds
            .get(robot)
            .copied()
            .unwrap_or(([0.0; 3], [0.0; 3]));
        (
            glam::DVec3::new(lo[0] as f64, lo[1] as f64, lo[2] as f64),
            glam::DVec3::new(hi[0] as f64, hi[1] as f64, hi[2] as f64),
        )
    }

    /// Sets hoop `k`'s colour to that of `state`.
    pub fn set_hoop_state(&mut self, k: usize, state: HoopState) {
        self.set_hoop_colour(k, state, 1.0);
    }

    /// Sets hoop (actuator) `k`'s colour to that of `state` for a command
    /// reaching `drive` ([`HoopState::shaded_srgb`]).
    pub fn set_hoop_colour(&mut self, k: usize, state: HoopState, drive: f32) {
        if let Some(style) = self.styles.get_mut(self.hoop_style_base as usize + k) {
            style.colour = linear(state.shaded_srgb(drive), 0.45);
        }
    }
}

/// 0 for a "+" strand, 1 for a "-" strand: the sign of the segment's turn
/// around the robot's axis (along x, at height `axis_z`) per unit length
/// along it, from the rest positions (planar chains: the sign of the slope
/// in the x-z plane).
fn strand_family(model: &Model, planar: bool, axis_z: f32, a: u32, b: u32) -> u32 {
    let (Some(pa), Some(pb)) = (
        model.rest_position.get(a as usize),
        model.rest_position.get(b as usize),
    ) else {
        return 0;
    };
    let dx = pb[0] - pa[0];
    let turn = if planar {
        pb[2] - pa[2]
    } else {
        let angle = |p: &[f32; 3]| (p[2] - axis_z).atan2(p[1]);
        let mut d = angle(pb) - angle(pa);
        if d > std::f32::consts::PI {
            d -= 2.0 * std::f32::consts::PI;
        } else if d < -std::f32::consts::PI {
            d += 2.0 * std::f32::consts::PI;
        }
        d
    };
    if turn * dx >= 0.0 {
        0
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prototype() -> Model {
        let s = crate::scenario::Scenario::prototype();
        match s.robot_spec() {
            Ok(spec) => crate::builder::build_batch(&[spec.clone(), spec]),
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn every_strand_segment_hoop_segment_and_crossing_is_one_tube() {
        let m = prototype();
        let g = SceneGeometry::new(&m);
        let of = |kind: u32| g.tubes.iter().filter(|t| t.kind == kind).count();
        assert_eq!(of(TUBE_STRAND), m.stretch.len());
        let hoop_segments: usize = m
            .hoops
            .iter()
            .map(|h| (if h.closed { h.path_len } else { h.path_len - 1 }) as usize)
            .sum();
        assert_eq!(of(TUBE_HOOP), hoop_segments);
        let crossings: usize = m
            .robots
            .iter()
            .map(|r| {
                r.rings
                    .iter()
                    .flatten()
                    .collect::<std::collections::HashSet<_>>()
                    .len()
            })
            .sum();
        assert_eq!(of(TUBE_CROSSING), crossings);
        // robot by robot, each range holding only that robot's nodes
        assert_eq!(g.robot_tubes.len(), 2);
        assert_eq!(g.robot_tubes[0].end, g.robot_tubes[1].start);
        for (r, range) in g.robot_tubes.iter().enumerate() {
            let nodes = m.robots[r].nodes();
            for t in &g.tubes[range.start as usize..range.end as usize] {
                assert!(nodes.contains(&(t.a as usize)) && nodes.contains(&(t.b as usize)));
                assert!((t.style as usize) < g.styles.len());
            }
        }
        // both helix families, in equal numbers
        let plus = g
            .tubes
            .iter()
            .filter(|t| t.kind == TUBE_STRAND && t.style % 3 == 0)
            .count();
        assert_eq!(2 * plus, of(TUBE_STRAND), "{plus} of {}", of(TUBE_STRAND));
        // the rest box holds every node
        let (lo, hi) = g.rest_box(0);
        for p in &m.rest_position[m.robots[0].nodes()] {
            for k in 0..3 {
                assert!(lo[k] <= p[k] as f64 && p[k] as f64 <= hi[k]);
            }
        }
    }

    #[test]
    fn hoop_styles_take_the_colour_of_their_state() {
        let m = prototype();
        let mut g = SceneGeometry::new(&m);
        let k = 3;
        g.set_hoop_state(k, HoopState::Contracting);
        let style = g.styles[g.hoop_style_base as usize + k];
        assert_eq!(
            style.colour[..3],
            linear(HoopState::Contracting.srgb(), 0.0)[..3]
        );
        assert!(style.radius[0] > g.strand_radius[0]);
        assert!((srgb_to_linear(255) - 1.0).abs() < 1e-6 && srgb_to_linear(0) == 0.0);
        // a weaker command pales the state's colour toward slack grey
        let c = HoopState::Contracting;
        assert_eq!(c.shaded_srgb(1.0), c.srgb());
        assert_eq!(c.shaded_srgb(0.0), HoopState::Slack.srgb());
        let half = c.shaded_srgb(0.5);
        assert_ne!(half, c.srgb());
        assert!(half[0] > c.srgb()[0] && half[0] < HoopState::Slack.srgb()[0]);
        assert_eq!(HoopState::Failed.shaded_srgb(0.2), HoopState::Failed.srgb());
        assert!((drawn_strand_radius(0.003, 0.05) - 0.003).abs() < 1e-9);
        assert!((drawn_strand_radius(1e-6, 0.05) - 0.0015).abs() < 1e-9);
    }
}
