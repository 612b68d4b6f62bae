//! Pipe routes (docs/physics.md, "Pipe routes"): a centreline of straight
//! runs, circular arcs and helical turns, continuous in tangent, with an
//! inner radius that varies along the arclength `s`.
//!
//! The centreline is built section by section from a start point and
//! tangent, carrying a frame `(t, u, w)` along it: an arc of bend radius
//! `R_b` and angle `theta` turns `t` toward `cos(az) u + sin(az) w` (its
//! plane's azimuth `az`) by rotating the frame about `t x dir`; a helix of
//! radius `a`, pitch `p` and `n` turns (axis tilted so that it leaves
//! tangent to `t`, its axis on the side `dir`) carries the frame by its own
//! screw motion. Beyond both ends the route continues straight along its
//! end tangents, so a node behind the start or past the end still has a
//! wall.
//!
//! [`Route::nearest`] finds the nearest centreline point of a point: on
//! every piece in closed form (a line: the clamped projection; an arc: the
//! clamped polar angle in its plane; a helix: Newton's method on the screw
//! angle from the turn its axial coordinate lies on), the smallest distance
//! winning, pieces whose bounding sphere is farther than the best so far
//! skipped. Inside a tube that does not touch itself (validation: bend
//! radius and helix curvature radius above the pipe radius, helix turns
//! farther apart than the pipe's width) this point is unique.

use crate::layout::{HOURGLASS_NEWTON, HOURGLASS_SAMPLES};
use glam::{DQuat, DVec3};

/// One piece of the centreline.
#[derive(Debug, Clone, PartialEq)]
enum Shape {
    /// `start + t dir`.
    Line { start: DVec3, dir: DVec3 },
    /// `centre + radius (cos phi u + sin phi v)`, `phi` in `[0, angle]`.
    Arc {
        centre: DVec3,
        u: DVec3,
        v: DVec3,
        radius: f64,
        angle: f64,
    },
    /// `axis + a cos phi e1 + a sin phi e2 + c phi e3`, `phi` in `[0, phi_end]`.
    Helix {
        axis: DVec3,
        e: [DVec3; 3],
        a: f64,
        c: f64,
        phi_end: f64,
    },
}

/// A piece with its arclength range: local parameter `t` in `[lo, hi]`
/// (m of arclength from the piece's start; unbounded for the end runs).
#[derive(Debug, Clone, PartialEq)]
struct Piece {
    shape: Shape,
    s0: f64,
    lo: f64,
    hi: f64,
    /// Bounding sphere of a bounded piece (centre, radius); `None` for the
    /// unbounded end runs.
    bound: Option<(DVec3, f64)>,
}

/// What a section of a route is, for the per-section traverse times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SectionKind {
    /// A straight run.
    Straight,
    /// A circular arc.
    Arc,
    /// A helical turn.
    Helix,
}

/// One section of a built route: its kind and arclength range, m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Section {
    /// Straight, arc or helix.
    pub kind: SectionKind,
    /// Arclength at its start, m.
    pub s_start: f64,
    /// Arclength at its end, m.
    pub s_end: f64,
}

/// The inner radius along the arclength.
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    /// The same radius everywhere, m.
    Constant(f64),
    /// Piecewise linear through `(s, radius)` knots (s increasing),
    /// constant beyond the first and last (a linear taper is two knots).
    Table(Vec<(f64, f64)>),
    /// `radius` away from the waist, narrowing smoothly to `throat` at
    /// `centre` over `length` (a raised cosine).
    Hourglass {
        /// Radius outside the waist, m.
        radius: f64,
        /// Radius at the waist's centre, m.
        throat: f64,
        /// Arclength of the waist's centre, m.
        centre: f64,
        /// Length of the waist, m.
        length: f64,
    },
}

