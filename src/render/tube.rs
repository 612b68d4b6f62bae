//! The wall of a pipe route ([`crate::route::Route`]) as a tessellated
//! tube: rings of [`TUBE_SEGMENTS`] vertices at the arclengths of
//! [`Route::sample_arclengths`] (every few degrees of turn on arcs and
//! helices, every half of the smallest radius along straight runs, and at a
//! table profile's knots), each ring of the profile's radius there, carried
//! along the centreline by parallel transport (a rotation-minimising frame:
//! the ring's angle 0 starts at the build frame's +y and does not twist
//! around a helix). Positions are in the robot's build frame (where the
//! route is given); the vertex shader (`vs_route` in
//! `shaders/render/pipe.wgsl`) adds the tile's offset of that frame.
//! The renderer draws it cut-away as it draws the straight pipe: the
//! inside of the far wall opaque, the near wall as faint glass.

use crate::route::Route;
use bytemuck::{Pod, Zeroable};
use glam::DVec3;

/// Vertices around each ring of the tube (one more closes the seam, so
/// the angle coordinate runs 0..1 without wrapping inside a triangle).
pub const TUBE_SEGMENTS: u32 = 48;

/// Largest turn of the tangent between two rings, rad (5 deg).
pub const TUBE_ANGLE_STEP: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Rings of one tube at most: finer sampling than this is thinned (a very
/// long route is drawn coarser rather than refused).
pub const MAX_TUBE_RINGS: usize = 8192;

/// One vertex of the tube. Mirrors `RouteVertex` in `shaders/render/pipe.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct TubeVertex {
    /// Build-frame position, m; w: arclength of its ring, m.
    pub position: [f32; 4],
    /// Outward unit normal of the wall; w: angle around the ring, turns.
    pub normal: [f32; 4],
}

/// The tube's triangles (counter-clockwise seen from outside the pipe).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TubeMesh {
    /// Ring by ring, `TUBE_SEGMENTS + 1` vertices each.
    pub vertices: Vec<TubeVertex>,
    /// Three per triangle.
    pub indices: Vec<u32>,
    /// Arclength of each ring, m.
    pub rings: Vec<f64>,
}

/// The wall of `route` from arclength `s0` to `s1` (m; beyond the route's
/// ends it runs straight on, as the simulation's wall does).
pub fn route_tube(route: &Route, s0: f64, s1: f64) -> TubeMesh {
    let smallest = route.profile.min_over(s0, s1).max(1e-4);
    let mut rings = route.sample_arclengths(s0, s1, 0.5 * smallest, TUBE_ANGLE_STEP);
    if rings.len() > MAX_TUBE_RINGS {
        let every = rings.len().div_ceil(MAX_TUBE_RINGS);
        let last = rings[rings.len() - 1];
        rings = rings.iter().copied().step_by(every).collect();
        if rings.last() != Some(&last) {
            rings.push(last);
        }
    }
    let m = TUBE_SEGMENTS as usize;
    let mut vertices = Vec::with_capacity(rings.len() * (m + 1));
    let (_, t0) = route.at(rings[0]);
    let mut normal = (DVec3::Y - DVec3::Y.dot(t0) * t0).normalize_or(t0.any_orthonormal_vector());
    for &s in &rings {
        let (point, t) = route.at(s);
        normal = (normal - normal.dot(t) * t).normalize_or(t.any_orthonormal_vector());
        let binormal = t.cross(normal);
        let radius = route.profile.radius(s).0;
        for j in 0..=m {
            let turns = j as f64 / m as f64;
            let (sin, cos) = (std::f64::consts::TAU * turns).sin_cos();
            let radial = cos * normal + sin * binormal;
            let p = point + radius * radial;
            vertices.push(TubeVertex {
                position: [p.x as f32, p.y as f32, p.z as f32, s as f32],
                normal: [
                    radial.x as f32,
                    radial.y as f32,
                    radial.z as f32,
                    turns as f32,
                ],
            });
        }
    }
    let mut indices = Vec::with_capacity(rings.len().saturating_sub(1) * m * 6);
    let at = |ring: usize, j: usize| (ring * (m + 1) + j) as u32;
    for i in 0..rings.len().saturating_sub(1) {
        for j in 0..m {
            // corners (around, along), as the straight pipe's quads
            indices.extend([
                at(i, j),
                at(i, j + 1),
                at(i + 1, j + 1),
                at(i, j),
                at(i + 1, j + 1),
                at(i + 1, j),
            ]);
        }
    }
    TubeMesh {
        vertices,
        indices,
        rings,
    }
}

/// The arclength range of a route's drawn wall: the route with `margin` m
/// of its straight continuation at each end.
pub fn drawn_range(route: &Route, margin: f64) -> (f64, f64) {
    (-margin, route.length + margin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::route::{Profile, SectionSpec};
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn the_tube_follows_the_bend_at_the_profiles_radius() {
        let route = Route::build(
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
            Profile::Table(vec![(0.0, 0.1), (3.0, 0.05)]),
        );
        let mesh = route_tube(&route, -0.5, route.length + 0.5);
        let m = TUBE_SEGMENTS as usize + 1;
        assert_eq!(mesh.vertices.len(), mesh.rings.len() * m);
        assert_eq!(mesh.indices.len(), (mesh.rings.len() - 1) * 6 * (m - 1));
        // the bend of 90 deg at 5 deg a ring
        let bend = mesh
            .rings
            .iter()
            .filter(|&&s| s > 1.0 && s < 1.0 + 0.25 * std::f64::consts::PI)
            .count();
        assert!(bend >= 17, "{bend} rings in the bend");
        for (i, &s) in mesh.rings.iter().enumerate() {
            let (point, t) = route.at(s);
            let radius = route.profile.radius(s).0;
            for v in &mesh.vertices[i * m..(i + 1) * m] {
                let p = DVec3::new(
                    v.position[0] as f64,
                    v.position[1] as f64,
                    v.position[2] as f64,
                );
                let off = p - point;
                assert!((off.length() - radius).abs() < 1e-6, "ring at {s}: {off}");
                assert!(off.dot(t).abs() < 1e-6, "the ring is across the tangent");
                let n = DVec3::new(v.normal[0] as f64, v.normal[1] as f64, v.normal[2] as f64);
                assert!((n - off / radius).length() < 2e-5, "f32 positions");
            }
        }
        // triangles wound counter-clockwise seen from outside: the face
        // normal points away from the centreline
        for tri in mesh.indices.chunks(3).step_by(97) {
            let p = |k: usize| {
                let v = mesh.vertices[tri[k] as usize].position;
                DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
            };
            let face = (p(1) - p(0)).cross(p(2) - p(0));
            let s = mesh.vertices[tri[0] as usize].position[3] as f64;
            let out = p(0) - route.at(s).0;
            assert!(face.dot(out) > 0.0, "triangle {tri:?} faces inward");
        }
    }
}
