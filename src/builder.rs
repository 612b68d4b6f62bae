//! Builds robots into a [`Model`]: the braided cylinder of docs/physics.md, "Mesh"
//! and the paper's planar chain of four-bar cells (its 2-D simulation, Fig. 5).
//!
//! **Braided cylinder.** Rest radius `R`, `N` strands per helix family,
//! vertex angle `alpha`. Crossing nodes lie on rings; ring `i` sits at axial
//! position `x_i = i dz` and holds `N` nodes at angles
//! `theta_ij = 2 pi (j + (i mod 2) / 2) / N`. A "+" strand runs from node
//! `(i, j)` to the node of ring `i + 1` at `theta + pi / N`, a "-" strand to
//! `theta - pi / N`. The cell's d-diagonal is the chord between ring
//! neighbours, `d = 2 R sin(pi / N)`, and its e-diagonal spans rings `i - 1`
//! to `i + 1`, so `dz = e / 2 = (d / 2) tan(alpha / 2)` (eq. 7).
//! Bars between crossings are split into `segments_per_bar` pieces whose
//! inner nodes lie on the helix, so every bend triple is bent at rest.
//!
//! **Compliances.** A segment of length `l` has stretch stiffness `E A / l`
//! (compliance `l / (E A)`). A bend triple of two segments of length `l` has
//! hinge stiffness `E I / l`; its sagitta moves by `l / 2` per radian of
//! turning, so the sagitta stiffness is `4 E I / l^3` (see [`crate::cpu::bend`]).

use crate::cam::TravellingWave;
use crate::model::{
    colour_chains, colour_constraints, BendConstraint, CellGeometry, ColouredChains,
    DistanceConstraint, Hoop, HoopMode, Model, RobotInfo, RobotParams, VolumeChamber,
};
use glam::{DVec3, Vec3};
use std::f64::consts::PI;

/// Where hoop actuators sit.
#[derive(Debug, Clone, PartialEq)]
pub enum ActuatorLayout {
    /// `n` actuators spread evenly along the body (ring nearest to the centre
    /// of each of `n` equal bays).
    Count(usize),
    /// One actuator on every ring (the continuous mesh, the theoretical maximum).
    EveryRing,
    /// Explicit ring indices, tail = 0.
    Rings(Vec<usize>),
}

/// Material of the strands and springs, and the lumped hardware masses.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Strand radius in m (also the contact radius).
    pub strand_radius: f64,
    /// Strand linear density in kg/m.
    pub linear_density: f64,
    /// Young's modulus of the strand in Pa.
    pub youngs_modulus: f64,
    /// Multiplies the bending stiffness E I (1 = solid round strand).
    pub bend_stiffness_scale: f64,
    /// Return-spring stiffness in N/m per spring (0 = none).
    pub spring_stiffness: f64,
    /// Pre-strain of the return springs: rest length = rest gap / (1 + preload).
    pub spring_preload: f64,
    /// Contractile bands between neighbouring crossings of every ring, N/m
    /// (0 = none); rest length the fully contracted chord `d (1 - c_max)`.
    pub ring_spring_stiffness: f64,
    /// Hardware mass per hoop actuator, kg (spread over its ring).
    pub hoop_mass: f64,
    /// Head mass (motor and cam), kg, on the head ring.
    pub head_mass: f64,
    /// Tail mass, kg, on the tail ring.
    pub tail_mass: f64,
}

/// Geometry of a braided cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct BraidedCylinder {
    /// Rest radius `R` in m.
    pub rest_radius: f64,
    /// Body length in m; the ring count is `round(length / dz) + 1`.
    pub length: f64,
    /// Strands per helix family `N` (>= 3).
    pub strands_per_family: usize,
    /// Vertex angle `alpha` at the ends of `d`, rad.
    pub alpha: f64,
    /// Pieces each bar between crossings is split into (>= 1).
    pub segments_per_bar: usize,
}