impl Profile {
    /// Radius at arclength `s` and its slope `dR/ds`.
    pub fn radius(&self, s: f64) -> (f64, f64) {
        match self {
            Profile::Constant(r) => (*r, 0.0),
            Profile::Table(knots) => {
                let first = knots[0];
                let last = knots[knots.len() - 1];
                if s <= first.0 {
                    return (first.1, 0.0);
                }
                if s >= last.0 {
                    return (last.1, 0.0);
                }
                let k = knots.partition_point(|&(ks, _)| ks <= s);
                let (s0, r0) = knots[k - 1];
                let (s1, r1) = knots[k];
                let slope = (r1 - r0) / (s1 - s0);
                (r0 + slope * (s - s0), slope)
            }
            Profile::Hourglass {
                radius,
                throat,
                centre,
                length,
            } => {
                let x = s - centre;
                if x.abs() >= 0.5 * length {
                    return (*radius, 0.0);
                }
                let w = std::f64::consts::TAU / length;
                let depth = radius - throat;
                let r = radius - depth * 0.5 * (1.0 + (w * x).cos());
                (r, depth * 0.5 * w * (w * x).sin())
            }
        }
    }

    /// The wall nearest to the point `(s, rho)` of the meridian half-plane
    /// (arclength, distance from the centreline) for a radius table or an
    /// hourglass: the signed distance to the profile's curve `rho = R(s)`
    /// (> 0 outside the tube) and the outward unit normal `(n_s, n_rho)`
    /// there; `None` for a constant radius (the cylinder's own formula is
    /// exact). The nearest point is searched over the whole curve within
    /// reach, not only at the node's own `s`: a node behind a table's steep
    /// step is within its contact radius of the step's face before its own
    /// `s` reaches it, and the face's plane extended back past the knot
    /// would put a node that just crosses it deep inside; on an hourglass
    /// the tangent cone at the node's `s` is off the curve by its curvature
    /// (docs/physics.md, "Pipe routes").
    pub fn wall(&self, s: f64, rho: f64) -> Option<(f64, f64, f64)> {
        let (radius, slope) = self.radius(s);
        // the curve is a graph over s: its nearest point is within the
        // vertical distance, so only the part within it of s can matter
        let reach = (rho - radius).abs();
        // the nearest point so far: squared distance and offset (ds, drho),
        // and an hourglass's slope there
        let mut best = (f64::INFINITY, 0.0, 0.0);
        let mut foot_slope = 0.0;
        let mut consider = |ps: f64, pr: f64| {
            let (ds, dr) = (ps - s, pr - rho);
            let d2 = ds * ds + dr * dr;
            if d2 < best.0 {
                best = (d2, ds, dr);
            }
        };
        match self {
            Profile::Constant(_) => return None,
            Profile::Table(knots) => {
                let lo = knots.partition_point(|&(ks, _)| ks < s - reach);
                let hi = knots.partition_point(|&(ks, _)| ks <= s + reach);
                let first = knots[0];
                let last = knots[knots.len() - 1];
                // the constant runs beyond the ends, then each segment near s
                consider(s.min(first.0), first.1);
                consider(s.max(last.0), last.1);
                for k in lo.saturating_sub(1)..(hi + 1).min(knots.len()) {
                    if k == 0 {
                        continue;
                    }
                    let (a, b) = (knots[k - 1], knots[k]);
                    let (es, er) = (b.0 - a.0, b.1 - a.1);
                    let t =
                        (((s - a.0) * es + (rho - a.1) * er) / (es * es + er * er)).clamp(0.0, 1.0);
                    consider(a.0 + t * es, a.1 + t * er);
                }
            }
            &Profile::Hourglass {
                radius: outer,
                throat,
                centre,
                length,
            } => {
                let half = 0.5 * length;
                // the constant runs either side of the waist
                consider(s.min(centre - half), outer);
                consider(s.max(centre + half), outer);
                // the waist within reach: samples, then Newton's method on
                // g = (x - s) + (R(x) - rho) R'(x) from the best of them
                let lo = (s - reach).max(centre - half);
                let hi = (s + reach).min(centre + half);
                if lo < hi {
                    let w = std::f64::consts::TAU / length;
                    let half_depth = 0.5 * (outer - throat);
                    let at = |x: f64| {
                        let (sin, cos) = (w * (x - centre)).sin_cos();
                        (
                            outer - half_depth * (1.0 + cos),
                            half_depth * w * sin,
                            half_depth * w * w * cos,
                        )
                    };
                    let d2_at = |x: f64| {
                        let r = at(x).0;
                        (x - s) * (x - s) + (r - rho) * (r - rho)
                    };
                    let mut start = (f64::INFINITY, lo);
                    for i in 0..=HOURGLASS_SAMPLES {
                        let xi = lo + (hi - lo) * i as f64 / HOURGLASS_SAMPLES as f64;
                        let d2 = d2_at(xi);
                        if d2 < start.0 {
                            start = (d2, xi);
                        }
                    }
                    let mut x = start.1;
                    for _ in 0..HOURGLASS_NEWTON {
                        let (r, dr, ddr) = at(x);
                        let g = (x - s) + (r - rho) * dr;
                        let dg = 1.0 + dr * dr + (r - rho) * ddr;
                        if dg <= 0.0 {
                            break;
                        }
                        x = (x - g / dg).clamp(lo, hi);
                    }
                    // the last iterate unless it is farther than the sample
                    // it started from: the squared distance is flat at the
                    // minimum, and the direction to the point wants the
                    // converged one, not an earlier iterate as near to
                    // rounding
                    let x = if d2_at(x) <= start.0 { x } else { start.1 };
                    let (r, dr, _) = at(x);
                    if d2_at(x) < best.0 {
                        best = (d2_at(x), x - s, r - rho);
                        foot_slope = dr;
                    }
                }
            }
        }
        let inside = rho < radius;
        let distance = best.0.sqrt();
        let sign = if inside { 1.0 } else { -1.0 };
        if let (Profile::Hourglass { .. }, true) = (self, distance > 0.0 && distance.is_finite()) {
            // the curve's normal at its nearest point (the offset is along
            // it there): the offset's own direction would carry the foot's
            // rounding over the distance, (f32 on the GPU) 1e-7 m / 1e-3 m
            let norm = (1.0 + foot_slope * foot_slope).sqrt();
            return Some((-sign * distance, -foot_slope / norm, 1.0 / norm));
        }
        if distance > 0.0 && distance.is_finite() {
            // from the point toward the wall inside, away from it outside
            Some((
                -sign * distance,
                sign * best.1 / distance,
                sign * best.2 / distance,
            ))
        } else {
            let norm = (1.0 + slope * slope).sqrt();
            Some((0.0, -slope / norm, 1.0 / norm))
        }
    }

