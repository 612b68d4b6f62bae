//! The immutable model of a batch of robots: topology, rest values, masses,
//! constraint sets coloured for parallel projection, and the per-robot offset
//! table (MuJoCo's `mjModel`, Warp's `Model`).
//!
//! A batch is flat arrays with per-robot offsets, never a fixed stride: robots
//! of different topology (alpha changes the ring spacing and so the ring
//! count) sit side by side. Node indices inside constraints are *global*
//! (into the batch's node arrays); [`RobotInfo::robot_node_start`] gives the first
//! node of each robot.
//!
//! Constraint kinds (docs/physics.md, "Mesh"):
//! - strand stretch: `C = |x_a - x_b| - l0` (bars between crossings, split in
//!   `segments_per_bar` pieces), nearly inextensible;
//! - strand bend: for three consecutive nodes a, b, c along a strand, the
//!   sagitta `s = x_b - (x_a + x_c) / 2` keeps its rest length (see
//!   [`crate::cpu::bend`]); ring bend: the same on three neighbouring
//!   crossings of a ring, the braid's resistance to ovalising;
//! - return springs: tension-only axial springs, `C = max(0, |x_a - x_b| - l0)`;
//! - hoop actuators: a cable through a path of nodes whose tension is uniform
//!   (it slides through guides): `C = sum |x_{j+1} - x_j| - P_target <= 0`;
//! - hydrostatic volume: per chamber (a run of rings), the volume of the
//!   tube through the crossing rings stays at its rest value (`C = V - V_0`,
//!   see [`crate::cpu::volume`]);
//! - ground contact: plane `z = 0`, contact radius = strand radius;
//! - pipe contact: inside of a straight pipe along x ([`Pipe`]) or of a
//!   pipe route ([`crate::route::Route`]).

use crate::cam::TravellingWave;
pub use crate::layout::{
    BendConstraint, DistanceConstraint, Friction, VolumeChamber, MAX_HOOP_PATH, MAX_VOLUME_RINGS,
};
use std::ops::Range;

/// One hoop actuator: a cable through `node_count` nodes of `hoop_nodes`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hoop {
    /// First entry of this hoop's path in [`Model::hoop_nodes`].
    pub path_start: u32,
    /// Number of nodes on the path.
    pub path_len: u32,
    /// True when the path closes on itself (a ring); false for an open
    /// cable across a planar cell (the 2-D model's vertical diagonal).
    pub closed: bool,
    /// Path length at rest, `P_0`, in m.
    pub rest_perimeter: f32,
    /// Perimeter shortening at full activation (`w = 1`), in m: the number
    /// of cells on the path times `c_max`.
    pub max_shortening: f32,
    /// Axial position of the hoop from the tail, m (sets its phase).
    pub axial_position: f32,
    /// A failed actuator stays slack (cable slipped out of the cam head).
    pub failed: bool,
    /// XPBD compliance of the actuator along its path, m/N (0 = rigid, a
    /// cable on a cam; an SMA coil is a spring of stiffness 1 / compliance).
    pub compliance: f32,
    /// Which side of the body a hoop sector is on (`control.sectors`): the
    /// sign of its nodes' mean rest y, +1 left, -1 right, 0 for a whole
    /// hoop (or a sector on the centre line).
    pub lateral: f32,
    /// A longitudinal cable (`control.cables`) rather than a hoop: its
    /// target is `rest_perimeter - max_shortening w` as a hoop's, with
    /// `rest_perimeter` its free length at activation 0 (rest length plus
    /// slack); it follows its command only, never the wave.
    pub cable: bool,
}

/// Which way a hoop acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HoopMode {
    /// A cable: pulls the path shorter, never pushes (`C <= 0`).
    Pull,
    /// A hydraulic hoop (the paper's section IV.B): pushes the path longer
    /// against a contractile mesh, never pulls (`C >= 0`). Its tension is
    /// negative: a compressive push.
    Push,
}

/// The inside of a straight pipe along the robot's x axis (robot-local
/// frame; the robot is never re-centred across y, so the axis stays put).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pipe {
    /// Inner radius of the pipe wall, m.
    pub radius: f32,
    /// The axis' y and z, m.
    pub axis: [f32; 2],
}