impl BraidedCylinder {
    /// The cell's hoop diagonal, the chord between ring neighbours,
    /// `d = 2 R sin(pi / N)`, m.
    pub fn hoop_diagonal(&self) -> f64 {
        2.0 * self.rest_radius * (PI / self.strands_per_family as f64).sin()
    }

    /// Axial ring spacing `dz = (d / 2) tan(alpha / 2)` (eq. 7), m: the
    /// e-diagonal of a cell spans two ring spacings.
    pub fn ring_spacing(&self) -> f64 {
        0.5 * self.hoop_diagonal() * (0.5 * self.alpha).tan()
    }

    /// Rings of crossings, `round(length / dz) + 1`, at least 3.
    pub fn ring_count(&self) -> usize {
        ((self.length / self.ring_spacing()).round() as usize + 1).max(3)
    }
}

/// Geometry of the planar chain of four-bar cells (the paper's 2-D model).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarChain {
    /// Number of cells in the chain.
    pub cells: usize,
    /// Vertical diagonal `d` of a cell in m (the actuated one).
    pub d: f64,
    /// Vertex angle `alpha` at the ends of `d`, rad.
    pub alpha: f64,
    /// Pieces each bar is split into (2 = the paper's torsional spring).
    pub segments_per_bar: usize,
}

/// Everything needed to build one robot.
#[derive(Debug, Clone, PartialEq)]
pub enum Body {
    /// A braided cylinder.
    Cylinder(BraidedCylinder),
    /// A planar chain of four-bar cells in the x-z plane.
    Chain(PlanarChain),
}

/// A hydrostatic skeleton: the enclosed volume of each chamber is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeSpec {
    /// Chambers of equal length (1 = the whole body, fluid flows freely).
    pub chambers: usize,
    /// Bulk modulus of the fluid, Pa.
    pub bulk_modulus: f64,
}

/// A full robot description.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Body geometry.
    pub body: Body,
    /// Material and masses.
    pub material: Material,
    /// Actuator placement (cylinder; the chain has one per cell).
    pub actuators: ActuatorLayout,
    /// Indices (0-based, tail to head) of actuators that stay slack.
    pub failed_actuators: Vec<usize>,
    /// The hydrostatic volume constraint (cylinder only), if any.
    pub volume: Option<VolumeSpec>,
    /// Stiffness of each actuator along its path, N/m (0 = rigid).
    pub hoop_stiffness: f64,
    /// Ground, gravity, wave.
    pub params: RobotParams,
    /// `solver.strand_passes = "auto"`: the builder sets
    /// `params.strand_passes` from the built mesh
    /// ([`crate::substep::auto_strand_passes`]).
    pub auto_strand_passes: bool,
}

/// Bending stiffness `E I` of a strand (round section), N m^2.
fn bend_ei(material: &Material) -> f64 {
    material.bend_stiffness_scale * material.youngs_modulus * PI * material.strand_radius.powi(4)
        / 4.0
}

/// Accumulates nodes and constraints of one robot.
struct Sketch {
    position: Vec<DVec3>,
    mass: Vec<f64>,
    stretch: Vec<DistanceConstraint>,
    bend: Vec<BendConstraint>,
    springs: Vec<DistanceConstraint>,
    /// Rest length of each spring as a fraction of its rest distance.
    spring_rest_factor: Vec<f64>,
    /// Node lists of the strands and their bending stiffness E I.
    strands: Vec<(Vec<u32>, f64)>,
}

impl Sketch {
    fn new() -> Self {
        Sketch {
            position: Vec::new(),
            mass: Vec::new(),
            stretch: Vec::new(),
            bend: Vec::new(),
            springs: Vec::new(),
            spring_rest_factor: Vec::new(),
            strands: Vec::new(),
        }
    }

    fn add_node(&mut self, p: DVec3) -> u32 {
        self.position.push(p);
        self.mass.push(0.0);
        (self.position.len() - 1) as u32
    }