    /// The largest radius over `[s0, s1]` (sampled, with the table's knots).
    pub fn max_over(&self, s0: f64, s1: f64) -> f64 {
        let mut best = self.radius(s0).0.max(self.radius(s1).0);
        for i in 1..64 {
            let s = s0 + (s1 - s0) * i as f64 / 64.0;
            best = best.max(self.radius(s).0);
        }
        if let Profile::Table(knots) = self {
            for &(s, r) in knots {
                if s > s0 && s < s1 {
                    best = best.max(r);
                }
            }
        }
        best
    }

    /// The smallest radius over `[s0, s1]` (sampled, with the table's knots).
    pub fn min_over(&self, s0: f64, s1: f64) -> f64 {
        let mut best = self.radius(s0).0.min(self.radius(s1).0);
        for i in 1..64 {
            let s = s0 + (s1 - s0) * i as f64 / 64.0;
            best = best.min(self.radius(s).0);
        }
        if let Profile::Table(knots) = self {
            for &(s, r) in knots {
                if s > s0 && s < s1 {
                    best = best.min(r);
                }
            }
        }
        best
    }
}

/// A section as the route builder takes it (validated by the scenario).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SectionSpec {
    /// A straight run of this length, m.
    Straight {
        /// Length, m.
        length: f64,
    },
    /// A circular arc.
    Arc {
        /// Bend radius of the centreline, m.
        radius: f64,
        /// Bend angle, rad.
        angle: f64,
        /// Azimuth of the bend's direction about the tangent, rad (0: the
        /// frame's `u`, the robot's +y at the start; pi/2: `w`, up).
        azimuth: f64,
    },
    /// A helical turn.
    Helix {
        /// Helix radius, m.
        radius: f64,
        /// Advance per turn along the helix axis, m.
        pitch: f64,
        /// Turns.
        turns: f64,
        /// Azimuth of the side the helix axis lies on, rad.
        azimuth: f64,
    },
}