/// Per-robot parameters of ground, gravity and actuation.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotParams {
    /// Gravity vector in m/s^2 (tilted to model an incline).
    pub gravity: [f32; 3],
    /// Whether the ground plane `z = 0` exists.
    pub ground: bool,
    /// Static Coulomb coefficient (-), forward (isotropic unless `friction`
    /// says otherwise).
    pub mu_static: f32,
    /// Kinetic Coulomb coefficient (-), forward.
    pub mu_kinetic: f32,
    /// Direction-dependent coefficients (setae); `None` = isotropic
    /// `mu_static`, `mu_kinetic`. Used by the ground and the pipe wall.
    pub friction: Option<Friction>,
    /// The straight pipe the robot is in, if any.
    pub pipe: Option<Pipe>,
    /// The pipe route the robot is in, if any (build frame: the frame of
    /// the rest positions; [`crate::cpu::pipe`]).
    pub route: Option<std::sync::Arc<crate::route::Route>>,
    /// Contact radius of every node (the strand radius), m.
    pub contact_radius: f32,
    /// The travelling wave driving the hoops.
    pub wave: TravellingWave,
    /// Maximum contraction per cell as a fraction of the cell's `d` (c_max / d).
    pub c_max_ratio: f64,
    /// Hoop mode.
    pub hoop_mode: HoopMode,
    /// First-order response time of the actuators, s (an SMA coil's
    /// heating and cooling): the activation follows the command as
    /// `dw/dt = (w_cmd - w) / tau`; 0 = it follows at once (a cam).
    pub hoop_response_time: f64,
    /// Velocity damping rate, 1/s (0 = none).
    pub damping: f32,
    /// Gauss-Seidel sweeps of the bend constraints per substep (>= 1):
    /// bending as stiff as the step (`omega h ~ 1`) is under-resolved by one
    /// sweep (docs/physics.md, "Bending: more sweeps").
    pub bend_iterations: u32,
    /// Strand solves and hoop projections again after the hoops, per
    /// substep (`solver.strand_passes`, [`crate::cpu::repass`]; 0 = none).
    pub strand_passes: u32,
    /// Viscous drag rate of the ground on a node touching it, 1/s: a
    /// tangential force `-m b v_t` (a wet or muddy substrate); 0 = none
    /// ([`crate::cpu::drag`]).
    pub ground_drag: f32,
    /// Time over which the contraction amplitude ramps from 0 to `c_max`
    /// at the start of a run (smoothstep), s; 0 = none.
    pub actuation_ramp: f64,
    /// Who commands the actuators, and their servo limit (`[control]`,
    /// [`crate::controller`]).
    pub control: crate::controller::ControlParams,
}

impl RobotParams {
    /// Whether the robot's sensors are measured at the end of every frame
    /// on the device too (ROBOT_SENSORS): a robot that records them or
    /// closes a loop ([`crate::controller::ControlParams::records_sensors`]),
    /// and a robot in a pipe route, whose per-ring contact force is the
    /// route's frame-mean wall force ([`crate::metrics::RouteSample::peak_ring_wall_force`]).
    pub fn measures_sensors(&self) -> bool {
        self.control.records_sensors() || self.route.is_some()
    }
}

/// The rest geometry of the four-bar cell of a robot (for the analytic model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellGeometry {
    /// Circumferential diagonal `d` in m (chord between ring neighbours).
    pub d: f64,
    /// Vertex angle `alpha` at the ends of `d`, rad.
    pub alpha: f64,
    /// Axial ring spacing `dz = e / 2`, m.
    pub ring_spacing: f64,
    /// Body length (first to last ring), m.
    pub body_length: f64,
}