    fn distance(&self, a: u32, b: u32) -> f64 {
        (self.position[a as usize] - self.position[b as usize]).length()
    }

    /// Adds a strand through `nodes` (in order): stretch per segment, bend per
    /// triple, mass from the linear density.
    fn add_strand(&mut self, nodes: &[u32], material: &Material) {
        let area = PI * material.strand_radius.powi(2);
        let ea = material.youngs_modulus * area;
        let ei = bend_ei(material);
        for w in nodes.windows(2) {
            let l = self.distance(w[0], w[1]);
            self.stretch.push(DistanceConstraint {
                a: w[0],
                b: w[1],
                rest_length: l as f32,
                compliance: (l / ea) as f32,
            });
            let m = material.linear_density * l;
            self.mass[w[0] as usize] += 0.5 * m;
            self.mass[w[1] as usize] += 0.5 * m;
        }
        self.strands.push((nodes.to_vec(), ei));
    }

    /// Bend constraints on every strand triple, once all strands exist.
    fn add_bends(&mut self) {
        for (nodes, ei) in &self.strands {
            for w in nodes.windows(3) {
                let p0 = self.position[w[0] as usize];
                let p1 = self.position[w[1] as usize];
                let p2 = self.position[w[2] as usize];
                let l = 0.5 * ((p1 - p0).length() + (p2 - p1).length());
                // Hinge stiffness E I / l; the sagitta moves l/2 per radian.
                let k = 4.0 * ei / l.powi(3);
                self.bend.push(BendConstraint {
                    a: w[0],
                    b: w[1],
                    c: w[2],
                    rest_sagitta: 0.0,
                    compliance: (1.0 / k) as f32,
                });
            }
        }
    }

    /// A tension-only spring whose rest length is `rest_factor` times the
    /// nodes' rest distance.
    fn add_spring(&mut self, a: u32, b: u32, stiffness: f64, rest_factor: f64) {
        if stiffness > 0.0 {
            self.springs.push(DistanceConstraint {
                a,
                b,
                rest_length: (self.distance(a, b) * rest_factor) as f32,
                compliance: (1.0 / stiffness) as f32,
            });
            self.spring_rest_factor.push(rest_factor);
        }
    }
}

/// A built robot before it joins a batch.
struct Built {
    sketch: Sketch,
    hoops: Vec<(Vec<u32>, bool, f64, f64)>, // path, closed, cells on path, axial position
    /// Paths of the longitudinal cables (`control.cables`).
    cables: Vec<Vec<u32>>,
    rings: Vec<Vec<u32>>,
    tracked_node: u32,
    cell: CellGeometry,
    planar: bool,
}

