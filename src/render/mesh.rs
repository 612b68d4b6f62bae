//! The unit meshes of the capsules and the index lists that draw a whole
//! batch of them in one indexed draw.
//!
//! **No instancing.** llvmpipe (lavapipe) pays a large fixed cost per
//! instance, so vertex index `i` of the draw stands for unit vertex
//! `i & (UNIT_SLOTS - 1)` placed on tube `i >> UNIT_INDEX_SHIFT`, and the
//! vertex shader pulls both from storage buffers. The index lists are built
//! once per model; a tube's shape only decides which unit mesh its indices
//! name.
//!
//! **Few triangles.** On llvmpipe a frame's cost is mostly per triangle
//! (setup and multisampled rasterisation), so strands and cables are not
//! tessellated tubes but *ribbons*: two triangles around the segment's axis,
//! turned to face the camera (or, in the shadow pass, the light), and shaded
//! with the normal of the round tube they stand for (the fragment shader
//! rebuilds it from the position across the ribbon). A cylinder's outline
//! in perspective is two straight lines, so the silhouette is exact; the
//! ribbon's ends reach half a radius past the nodes to close the joints.
//! Crossings are *billboards*: camera-facing octagons shaded as spheres.
//! Both keep real geometric edges, so 4x MSAA smooths them (a discarded or
//! depth-writing impostor would not be).
//!
//! | shape | mesh | triangles | used for |
//! |---|---|---|---|
//! | [`Shape::Ribbon`] | 4 vertices facing the viewer | 2 | strand segments, hoop cables (main and shadow pass) |
//! | [`Shape::Billboard`] | octagon of 9 vertices | 8 | crossings (a == b) |

use bytemuck::{Pod, Zeroable};
use std::ops::Range;

/// One vertex of a unit mesh. `dir`: for a ribbon, x is the side (-1, +1)
/// and z the distance past the node along the axis, in radii; for a
/// billboard, x and y are the position in the disc (unit radius).
/// `code`: the node it hangs on (0: a, 1: b) plus 2 for a ribbon vertex or
/// 4 for a billboard vertex (see `place` in `shaders/render/tubes.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct UnitVertex {
    /// Offset in the shape's frame, in radii.
    pub dir: [f32; 3],
    /// End and kind (see above), as f32.
    pub code: f32,
}

/// [`UnitVertex::code`] of a ribbon vertex (plus its end, 0 or 1).
pub const CODE_RIBBON: f32 = 2.0;
/// [`UnitVertex::code`] of a billboard vertex.
pub const CODE_BILLBOARD: f32 = 4.0;

/// How far a ribbon reaches past each node along the axis, in radii.
pub const RIBBON_OVERHANG: f32 = 0.5;

/// Bits of a draw index that name the unit vertex.
pub const UNIT_INDEX_SHIFT: u32 = 4;
/// Slots for unit vertices (all meshes together must fit).
pub const UNIT_SLOTS: u32 = 1 << UNIT_INDEX_SHIFT;

/// The unit mesh a tube is drawn with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A camera- (or light-) facing ribbon shaded as a round tube.
    Ribbon,
    /// A camera-facing octagon shaded as a sphere.
    Billboard,
}

/// The unit meshes: one vertex table and, per shape, its triangle list
/// (indices into the table), counter-clockwise seen from the viewer.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitMeshes {
    /// Every shape's vertices, one after the other (at most [`UNIT_SLOTS`]).
    pub vertices: Vec<UnitVertex>,
    /// Triangles of [`Shape::Ribbon`].
    pub ribbon: Vec<u16>,
    /// Triangles of [`Shape::Billboard`].
    pub billboard: Vec<u16>,
}

impl UnitMeshes {
    /// The triangle list of `shape`.
    pub fn indices(&self, shape: Shape) -> &[u16] {
        match shape {
            Shape::Ribbon => &self.ribbon,
            Shape::Billboard => &self.billboard,
        }
    }
}

/// Sides of a crossing's billboard.
pub const BILLBOARD_SIDES: u32 = 8;