/// One robot's entries in the batch arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotInfo {
    /// First node of this robot in the node arrays.
    pub robot_node_start: u32,
    /// Number of nodes.
    pub node_count: u32,
    /// Strand-chain colours as ranges of global indices into
    /// [`Model::stretch`], in order: colour `k` holds whole chains
    /// ([`RobotInfo::chain_colours`]`[k]`), so its constraints do share
    /// nodes (a chain's consecutive segments); its chains do not.
    pub stretch_colours: Vec<Range<u32>>,
    /// Strand-chain colours as ranges into [`Model::chains`]: no two chains
    /// of one colour share a node, so their direct solves run in parallel
    /// (docs/physics.md, "Strand stretch: a direct solve per chain").
    pub chain_colours: Vec<Range<u32>>,
    /// Colour ranges into [`Model::bend`].
    pub bend_colours: Vec<Range<u32>>,
    /// Colour ranges into [`Model::springs`].
    pub spring_colours: Vec<Range<u32>>,
    /// This robot's hoops in [`Model::hoops`] (one colour: hoops share no node).
    pub hoops: Range<u32>,
    /// This robot's volume chambers in [`Model::chambers`] (two colours:
    /// even and odd chambers, since neighbours share a ring).
    pub chambers: Range<u32>,
    /// Global index of the tracked node (a bottom crossing at mid length).
    pub tracked_node: u32,
    /// Rest geometry of the cell.
    pub cell: CellGeometry,
    /// Ground, gravity and actuation parameters.
    pub params: RobotParams,
    /// Total mass, kg.
    pub total_mass: f64,
    /// Rings of crossings (global node indices), tail to head; used by
    /// metrics and the quasi-static tests.
    pub rings: Vec<Vec<u32>>,
    /// Planar robots live in the x-z plane (y = 0).
    pub planar: bool,
}

impl RobotInfo {
    /// Global node range of this robot.
    pub fn nodes(&self) -> Range<usize> {
        self.robot_node_start as usize..(self.robot_node_start + self.node_count) as usize
    }

    /// The robot's longitudinal cables (`control.cables`): the last
    /// actuators of its range [`RobotInfo::hoops`], after the hoops.
    pub fn cable_count(&self) -> usize {
        self.params.control.cables.len()
    }

    /// The robot's hoops (and hoop sectors), without its cables: global
    /// indices into [`Model::hoops`].
    pub fn ring_hoops(&self) -> Range<usize> {
        let end = self.hoops.end as usize - self.cable_count();
        self.hoops.start as usize..end.max(self.hoops.start as usize)
    }
}

/// The immutable model of a batch.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Model {
    /// Per-robot table.
    pub robots: Vec<RobotInfo>,
    /// `(total_nodes,)` rest positions in m, robot-local frame (body centred
    /// on x = 0, tail toward -x, head toward +x, ground at z = 0).
    pub rest_position: Vec<[f32; 3]>,
    /// `(total_nodes,)` inverse masses in 1/kg (0 = fixed).
    pub inv_mass: Vec<f32>,
    /// `(total_stretch,)` strand stretch constraints, sorted by robot, then
    /// chain colour, then chain, each chain's segments in order along the
    /// strand (segment `i`'s node `b` is segment `i + 1`'s node `a`).
    pub stretch: Vec<DistanceConstraint>,
    /// `(total_chains,)` strand chains: ranges of global indices into
    /// [`Model::stretch`], sorted by robot then chain colour.
    pub chains: Vec<Range<u32>>,
    /// `(total_bend,)` strand bend (sagitta) constraints, sorted by robot then colour.
    pub bend: Vec<BendConstraint>,
    /// `(total_springs,)` tension-only return springs, sorted by robot then colour.
    pub springs: Vec<DistanceConstraint>,
    /// `(total_hoops,)` hoop actuators.
    pub hoops: Vec<Hoop>,
    /// `(total_hoop_path_nodes,)` global node indices of hoop paths.
    pub hoop_nodes: Vec<u32>,
    /// `(total_chambers,)` hydrostatic volume chambers.
    pub chambers: Vec<VolumeChamber>,
}

impl Model {
    /// Total number of nodes in the batch.
    pub fn node_count(&self) -> usize {
        self.rest_position.len()
    }