fn build_cylinder(geo: &BraidedCylinder, spec: &RobotSpec) -> Built {
    let material = &spec.material;
    let n = geo.strands_per_family;
    let r = geo.rest_radius;
    let d = geo.hoop_diagonal();
    let dz = geo.ring_spacing();
    let ring_count = geo.ring_count();
    let lift = r + material.strand_radius;
    let surface = |x: f64, theta: f64| DVec3::new(x, r * theta.cos(), lift + r * theta.sin());
    let theta = |i: usize, j: f64| 2.0 * PI * (j + (i % 2) as f64 * 0.5) / n as f64;

    let mut sketch = Sketch::new();
    let mut rings = Vec::with_capacity(ring_count);
    for i in 0..ring_count {
        let ring: Vec<u32> = (0..n)
            .map(|j| sketch.add_node(surface(i as f64 * dz, theta(i, j as f64))))
            .collect();
        rings.push(ring);
    }
    // Sub-nodes of each bar on the helix, then strands ring to ring.
    let s = geo.segments_per_bar.max(1);
    // For each family, strand k starts at node (0, k) and winds by +/- half a
    // cell per ring: ring i holds it at index j_i (mod n).
    for family in [1i64, -1i64] {
        for k in 0..n {
            let mut nodes = Vec::new();
            let mut j = k as f64; // angle index in units of 2 pi / n, half steps
            for i in 0..ring_count {
                // ring i's node at angle index j (j includes the ring's half offset)
                let jj = j - (i % 2) as f64 * 0.5;
                let idx = jj.round().rem_euclid(n as f64) as usize;
                nodes.push(rings[i][idx]);
                if i + 1 < ring_count {
                    let th0 = 2.0 * PI * j / n as f64;
                    let dth = family as f64 * PI / n as f64;
                    for q in 1..s {
                        let f = q as f64 / s as f64;
                        let p = surface((i as f64 + f) * dz, th0 + f * dth);
                        nodes.push(sketch.add_node(p));
                    }
                    j += family as f64 * 0.5;
                }
            }
            sketch.add_strand(&nodes, material);
        }
    }
    // Ring bending: the sagitta of every three neighbouring crossings of a
    // ring, with the strand's hinge stiffness at the chord length d: the
    // braid's resistance to ovalising. Strand bending alone holds only how
    // much each helix curves, not toward where, and lets the tube flatten
    // under its own weight.
    let ei_ring = bend_ei(material);
    let k_ring = 4.0 * ei_ring / d.powi(3);
    for ring in &rings {
        for j in 0..n {
            sketch.bend.push(BendConstraint {
                a: ring[(j + n - 1) % n],
                b: ring[j],
                c: ring[(j + 1) % n],
                rest_sagitta: 0.0,
                compliance: (1.0 / k_ring) as f32,
            });
        }
    }
    // Return springs: same angle, rings i and i + 2.
    let preload = 1.0 / (1.0 + material.spring_preload);
    for i in 0..ring_count.saturating_sub(2) {
        for j in 0..n {
            sketch.add_spring(
                rings[i][j],
                rings[i + 2][j],
                material.spring_stiffness,
                preload,
            );
        }
    }
    // Contractile bands around every ring (the mesh hydraulic hoops push
    // against), slack only at full contraction.
    let contracted = 1.0 - spec.params.c_max_ratio;
    for ring in &rings {
        for j in 0..n {
            sketch.add_spring(
                ring[j],
                ring[(j + 1) % n],
                material.ring_spring_stiffness,
                contracted,
            );
        }
    }
    // Actuators.
    let hoop_rings: Vec<usize> = match &spec.actuators {
        ActuatorLayout::EveryRing => (0..ring_count).collect(),
        ActuatorLayout::Count(count) => {
            let count = (*count).max(1);
            let mut v: Vec<usize> = (0..count)
                .map(|k| {
                    let centre = (k as f64 + 0.5) * (ring_count - 1) as f64 / count as f64;
                    centre.round() as usize
                })
                .collect();
            v.dedup();
            v
        }
        ActuatorLayout::Rings(v) => v.iter().copied().filter(|&i| i < ring_count).collect(),
    };
    let sectors = (spec.params.control.sectors as usize).max(1);
    let hoops = if sectors == 1 {
        hoop_rings
            .iter()
            .map(|&i| (rings[i].clone(), true, n as f64, i as f64 * dz))
            .collect::<Vec<_>>()
    } else {
        // Each hoop split into `sectors` open cables along its ring, from
        // the ring's top crossing (largest z) on: 2 = right and left
        // halves, 4 = quadrants. Neighbouring sectors share their end
        // crossings (the cables' anchors). A ring with no crossing on top
        // (every other ring of the braid) starts at the first of its two
        // highest.
        let m = n / sectors;
        let mut v = Vec::new();
        for &i in &hoop_rings {
            let ring = &rings[i];
            let z = |j: usize| sketch.position[ring[j] as usize].z;
            let highest = (0..n).map(z).fold(f64::NEG_INFINITY, f64::max);
            let top = (0..n).find(|&j| highest - z(j) < 1e-9 * r).unwrap_or(0);
            for s in 0..sectors {
                let path: Vec<u32> = (0..=m).map(|q| ring[(top + s * m + q) % n]).collect();
                v.push((path, false, m as f64, i as f64 * dz));
            }
        }
        v
    };
    let cables = spec
        .params
        .control
        .cables
        .iter()
        .map(|c| cable_path(c, &rings, n))
        .collect();
    for &i in &hoop_rings {
        for &node in &rings[i] {
            sketch.mass[node as usize] += material.hoop_mass / n as f64;
        }
    }
    for &node in &rings[ring_count - 1] {
        sketch.mass[node as usize] += material.head_mass / n as f64;
    }
    for &node in &rings[0] {
        sketch.mass[node as usize] += material.tail_mass / n as f64;
    }
    let mid = &rings[ring_count / 2];
    let tracked_node = *mid
        .iter()
        .min_by(|a, b| {
            let za = sketch.position[**a as usize].z;
            let zb = sketch.position[**b as usize].z;
            za.total_cmp(&zb)
        })
        .unwrap_or(&mid[0]);
    Built {
        sketch,
        hoops,
        cables,
        rings,
        tracked_node,
        cell: CellGeometry {
            d,
            alpha: geo.alpha,
            ring_spacing: dz,
            body_length: (ring_count - 1) as f64 * dz,
        },
        planar: false,
    }
}