/// The unit meshes of every shape.
pub fn unit_meshes() -> UnitMeshes {
    let mut vertices = Vec::new();
    // Ribbon: (side, along) corners; the frame (u, w, facing) is
    // right-handed, so (-1,-c) (+1,-c) (+1,+c) turns counter-clockwise
    // seen from the facing side.
    let c = RIBBON_OVERHANG;
    for (side, along, end) in [
        (-1.0, -c, 0.0),
        (1.0, -c, 0.0),
        (-1.0, c, 1.0),
        (1.0, c, 1.0),
    ] {
        vertices.push(UnitVertex {
            dir: [side, 0.0, along],
            code: CODE_RIBBON + end,
        });
    }
    let ribbon = vec![0, 1, 3, 0, 3, 2];
    // Billboard: a centre and an octagon inscribed in the unit circle.
    let centre = vertices.len() as u16;
    vertices.push(UnitVertex {
        dir: [0.0, 0.0, 0.0],
        code: CODE_BILLBOARD,
    });
    for j in 0..BILLBOARD_SIDES {
        let angle = 2.0 * std::f32::consts::PI * j as f32 / BILLBOARD_SIDES as f32;
        vertices.push(UnitVertex {
            dir: [angle.cos(), angle.sin(), 0.0],
            code: CODE_BILLBOARD,
        });
    }
    let rim = |j: u32| centre + 1 + (j % BILLBOARD_SIDES) as u16;
    let billboard = (0..BILLBOARD_SIDES)
        .flat_map(|j| [centre, rim(j), rim(j + 1)])
        .collect();
    debug_assert!(vertices.len() as u32 <= UNIT_SLOTS);
    UnitMeshes {
        vertices,
        ribbon,
        billboard,
    }
}

/// The index list of one pass: tube `t` of each robot's range drawn with
/// `shape(t)` (`None`: not drawn in this pass). Returns the indices and,
/// per robot, its range of them.
pub fn batch_indices(
    meshes: &UnitMeshes,
    robot_tubes: &[Range<u32>],
    shape: impl Fn(u32) -> Option<Shape>,
) -> (Vec<u32>, Vec<Range<u32>>) {
    let mut indices = Vec::new();
    let mut ranges = Vec::with_capacity(robot_tubes.len());
    for tubes in robot_tubes {
        let start = indices.len() as u32;
        for t in tubes.clone() {
            if let Some(s) = shape(t) {
                let base = t << UNIT_INDEX_SHIFT;
                indices.extend(meshes.indices(s).iter().map(|&k| base | k as u32));
            }
        }
        ranges.push(start..indices.len() as u32);
    }
    (indices, ranges)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Triangles of `indices` laid out in the plane with normal +z (the
    /// facing direction: ribbon (x, z) -> (x, y), billboard (x, y)) turn
    /// counter-clockwise, i.e. face the viewer.
    fn faces_viewer(m: &UnitMeshes, indices: &[u16], ribbon: bool) {
        assert_eq!(indices.len() % 3, 0);
        let pos = |i: u16| {
            let d = m.vertices[i as usize].dir;
            if ribbon {
                Vec3::new(
                    d[0],
                    d[2] + if m.vertices[i as usize].code >= CODE_RIBBON + 1.0 {
                        1.0
                    } else {
                        0.0
                    },
                    0.0,
                )
            } else {
                Vec3::new(d[0], d[1], 0.0)
            }
        };
        for t in indices.chunks(3) {
            let n = (pos(t[1]) - pos(t[0])).cross(pos(t[2]) - pos(t[0]));
            assert!(n.z > 0.0, "triangle {t:?} is clockwise");
        }
    }

    #[test]
    fn every_mesh_faces_the_viewer_and_fits_its_slots() {
        let m = unit_meshes();
        assert!(m.vertices.len() as u32 <= UNIT_SLOTS);
        faces_viewer(&m, &m.ribbon, true);
        faces_viewer(&m, &m.billboard, false);
        assert_eq!(m.ribbon.len() / 3, 2);
        assert_eq!(m.billboard.len() / 3, BILLBOARD_SIDES as usize);
        for &i in &m.billboard {
            let v = m.vertices[i as usize];
            assert_eq!(v.code, CODE_BILLBOARD);
            assert!(Vec3::from(v.dir).length() <= 1.0 + 1e-6);
        }
        for &i in &m.ribbon {
            assert!(m.vertices[i as usize].code >= CODE_RIBBON);
        }
    }

    #[test]
    fn batch_indices_name_tube_and_unit_vertex() {
        let m = unit_meshes();
        let robots = [0..2, 2..3];
        let (all, ranges) = batch_indices(&m, &robots, |t| match t {
            0 => Some(Shape::Ribbon),
            1 => None,
            _ => Some(Shape::Billboard),
        });
        assert_eq!(ranges, vec![0..6, 6..6 + 24]);
        assert_eq!(all[0] >> UNIT_INDEX_SHIFT, 0);
        assert_eq!(all[6] >> UNIT_INDEX_SHIFT, 2);
        assert_eq!(all[6] & (UNIT_SLOTS - 1), m.billboard[0] as u32);
    }
}