    /// Appends the robots of `other` to this batch (offsets shifted).
    pub fn append(&mut self, other: &Model) {
        let node_shift = self.rest_position.len() as u32;
        let stretch_shift = self.stretch.len() as u32;
        let chain_shift = self.chains.len() as u32;
        let bend_shift = self.bend.len() as u32;
        let spring_shift = self.springs.len() as u32;
        let hoop_shift = self.hoops.len() as u32;
        let path_shift = self.hoop_nodes.len() as u32;
        let chamber_shift = self.chambers.len() as u32;
        let shift_ranges = |r: &[Range<u32>], s: u32| -> Vec<Range<u32>> {
            r.iter().map(|c| c.start + s..c.end + s).collect()
        };
        for robot in &other.robots {
            let mut robot = robot.clone();
            robot.robot_node_start += node_shift;
            robot.stretch_colours = shift_ranges(&robot.stretch_colours, stretch_shift);
            robot.chain_colours = shift_ranges(&robot.chain_colours, chain_shift);
            robot.bend_colours = shift_ranges(&robot.bend_colours, bend_shift);
            robot.spring_colours = shift_ranges(&robot.spring_colours, spring_shift);
            robot.hoops = robot.hoops.start + hoop_shift..robot.hoops.end + hoop_shift;
            robot.chambers =
                robot.chambers.start + chamber_shift..robot.chambers.end + chamber_shift;
            robot.tracked_node += node_shift;
            for ring in &mut robot.rings {
                for n in ring.iter_mut() {
                    *n += node_shift;
                }
            }
            self.robots.push(robot);
        }
        self.rest_position.extend_from_slice(&other.rest_position);
        self.inv_mass.extend_from_slice(&other.inv_mass);
        let shift_c = |c: &DistanceConstraint| DistanceConstraint {
            a: c.a + node_shift,
            b: c.b + node_shift,
            ..*c
        };
        self.stretch.extend(other.stretch.iter().map(shift_c));
        self.chains.extend(
            other
                .chains
                .iter()
                .map(|c| c.start + stretch_shift..c.end + stretch_shift),
        );
        self.bend.extend(other.bend.iter().map(|c| BendConstraint {
            a: c.a + node_shift,
            b: c.b + node_shift,
            c: c.c + node_shift,
            ..*c
        }));
        self.springs.extend(other.springs.iter().map(shift_c));
        self.hoops.extend(other.hoops.iter().map(|h| Hoop {
            path_start: h.path_start + path_shift,
            ..*h
        }));
        self.hoop_nodes
            .extend(other.hoop_nodes.iter().map(|n| n + node_shift));
        self.chambers.extend_from_slice(&other.chambers);
    }

    /// A batch holding `models`' robots in order.
    pub fn batch(models: &[Model]) -> Model {
        let mut batch = Model::default();
        for m in models {
            batch.append(m);
        }
        batch
    }
}

/// Two constraints of one colour that share a node: projected in parallel
/// on the GPU they would race (and on the CPU the colour would not be what
/// the GPU computes). Found by [`Model::check_colouring`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColourConflict {
    /// The constraint set: `stretch`, `bend`, `springs`, `hoops` or `volume`.
    pub set: &'static str,
    /// Robot index in the batch.
    pub robot: usize,
    /// Colour within the set (hoops: 0, or 0 even and 1 odd sectors;
    /// volume: 0 even, 1 odd chambers).
    pub colour: usize,
    /// The shared node (global index).
    pub node: u32,
    /// The two constraints that share it, in the order they are projected,
    /// as indices into the set's array of the model ([`Model::chains`] for
    /// stretch, [`Model::bend`], [`Model::springs`], [`Model::hoops`],
    /// [`Model::chambers`]).
    pub constraints: [usize; 2],
}

impl std::fmt::Display for ColourConflict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = if self.set == "stretch" {
            "strand chains"
        } else {
            "constraints"
        };
        write!(
            f,
            "robot {}: {} {what} {} and {} of colour {} share node {} (they would be \
             projected at once and race on a GPU; e.g. two hoops on one ring)",
            self.robot, self.set, self.constraints[0], self.constraints[1], self.colour, self.node
        )
    }
}

impl Model {
    /// The colours the hoops of `robot` are projected in, as
    /// src/cpu/hoops.rs orders them: whole hoops share no node and are one
    /// colour; sectored hoops (`control.sectors` > 1) share their end
    /// crossings with their neighbours and run even sectors, then odd (two
    /// colours). The GPU's hoops stage (shaders/hoops.wgsl) projects one
    /// colour, or two for ROBOT_SECTORS, so
    /// [`crate::gpu::buffers::PackedBatch::pack`] refuses a one-colour
    /// robot with sectors. These are the colours of
    /// [`RobotInfo::ring_hoops`]; each longitudinal cable after them is a
    /// colour of its own (it crosses the hoops' rings), projected in order
    /// ([`Model::hoop_colour_sets`]).
    pub fn hoop_colours(robot: &RobotInfo) -> usize {
        if robot.params.control.sectors > 1 {
            2
        } else {
            1
        }
    }