/// The nearest centreline point of a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Its arclength, m.
    pub s: f64,
    /// The centreline point.
    pub point: DVec3,
    /// The unit tangent there.
    pub tangent: DVec3,
}

/// A built route: pieces (with the two unbounded end runs), sections and
/// the radius profile, in the robot's build frame (the frame its rest
/// positions are given in).
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pieces: Vec<Piece>,
    /// The sections in order.
    pub sections: Vec<Section>,
    /// Inner radius along the arclength.
    pub profile: Profile,
    /// Arclength of the end of the last section, m.
    pub length: f64,
}

/// The frame carried along the centreline.
#[derive(Debug, Clone, Copy)]
struct Frame {
    point: DVec3,
    t: DVec3,
    u: DVec3,
    w: DVec3,
}

impl Frame {
    fn rotate(&mut self, q: DQuat) {
        self.t = (q * self.t).normalize();
        self.u = (q * self.u).normalize();
        self.w = (q * self.w).normalize();
    }
}

fn bounding(points: impl Iterator<Item = DVec3>, step: f64) -> (DVec3, f64) {
    let points: Vec<DVec3> = points.collect();
    let centre = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let radius = points
        .iter()
        .map(|p| (*p - centre).length())
        .fold(0.0, f64::max);
    // the samples are `step` apart along the curve: a point between two is
    // within step / 2 of one of them
    (centre, radius + 0.5 * step + 1e-9)
}

impl Route {
    /// Builds the route from `start` (a point) heading along +x with the
    /// frame `u = +y`, `w = +z`, through `sections`.
    pub fn build(start: DVec3, sections: &[SectionSpec], profile: Profile) -> Route {
        let mut frame = Frame {
            point: start,
            t: DVec3::X,
            u: DVec3::Y,
            w: DVec3::Z,
        };
        let mut pieces = vec![Piece {
            shape: Shape::Line {
                start,
                dir: DVec3::X,
            },
            s0: 0.0,
            lo: f64::NEG_INFINITY,
            hi: 0.0,
            bound: None,
        }];
        let mut out = Vec::with_capacity(sections.len());
        let mut s = 0.0;
        for spec in sections {
            let (shape, length, kind) = match *spec {
                SectionSpec::Straight { length } => {
                    let shape = Shape::Line {
                        start: frame.point,
                        dir: frame.t,
                    };
                    frame.point += frame.t * length;
                    (shape, length, SectionKind::Straight)
                }
                SectionSpec::Arc {
                    radius,
                    angle,
                    azimuth,
                } => {
                    let dir = frame.u * azimuth.cos() + frame.w * azimuth.sin();
                    let centre = frame.point + dir * radius;
                    let shape = Shape::Arc {
                        centre,
                        u: -dir,
                        v: frame.t,
                        radius,
                        angle,
                    };
                    let axis = frame.t.cross(dir).normalize();
                    frame.rotate(DQuat::from_axis_angle(axis, angle));
                    frame.point =
                        centre + radius * (-dir * angle.cos() + shape_v(&shape) * angle.sin());
                    (shape, radius * angle, SectionKind::Arc)
                }
                SectionSpec::Helix {
                    radius: a,
                    pitch,
                    turns,
                    azimuth,
                } => {
                    let c = pitch / std::f64::consts::TAU;
                    let k = (a * a + c * c).sqrt();
                    let dir = frame.u * azimuth.cos() + frame.w * azimuth.sin();
                    let e1 = -dir;
                    let side = frame.t.cross(e1);
                    let e2 = (a * frame.t + c * side) / k;
                    let e3 = (c * frame.t - a * side) / k;
                    let axis = frame.point - a * e1;
                    let phi_end = std::f64::consts::TAU * turns;
                    let shape = Shape::Helix {
                        axis,
                        e: [e1, e2, e3],
                        a,
                        c,
                        phi_end,
                    };
                    frame.point = helix_point(axis, [e1, e2, e3], a, c, phi_end);
                    frame.rotate(DQuat::from_axis_angle(e3, phi_end));
                    (shape, k * phi_end, SectionKind::Helix)
                }
            };
            let mut piece = Piece {
                shape,
                s0: s,
                lo: 0.0,
                hi: length,
                bound: None,
            };
            let step = length / 64.0;
            piece.bound = Some(bounding(
                (0..=64).map(|i| piece.at(i as f64 * step).0),
                step,
            ));
            pieces.push(piece);
            out.push(Section {
                kind,
                s_start: s,
                s_end: s + length,
            });
            s += length;
        }
        pieces.push(Piece {
            shape: Shape::Line {
                start: frame.point,
                dir: frame.t,
            },
            s0: s,
            lo: 0.0,
            hi: f64::INFINITY,
            bound: None,
        });
        Route {
            pieces,
            sections: out,
            profile,
            length: s,
        }
    }