/// The path of a longitudinal cable (docs/control.md, "Longitudinal
/// cables"): on every ring from `from_ring` to `to_ring` the crossing
/// nearest the side's azimuth. Ring `i`'s crossing `j` sits at `theta =
/// 2 pi (j + (i mod 2) / 2) / n` ([`build_cylinder`]), so a side through
/// the crossings of even rings passes between two crossings of each odd
/// ring: such a ring is skipped (the cable runs straight past it), except
/// at an end, where the cable is anchored on the first of the two.
fn cable_path(cable: &crate::controller::Cable, rings: &[Vec<u32>], n: usize) -> Vec<u32> {
    let last = rings.len() - 1;
    let (a, b) = (cable.from_ring.min(last), cable.to_ring.min(last));
    let phi = cable.side.azimuth();
    let ring_order: Vec<usize> = if a <= b {
        (a..=b).collect()
    } else {
        (b..=a).rev().collect()
    };
    let mut path = Vec::new();
    for i in ring_order {
        // angular distance of each crossing from the side, in cells
        let distance = |j: usize| {
            let theta = (j as f64 + (i % 2) as f64 * 0.5) / n as f64;
            let d = (theta - phi / (2.0 * PI)).rem_euclid(1.0);
            d.min(1.0 - d) * n as f64
        };
        let nearest = (0..n).map(distance).fold(f64::INFINITY, f64::min);
        let on: Vec<usize> = (0..n).filter(|&j| distance(j) - nearest < 1e-9).collect();
        if on.len() == 1 || i == a || i == b {
            path.push(rings[i][on[0]]);
        }
    }
    path
}