    /// The hoop colours of `robot` in the order the hoops stage projects
    /// them (src/cpu/hoops.rs, shaders/hoops.wgsl): the ring hoops'
    /// colours ([`Model::hoop_colours`]: every hoop, or even then odd
    /// sectors), then one colour per longitudinal cable; each colour as
    /// global indices into [`Model::hoops`].
    pub fn hoop_colour_sets(robot: &RobotInfo) -> Vec<Vec<usize>> {
        let rings = robot.ring_hoops();
        let colours = Self::hoop_colours(robot);
        let mut sets: Vec<Vec<usize>> = (0..colours)
            .map(|c| (rings.start + c..rings.end).step_by(colours).collect())
            .collect();
        sets.extend((rings.end..robot.hoops.end as usize).map(|k| vec![k]));
        sets
    }

    /// Checks that no two constraints of one colour share a node, for
    /// every robot and every constraint set: stretch (strand chains),
    /// bend and spring colours, the hoops ([`Model::hoop_colours`]: their
    /// paths must be disjoint) and the two colours of volume chambers
    /// (even, odd).
    pub fn check_colouring(&self) -> Result<(), ColourConflict> {
        // the colour a node was last claimed by, as a stamp (no clearing),
        // and the constraint that claimed it
        let mut stamp = vec![(u32::MAX, 0usize); self.node_count()];
        let mut next = 0u32;
        let mut claim =
            |items: &mut dyn Iterator<Item = (usize, u32)>| -> Option<(u32, [usize; 2])> {
                let id = next;
                next += 1;
                for (item, n) in items {
                    let (colour, owner) = stamp[n as usize];
                    if colour == id && owner != item {
                        return Some((n, [owner, item]));
                    }
                    stamp[n as usize] = (id, item);
                }
                None
            };
        for (r, robot) in self.robots.iter().enumerate() {
            let conflict = |set, colour, (node, constraints)| ColourConflict {
                set,
                robot: r,
                colour,
                node,
                constraints,
            };
            // A chain's nodes: its first segment's `a`, then every segment's `b`.
            for (k, colour) in robot.chain_colours.iter().enumerate() {
                let mut nodes = (colour.start as usize..colour.end as usize).flat_map(|i| {
                    let chain = &self.chains[i];
                    let segments = &self.stretch[chain.start as usize..chain.end as usize];
                    segments
                        .first()
                        .map(|c| c.a)
                        .into_iter()
                        .chain(segments.iter().map(|c| c.b))
                        .map(move |n| (i, n))
                });
                if let Some(found) = claim(&mut nodes) {
                    return Err(conflict("stretch", k, found));
                }
            }
            for (k, c) in robot.spring_colours.iter().enumerate() {
                let mut nodes = (c.start as usize..c.end as usize)
                    .flat_map(|i| [self.springs[i].a, self.springs[i].b].map(|n| (i, n)));
                if let Some(found) = claim(&mut nodes) {
                    return Err(conflict("springs", k, found));
                }
            }
            for (k, c) in robot.bend_colours.iter().enumerate() {
                let mut nodes = (c.start as usize..c.end as usize).flat_map(|i| {
                    let b = &self.bend[i];
                    [b.a, b.b, b.c].map(|n| (i, n))
                });
                if let Some(found) = claim(&mut nodes) {
                    return Err(conflict("bend", k, found));
                }
            }
            for (colour, set) in Self::hoop_colour_sets(robot).iter().enumerate() {
                let mut paths = set.iter().flat_map(|&k| {
                    let h = &self.hoops[k];
                    self.hoop_nodes[h.path_start as usize..(h.path_start + h.path_len) as usize]
                        .iter()
                        .map(move |&n| (k, n))
                });
                if let Some(found) = claim(&mut paths) {
                    return Err(conflict("hoops", colour, found));
                }
            }
            for parity in 0..2 {
                let mut nodes = (robot.chambers.start as usize + parity
                    ..robot.chambers.end as usize)
                    .step_by(2)
                    .flat_map(|k| {
                        let c = &self.chambers[k];
                        robot.rings[c.first_ring as usize..=c.last_ring as usize]
                            .iter()
                            .flatten()
                            .map(move |&n| (k, n))
                    });
                if let Some(found) = claim(&mut nodes) {
                    return Err(conflict("volume", parity, found));
                }
            }
        }
        Ok(())
    }
}