    /// The nearest centreline point of `q` (build frame, m).
    pub fn nearest(&self, q: DVec3) -> Nearest {
        let mut best = f64::INFINITY;
        let mut found = (0.0, DVec3::ZERO, DVec3::X);
        for piece in &self.pieces {
            if let Some((centre, radius)) = piece.bound {
                let lower = (q - centre).length() - radius;
                if lower > 0.0 && lower * lower >= best {
                    continue;
                }
            }
            let t = piece.closest(q);
            let (point, tangent) = piece.at(t);
            let d2 = (q - point).length_squared();
            if d2 < best {
                best = d2;
                found = (piece.s0 + t, point, tangent);
            }
        }
        Nearest {
            s: found.0,
            point: found.1,
            tangent: found.2,
        }
    }

    /// The centreline point and tangent at arclength `s` (straight beyond
    /// the ends).
    pub fn at(&self, s: f64) -> (DVec3, DVec3) {
        let last = self.pieces.len() - 1;
        let piece = if s <= 0.0 {
            &self.pieces[0]
        } else if s >= self.length {
            &self.pieces[last]
        } else {
            let k = self.pieces[1..last]
                .iter()
                .position(|p| s < p.s0 + p.hi)
                .unwrap_or(last - 2);
            &self.pieces[1 + k]
        };
        piece.at(s - piece.s0)
    }

    /// Arclengths at which to sample the centreline over `[s0, s1]` (the
    /// renderer's tube, `src/render/tube.rs`): both ends, steps of at most
    /// `max_step` m along straight runs and of at most `angle_step` rad of
    /// turn of the tangent on arcs and helices (so a polyline through them
    /// follows the bend), and every knot of a table profile inside; sorted.
    pub fn sample_arclengths(&self, s0: f64, s1: f64, max_step: f64, angle_step: f64) -> Vec<f64> {
        let mut out = vec![s0, s1];
        let sound = s1 > s0 && max_step > 0.0 && angle_step > 0.0;
        if !sound {
            return vec![s0];
        }
        for piece in &self.pieces {
            let lo = (piece.s0 + piece.lo).max(s0);
            let hi = (piece.s0 + piece.hi).min(s1);
            if hi <= lo || hi.is_nan() || lo.is_nan() {
                continue;
            }
            let step = match piece.shape {
                Shape::Line { .. } => max_step,
                Shape::Arc { radius, .. } => max_step.min(radius * angle_step),
                // the tangent of a helix turns at curvature a / k^2
                Shape::Helix { a, c, .. } => {
                    let k2 = a * a + c * c;
                    max_step.min(k2 / a.max(1e-12) * angle_step)
                }
            };
            let n = ((hi - lo) / step).ceil().clamp(1.0, 1e6) as usize;
            out.extend((0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64));
        }
        if let Profile::Table(knots) = &self.profile {
            out.extend(knots.iter().map(|k| k.0).filter(|&s| s > s0 && s < s1));
        }
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        out
    }