fn build_chain(geo: &PlanarChain, spec: &RobotSpec) -> Built {
    let material = &spec.material;
    let d = geo.d;
    let e = d * (0.5 * geo.alpha).tan();
    let z0 = material.strand_radius;
    let mut sketch = Sketch::new();
    let cells = geo.cells.max(1);
    let shared: Vec<u32> = (0..=cells)
        .map(|k| sketch.add_node(DVec3::new(k as f64 * e, 0.0, z0 + 0.5 * d)))
        .collect();
    let top: Vec<u32> = (0..cells)
        .map(|k| sketch.add_node(DVec3::new((k as f64 + 0.5) * e, 0.0, z0 + d)))
        .collect();
    let bottom: Vec<u32> = (0..cells)
        .map(|k| sketch.add_node(DVec3::new((k as f64 + 0.5) * e, 0.0, z0)))
        .collect();
    let s = geo.segments_per_bar.max(1);
    // Bars with sub-nodes, keyed by (from, to).
    let bar = |sketch: &mut Sketch, a: u32, b: u32| -> Vec<u32> {
        let pa = sketch.position[a as usize];
        let pb = sketch.position[b as usize];
        let mut v = vec![a];
        for q in 1..s {
            v.push(sketch.add_node(pa.lerp(pb, q as f64 / s as f64)));
        }
        v.push(b);
        v
    };
    // Two strands zig-zag through the chain, straight through shared vertices.
    for start_top in [true, false] {
        let mut nodes = vec![shared[0]];
        for k in 0..cells {
            let apex = if (k % 2 == 0) == start_top {
                top[k]
            } else {
                bottom[k]
            };
            let first = bar(&mut sketch, shared[k], apex);
            let second = bar(&mut sketch, apex, shared[k + 1]);
            nodes.extend_from_slice(&first[1..]);
            nodes.extend_from_slice(&second[1..]);
        }
        sketch.add_strand(&nodes, material);
    }
    let preload = 1.0 / (1.0 + material.spring_preload);
    for k in 0..cells {
        sketch.add_spring(shared[k], shared[k + 1], material.spring_stiffness, preload);
    }
    let hoops = (0..cells)
        .map(|k| (vec![top[k], bottom[k]], false, 1.0, (k as f64 + 0.5) * e))
        .collect::<Vec<_>>();
    for k in 0..cells {
        sketch.mass[top[k] as usize] += 0.5 * material.hoop_mass;
        sketch.mass[bottom[k] as usize] += 0.5 * material.hoop_mass;
    }
    sketch.mass[shared[cells] as usize] += material.head_mass;
    sketch.mass[shared[0] as usize] += material.tail_mass;
    let rings = (0..cells).map(|k| vec![top[k], bottom[k]]).collect();
    Built {
        tracked_node: bottom[cells / 2],
        sketch,
        hoops,
        cables: Vec::new(),
        rings,
        cell: CellGeometry {
            d,
            alpha: geo.alpha,
            ring_spacing: 0.5 * e,
            body_length: cells as f64 * e,
        },
        planar: true,
    }
}