/// Strand chains coloured so that no two chains of one colour share a node:
/// the stretch constraints reordered by colour (each chain's segments kept
/// together and in order), the chains as ranges into the result, the colours
/// as ranges of chains and as ranges of stretch constraints.
pub struct ColouredChains {
    /// Stretch constraints by colour, then chain.
    pub stretch: Vec<DistanceConstraint>,
    /// Chains: ranges into `stretch`.
    pub chains: Vec<Range<u32>>,
    /// Colours: ranges into `chains`.
    pub chain_colours: Vec<Range<u32>>,
    /// Colours: ranges into `stretch`.
    pub stretch_colours: Vec<Range<u32>>,
}

/// Greedy colouring of strand chains (`chains`: ranges into `stretch`, each
/// a path whose segment `i` ends at segment `i + 1`'s start) so that no two
/// chains of one colour share a node.
pub fn colour_chains(
    stretch: &[DistanceConstraint],
    chains: &[Range<u32>],
    node_count: usize,
) -> ColouredChains {
    let nodes_of = |chain: &Range<u32>| {
        let segments = &stretch[chain.start as usize..chain.end as usize];
        for w in segments.windows(2) {
            assert_eq!(
                w[0].b, w[1].a,
                "a strand chain's segments must follow each other"
            );
        }
        let mut nodes: Vec<u32> = segments.first().map(|c| c.a).into_iter().collect();
        nodes.extend(segments.iter().map(|c| c.b));
        nodes
    };
    let (colour_of, colours) = greedy_colours(chains.iter().map(nodes_of), node_count);
    let mut out = ColouredChains {
        stretch: Vec::with_capacity(stretch.len()),
        chains: Vec::with_capacity(chains.len()),
        chain_colours: Vec::with_capacity(colours),
        stretch_colours: Vec::with_capacity(colours),
    };
    for colour in 0..colours {
        let first_chain = out.chains.len() as u32;
        let first_segment = out.stretch.len() as u32;
        for (chain, _) in chains.iter().zip(&colour_of).filter(|(_, &k)| k == colour) {
            let start = out.stretch.len() as u32;
            out.stretch
                .extend_from_slice(&stretch[chain.start as usize..chain.end as usize]);
            out.chains.push(start..out.stretch.len() as u32);
        }
        out.chain_colours.push(first_chain..out.chains.len() as u32);
        out.stretch_colours
            .push(first_segment..out.stretch.len() as u32);
    }
    out
}

/// The first colour free at every node of each item (`node_sets`: the
/// nodes each item moves), so that no two items of one colour share a node;
/// returns each item's colour and the number of colours.
fn greedy_colours<N: AsRef<[u32]>>(
    node_sets: impl Iterator<Item = N>,
    node_count: usize,
) -> (Vec<usize>, usize) {
    // colours used at each node, as a bit set of up to 64 colours
    let mut used: Vec<u64> = vec![0; node_count];
    let mut colour_of = Vec::new();
    let mut colours = 0usize;
    for nodes in node_sets {
        let nodes = nodes.as_ref();
        let taken = nodes.iter().fold(0u64, |acc, &n| acc | used[n as usize]);
        let colour = (!taken).trailing_zeros() as usize;
        assert!(colour < 64, "more than 64 colours needed");
        for &n in nodes {
            used[n as usize] |= 1 << colour;
        }
        colour_of.push(colour);
        colours = colours.max(colour + 1);
    }
    (colour_of, colours)
}

/// Greedy colouring so that no two constraints of one colour share a node.
/// `nodes` lists the nodes a constraint moves. Returns the constraints
/// reordered by colour and the colour ranges (indices local to the result).
pub fn colour_constraints<T: Copy, const K: usize>(
    constraints: &[T],
    node_count: usize,
    nodes: impl Fn(&T) -> [u32; K],
) -> (Vec<T>, Vec<Range<u32>>) {
    let (colour_of, colours) = greedy_colours(constraints.iter().map(nodes), node_count);
    let mut ordered = Vec::with_capacity(constraints.len());
    let mut ranges = Vec::with_capacity(colours);
    for colour in 0..colours {
        let start = ordered.len() as u32;
        ordered.extend(
            constraints
                .iter()
                .zip(&colour_of)
                .filter(|(_, &k)| k == colour)
                .map(|(c, _)| *c),
        );
        ranges.push(start..ordered.len() as u32);
    }
    (ordered, ranges)
}