    /// The section that arclength `s` lies in (`None` outside the route).
    pub fn section_at(&self, s: f64) -> Option<usize> {
        self.sections
            .iter()
            .position(|sec| s >= sec.s_start && s < sec.s_end)
    }

    /// Pieces of the centreline, with the two unbounded end runs.
    pub fn piece_count(&self) -> usize {
        self.pieces.len()
    }

    /// The pieces as the kernels read them (`shaders/pipe.wgsl`,
    /// `route_piece`): [`crate::layout::ROUTE_PIECE_ENTRIES`] (f32, f32)
    /// pairs each, read as six vec4s:
    /// `(kind, s0, lo, hi)`, `(bound centre, bound radius or -1)`,
    /// `(anchor, radius | a)`, `(dir | u | e1, angle | c)`,
    /// `(v | e2, phi_end)`, `(e3, k)` (the unbounded ends' `lo`/`hi` as
    /// -+1e30); then a table profile's knots `(s, R)`.
    pub fn gpu_entries(&self) -> Vec<[f32; 2]> {
        use crate::layout::{ROUTE_ARC, ROUTE_HELIX, ROUTE_LINE};
        let f = |x: f64| x.clamp(-1e30, 1e30) as f32;
        let mut out = Vec::new();
        for piece in &self.pieces {
            let mut v = [[0.0f32; 4]; 6];
            let (centre, radius) = piece.bound.unwrap_or((DVec3::ZERO, -1.0));
            v[1] = [f(centre.x), f(centre.y), f(centre.z), f(radius)];
            let v3 = |p: DVec3, w: f64| [f(p.x), f(p.y), f(p.z), f(w)];
            let kind = match piece.shape {
                Shape::Line { start, dir } => {
                    v[2] = v3(start, 0.0);
                    v[3] = v3(dir, 0.0);
                    ROUTE_LINE
                }
                Shape::Arc {
                    centre,
                    u,
                    v: w,
                    radius,
                    angle,
                } => {
                    v[2] = v3(centre, radius);
                    v[3] = v3(u, angle);
                    v[4] = v3(w, 0.0);
                    ROUTE_ARC
                }
                Shape::Helix {
                    axis,
                    e,
                    a,
                    c,
                    phi_end,
                } => {
                    v[2] = v3(axis, a);
                    v[3] = v3(e[0], c);
                    v[4] = v3(e[1], phi_end);
                    v[5] = v3(e[2], (a * a + c * c).sqrt());
                    ROUTE_HELIX
                }
            };
            v[0] = [kind as f32, f(piece.s0), f(piece.lo), f(piece.hi)];
            for q in v {
                out.push([q[0], q[1]]);
                out.push([q[2], q[3]]);
            }
        }
        if let Profile::Table(knots) = &self.profile {
            out.extend(knots.iter().map(|&(s, r)| [s as f32, r as f32]));
        }
        out
    }
}

fn shape_v(shape: &Shape) -> DVec3 {
    match shape {
        Shape::Arc { v, .. } => *v,
        _ => unreachable!("only an arc has a v"),
    }
}

fn helix_point(axis: DVec3, e: [DVec3; 3], a: f64, c: f64, phi: f64) -> DVec3 {
    axis + a * phi.cos() * e[0] + a * phi.sin() * e[1] + c * phi * e[2]
}

impl Piece {
    /// Point and unit tangent at local arclength `t`.
    fn at(&self, t: f64) -> (DVec3, DVec3) {
        match self.shape {
            Shape::Line { start, dir } => (start + dir * t, dir),
            Shape::Arc {
                centre,
                u,
                v,
                radius,
                ..
            } => {
                let phi = t / radius;
                let (sin, cos) = phi.sin_cos();
                (centre + radius * (cos * u + sin * v), -sin * u + cos * v)
            }
            Shape::Helix { axis, e, a, c, .. } => {
                let k = (a * a + c * c).sqrt();
                let phi = t / k;
                let (sin, cos) = phi.sin_cos();
                (
                    helix_point(axis, e, a, c, phi),
                    (-a * sin * e[0] + a * cos * e[1] + c * e[2]) / k,
                )
            }
        }
    }