/// Builds one robot into a single-robot [`Model`].
pub fn build_robot(spec: &RobotSpec) -> Model {
    let built = match &spec.body {
        Body::Cylinder(geo) => build_cylinder(geo, spec),
        Body::Chain(geo) => build_chain(geo, spec),
    };
    let Built {
        sketch,
        hoops,
        cables,
        rings,
        tracked_node,
        cell,
        planar,
    } = built;
    let node_count = sketch.position.len();
    // Rest values are recomputed in f32 from the f32 rest positions, with the
    // solver's own arithmetic, so that the rest state satisfies every
    // constraint exactly: rounding differences between f64 rest lengths and
    // f32 positions would otherwise be corrected every substep and, in this
    // over-constrained mesh, pump energy into it.
    // The robot is centred on its local origin along x (see `state`).
    let x_mid = 0.5 * cell.body_length;
    let rest_f32: Vec<Vec3> = sketch
        .position
        .iter()
        .map(|p| Vec3::new((p.x - x_mid) as f32, p.y as f32, p.z as f32))
        .collect();
    let mut sketch = sketch;
    for c in sketch.stretch.iter_mut() {
        c.rest_length = (rest_f32[c.a as usize] - rest_f32[c.b as usize]).length();
    }
    for (c, &f) in sketch.springs.iter_mut().zip(&sketch.spring_rest_factor) {
        let l = (rest_f32[c.a as usize] - rest_f32[c.b as usize]).length();
        // factor 1: exactly the f32 rest distance (slack at rest)
        c.rest_length = if f == 1.0 { l } else { (l as f64 * f) as f32 };
    }
    sketch.add_bends();
    let rest_array: Vec<[f32; 3]> = rest_f32.iter().map(|p| p.to_array()).collect();
    let no_displacement = vec![[0.0f32; 3]; rest_array.len()];
    for c in sketch.bend.iter_mut() {
        c.rest_sagitta = crate::cpu::bend::sagitta_of(
            &rest_array,
            &no_displacement,
            c.a as usize,
            c.b as usize,
            c.c as usize,
        )
        .length();
    }
    let pair = |c: &DistanceConstraint| [c.a, c.b];
    // Each strand's segments were pushed in order: one chain per strand.
    let mut strand_chains = Vec::with_capacity(sketch.strands.len());
    let mut first = 0u32;
    for (nodes, _) in &sketch.strands {
        let segments = nodes.len().saturating_sub(1) as u32;
        if segments > 0 {
            strand_chains.push(first..first + segments);
        }
        first += segments;
    }
    let ColouredChains {
        stretch,
        chains,
        chain_colours,
        stretch_colours,
    } = colour_chains(&sketch.stretch, &strand_chains, node_count);
    let (bend, bend_colours) =
        colour_constraints(&sketch.bend, node_count, |c: &BendConstraint| {
            [c.a, c.b, c.c]
        });
    let (springs, spring_colours) = colour_constraints(&sketch.springs, node_count, pair);
    let mut hoop_nodes = Vec::new();
    let mut hoop_list = Vec::new();
    let c_max = spec.params.c_max_ratio * cell.d;
    for (k, (path, closed, cells_on_path, axial)) in hoops.iter().enumerate() {
        let start = hoop_nodes.len() as u32;
        hoop_nodes.extend_from_slice(path);
        let perimeter = crate::cpu::hoops::path_length(path, *closed, 0, &rest_array);
        hoop_list.push(Hoop {
            path_start: start,
            path_len: path.len() as u32,
            closed: *closed,
            rest_perimeter: perimeter,
            max_shortening: (cells_on_path * c_max) as f32,
            axial_position: *axial as f32,
            failed: spec.failed_actuators.contains(&k),
            compliance: if spec.hoop_stiffness > 0.0 {
                (1.0 / spec.hoop_stiffness) as f32
            } else {
                0.0
            },
            lateral: if *closed || planar {
                0.0
            } else {
                // the mean rest y of the sector's nodes (the rest ring is
                // centred on y = 0)
                let y: f32 = path.iter().map(|&p| rest_array[p as usize][1]).sum::<f32>()
                    / path.len() as f32;
                if y.abs() < 1e-6 {
                    0.0
                } else {
                    y.signum()
                }
            },
            cable: false,
        });
    }
    // Longitudinal cables, after the hoops: free length at activation 0
    // the rest length plus the slack, shortened by the stroke at 1.
    let control = &spec.params.control;
    for path in &cables {
        let start = hoop_nodes.len() as u32;
        hoop_nodes.extend_from_slice(path);
        let length = crate::cpu::hoops::path_length(path, false, 0, &rest_array) as f64;
        let mean = |axis: usize| {
            path.iter()
                .map(|&p| rest_array[p as usize][axis] as f64)
                .sum::<f64>()
                / path.len().max(1) as f64
        };
        let y = mean(1);
        hoop_list.push(Hoop {
            path_start: start,
            path_len: path.len() as u32,
            closed: false,
            rest_perimeter: (length * (1.0 + control.cable_slack)) as f32,
            max_shortening: (length * control.cable_stroke) as f32,
            axial_position: (mean(0) + x_mid) as f32,
            failed: false,
            compliance: 0.0,
            lateral: if y.abs() < 1e-6 {
                0.0
            } else {
                y.signum() as f32
            },
            cable: true,
        });
    }
    let chambers = match (&spec.volume, planar) {
        (Some(v), false) => build_chambers(v, &rings, &rest_array),
        _ => Vec::new(),
    };
    let total_mass: f64 = sketch.mass.iter().sum();
    let robot = RobotInfo {
        robot_node_start: 0,
        node_count: node_count as u32,
        stretch_colours,
        chain_colours,
        bend_colours,
        spring_colours,
        hoops: 0..hoop_list.len() as u32,
        chambers: 0..chambers.len() as u32,
        tracked_node,
        cell,
        params: spec.params.clone(),
        total_mass,
        rings,
        planar,
    };
    let mut model = Model {
        robots: vec![robot],
        rest_position: rest_array,
        inv_mass: sketch
            .mass
            .iter()
            .map(|&m| if m > 0.0 { (1.0 / m) as f32 } else { 0.0 })
            .collect(),
        stretch,
        chains,
        bend,
        springs,
        hoops: hoop_list,
        hoop_nodes,
        chambers,
    };
    if spec.auto_strand_passes {
        let passes = crate::substep::auto_strand_passes(&model, &model.robots[0]);
        model.robots[0].params.strand_passes = passes;
    }
    model
}