    /// Local arclength of the point of this piece nearest to `q`.
    fn closest(&self, q: DVec3) -> f64 {
        match self.shape {
            Shape::Line { start, dir } => (q - start).dot(dir).clamp(self.lo, self.hi),
            Shape::Arc {
                centre,
                u,
                v,
                radius,
                angle,
            } => {
                let r = q - centre;
                let mut phi = r.dot(v).atan2(r.dot(u));
                if phi < 0.0 {
                    phi += std::f64::consts::TAU;
                }
                if phi > angle {
                    // past the end: the nearer end by angle
                    phi = if phi - angle < std::f64::consts::TAU - phi {
                        angle
                    } else {
                        0.0
                    };
                }
                radius * phi
            }
            Shape::Helix {
                axis,
                e,
                a,
                c,
                phi_end,
            } => {
                let r = q - axis;
                let (x1, x2, x3) = (r.dot(e[0]), r.dot(e[1]), r.dot(e[2]));
                let polar = x2.atan2(x1);
                // the turn the axial coordinate lies on
                let turn = ((x3 / c - polar) / std::f64::consts::TAU).round();
                let mut phi = (polar + std::f64::consts::TAU * turn).clamp(0.0, phi_end);
                // d/dphi |q - H|^2 / 2 = a x1 sin - a x2 cos - c x3 + c^2 phi
                for _ in 0..6 {
                    let (sin, cos) = phi.sin_cos();
                    let g = a * x1 * sin - a * x2 * cos - c * x3 + c * c * phi;
                    let dg = a * x1 * cos + a * x2 * sin + c * c;
                    if dg <= 0.0 {
                        break;
                    }
                    phi = (phi - g / dg).clamp(0.0, phi_end);
                }
                (a * a + c * c).sqrt() * phi
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn elbow() -> Route {
        Route::build(
            DVec3::ZERO,
            &[
                SectionSpec::Straight { length: 1.0 },
                SectionSpec::Arc {
                    radius: 0.5,
                    angle: FRAC_PI_2,
                    azimuth: 0.0,
                },
                SectionSpec::Straight { length: 1.0 },
            ],
            Profile::Constant(0.1),
        )
    }

    #[test]
    fn elbow_turns_toward_y_and_is_continuous() {
        let route = elbow();
        assert!((route.length - (2.0 + 0.25 * PI)).abs() < 1e-12);
        let (p, t) = route.at(route.length);
        assert!((p - DVec3::new(1.5, 1.5, 0.0)).length() < 1e-12, "{p}");
        assert!((t - DVec3::Y).length() < 1e-12, "{t}");
        // continuity in point and tangent at every joint
        for sec in &route.sections {
            for s in [sec.s_start, sec.s_end] {
                let (a, ta) = route.at(s - 1e-9);
                let (b, tb) = route.at(s + 1e-9);
                assert!((a - b).length() < 1e-8 && (ta - tb).length() < 1e-7);
            }
        }
    }

    #[test]
    fn nearest_point_on_the_bend() {
        let route = elbow();
        // a point on the bend's outer side, at 45 degrees
        let centre = DVec3::new(1.0, 0.5, 0.0);
        let dir = DVec3::new(1.0, -1.0, 0.0).normalize();
        let n = route.nearest(centre + dir * 0.58);
        assert!((n.s - (1.0 + 0.5 * PI / 4.0)).abs() < 1e-12, "{}", n.s);
        assert!((n.point - (centre + dir * 0.5)).length() < 1e-12);
        // behind the start and past the end: the straight extensions
        assert!((route.nearest(DVec3::new(-0.3, 0.05, 0.0)).s + 0.3).abs() < 1e-12);
        let past = route.nearest(DVec3::new(1.5, 2.2, 0.0));
        assert!((past.s - (route.length + 0.7)).abs() < 1e-12);
    }

    #[test]
    fn helix_nearest_point_is_on_the_right_turn() {
        let route = Route::build(
            DVec3::ZERO,
            &[
                SectionSpec::Straight { length: 0.5 },
                SectionSpec::Helix {
                    radius: 0.4,
                    pitch: 0.5,
                    turns: 2.0,
                    azimuth: FRAC_PI_2,
                },
                SectionSpec::Straight { length: 0.5 },
            ],
            Profile::Constant(0.1),
        );
        let helix = route.sections[1];
        for i in 1..40 {
            let s = helix.s_start + (helix.s_end - helix.s_start) * i as f64 / 40.0;
            let (p, t) = route.at(s);
            // a point 5 cm off the centreline, perpendicular to it
            let off = t.any_orthonormal_vector() * 0.05;
            let n = route.nearest(p + off);
            assert!((n.s - s).abs() < 1e-6, "s {s}: found {}", n.s);
        }
        // tangent continuous into the helix
        let (_, a) = route.at(helix.s_start - 1e-9);
        let (_, b) = route.at(helix.s_start + 1e-9);
        assert!((a - b).length() < 1e-7);
    }

    #[test]
    fn a_steep_step_is_felt_by_its_face_from_behind_the_knot() {
        let step = Profile::Table(vec![(0.0, 0.15), (0.8, 0.15), (0.82, 0.1), (3.0, 0.1)]);
        let n = (1.0f64 + 2.5 * 2.5).sqrt();
        // 0.2 mm behind the knot, 3 mm inside the wall: 1.3 mm from the face
        let (d, ns, nr) = step.wall(0.7998, 0.147).unwrap();
        assert!((d + (0.0002 * 2.5 + 0.003) / n).abs() < 1e-12, "{d}");
        assert!((ns - 2.5 / n).abs() < 1e-12 && (nr - 1.0 / n).abs() < 1e-12);
        // continuous across the knot
        let a = step.wall(0.8 - 1e-9, 0.147).unwrap().0;
        let b = step.wall(0.8 + 1e-9, 0.147).unwrap().0;
        assert!((a - b).abs() < 1e-8, "{a} {b}");
        // far from the step: the cylinder; outside it: positive
        let (d, ns, nr) = step.wall(0.3, 0.149).unwrap();
        assert!((d + 0.001).abs() < 1e-12 && ns.abs() < 1e-12 && (nr - 1.0).abs() < 1e-12);
        assert!((step.wall(0.3, 0.152).unwrap().0 - 0.002).abs() < 1e-12);
        // in the middle of the face: the cone's distance
        let (d, _, _) = step.wall(0.81, 0.12).unwrap();
        assert!((d + 0.005 / n).abs() < 1e-12, "{d}");
        // a widening step's corner is rounded: the distance to the knot
        let wide = Profile::Table(vec![(1.0, 0.1), (1.01, 0.15)]);
        let (d, _, _) = wide.wall(1.001, 0.099).unwrap();
        assert!((d + 2f64.sqrt() * 0.001).abs() < 1e-12, "{d}");
        assert!(Profile::Constant(0.1).wall(0.0, 0.05).is_none());
    }

    #[test]
    fn profiles() {
        let taper = Profile::Table(vec![(1.0, 0.15), (2.0, 0.11)]);
        assert_eq!(taper.radius(0.5), (0.15, 0.0));
        let (r, slope) = taper.radius(1.5);
        assert!((r - 0.13).abs() < 1e-12 && (slope + 0.04).abs() < 1e-12);
        assert_eq!(taper.radius(3.0), (0.11, 0.0));
        let glass = Profile::Hourglass {
            radius: 0.15,
            throat: 0.1,
            centre: 2.0,
            length: 1.0,
        };
        assert!((glass.radius(2.0).0 - 0.1).abs() < 1e-12);
        assert_eq!(glass.radius(2.6), (0.15, 0.0));
        assert!((glass.min_over(0.0, 4.0) - 0.1).abs() < 1e-12);
    }
}