/// Splits the rings into `spec.chambers` runs of (nearly) equal length;
/// neighbouring chambers share their boundary ring. Rest volumes are
/// computed with the stage's own arithmetic from the f32 rest positions.
fn build_chambers(spec: &VolumeSpec, rings: &[Vec<u32>], rest: &[[f32; 3]]) -> Vec<VolumeChamber> {
    let last = rings.len() - 1;
    let count = spec.chambers.clamp(1, last);
    let zero = vec![[0.0f32; 3]; rest.len()];
    (0..count)
        .map(|k| {
            let first_ring = (k * last + count / 2) / count;
            let last_ring = ((k + 1) * last + count / 2) / count;
            let rest_volume =
                crate::cpu::volume::chamber_volume(rings, first_ring..=last_ring, 0, rest, &zero);
            VolumeChamber {
                first_ring: first_ring as u32,
                last_ring: last_ring as u32,
                rest_volume,
                compliance: (rest_volume as f64 / spec.bulk_modulus) as f32,
            }
        })
        .collect()
}

/// A single free node of mass `mass` (kg) at `position` (m): a point mass
/// with ground contact and friction and no constraints, for kernel tests of
/// the predict, contact and finalize stages.
pub fn single_node(mass: f64, position: [f32; 3], params: RobotParams) -> Model {
    Model {
        robots: vec![RobotInfo {
            robot_node_start: 0,
            node_count: 1,
            stretch_colours: Vec::new(),
            chain_colours: Vec::new(),
            bend_colours: Vec::new(),
            spring_colours: Vec::new(),
            hoops: 0..0,
            chambers: 0..0,
            tracked_node: 0,
            cell: CellGeometry {
                d: 1.0,
                alpha: std::f64::consts::FRAC_PI_2,
                ring_spacing: 0.5,
                body_length: 1.0,
            },
            params,
            total_mass: mass,
            rings: Vec::new(),
            planar: false,
        }],
        rest_position: vec![position],
        inv_mass: vec![(1.0 / mass) as f32],
        ..Model::default()
    }
}

/// Builds several robots into one batch.
pub fn build_batch(specs: &[RobotSpec]) -> Model {
    let models: Vec<Model> = specs.iter().map(build_robot).collect();
    Model::batch(&models)
}

/// Default robot parameters (flat ground, earth gravity).
pub fn default_params(wave: TravellingWave, c_max_ratio: f64) -> RobotParams {
    RobotParams {
        gravity: [0.0, 0.0, -9.81],
        ground: true,
        mu_static: 0.8,
        mu_kinetic: 0.6,
        friction: None,
        pipe: None,
        route: None,
        contact_radius: 0.003,
        wave,
        c_max_ratio,
        hoop_mode: HoopMode::Pull,
        hoop_response_time: 0.0,
        damping: 0.0,
        bend_iterations: 1,
        strand_passes: 0,
        ground_drag: 0.0,
        actuation_ramp: 0.0,
        control: crate::controller::ControlParams::default(),
    }
}
