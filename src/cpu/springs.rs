//! Return springs: the prototype's latex tubes, tension-only axial
//! springs between nodes of the same angle on rings i and i + 2.
//!
//! Where the CPU has AVX-512F the springs of a colour (no two share a
//! node) are projected 16 per vector on a padded copy of the
//! displacements, lane by lane [`project_distance`]'s arithmetic, from a
//! packing of the robot's springs held for the frame ([`FrameSprings`]);
//! each colour is filled up to whole chunks with springs on a dummy node
//! (no mass, zero length: skipped). The same bits as one spring after the
//! other (docs/performance.md).

use super::distance::project_distance;
use super::lanes::{pad, unpad, Width};
use super::RobotView;
use crate::model::{DistanceConstraint, Model, RobotInfo};
use std::cell::RefCell;

/// Projects every return spring of one robot once, in colour order.
pub fn springs(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    springs_with(model, robot, view, inv_mass, h, Width::widest());
}

/// [`springs`], in 16-wide vectors where `width` (at most the widest the
/// CPU has) is AVX-512, else one spring at a time; the same bits either way.
pub fn springs_with(
    model: &Model,
    robot: &RobotInfo,
    view: &mut RobotView,
    inv_mass: &[f32],
    h: f32,
    width: Width,
) {
    #[cfg(target_arch = "x86_64")]
    if width.at_most_widest() == Width::Avx512 {
        let done = LANES.with_borrow_mut(|lanes| {
            let key = SpringsKey::of(model, robot, inv_mass);
            if lanes.held != Some(key) && !lanes.pack(model, robot, inv_mass) {
                return false;
            }
            let n = view.displacement.len();
            pad(view.displacement, &mut lanes.padded);
            lanes.padded.push([0.0; 4]);
            // SAFETY: packed (the CPU has AVX-512F: `width` is at most the
            // widest it has), every node checked against the node count
            unsafe { avx512::project(lanes, view.position, h) };
            unpad(&lanes.padded[..n], view.displacement);
            true
        });
        if done {
            return;
        }
    }
    let _ = width;
    for colour in &robot.spring_colours {
        for c in &model.springs[colour.start as usize..colour.end as usize] {
            project_distance(
                c,
                robot.robot_node_start,
                view.position,
                view.displacement,
                inv_mass,
                h,
                true,
            );
        }
    }
}

/// Springs projected side by side by the AVX-512 path.
pub const SPRING_LANES: usize = 16;

thread_local! {
    /// The robot's springs packed for the vector path (one per worker thread).
    static LANES: RefCell<SpringLanes> = RefCell::new(SpringLanes::default());
}

/// What a packing was made from: the model's springs and the robot's
/// spring colours and inverse masses (addresses and lengths) and first node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct SpringsKey([usize; 7]);

impl SpringsKey {
    fn of(model: &Model, robot: &RobotInfo, inv_mass: &[f32]) -> Self {
        SpringsKey([
            model.springs.as_ptr() as usize,
            model.springs.len(),
            robot.spring_colours.as_ptr() as usize,
            robot.spring_colours.len(),
            inv_mass.as_ptr() as usize,
            inv_mass.len(),
            robot.robot_node_start as usize,
        ])
    }
}

/// One robot's springs in struct-of-arrays form, colour by colour, each
/// colour filled up to whole chunks of [`SPRING_LANES`].
#[derive(Debug, Default)]
struct SpringLanes {
    /// Nodes a, b: offsets `4 i` into the padded displacements, `3 i`
    /// into the positions.
    padded_node: [Vec<u32>; 2],
    node: [Vec<u32>; 2],
    rest: Vec<f32>,
    compliance: Vec<f32>,
    inv_mass: [Vec<f32>; 2],
    colours: Vec<std::ops::Range<usize>>,
    /// The padded displacements (the robot's nodes, then the dummy node).
    padded: Vec<[f32; 4]>,
    nodes: usize,
    held: Option<SpringsKey>,
}

impl SpringLanes {
    /// Packs the robot's springs; false where a node is out of range.
    fn pack(&mut self, model: &Model, robot: &RobotInfo, inv_mass: &[f32]) -> bool {
        self.held = None;
        let n = inv_mass.len();
        if n >= u32::MAX as usize / 4 - 1 {
            return false;
        }
        let base = robot.robot_node_start;
        for v in self.padded_node.iter_mut().chain(self.node.iter_mut()) {
            v.clear();
        }
        for v in self.inv_mass.iter_mut() {
            v.clear();
        }
        self.rest.clear();
        self.compliance.clear();
        self.colours.clear();
        let push = |lanes: &mut Self, i: [u32; 2], w: [f32; 2], c: &DistanceConstraint| {
            for m in 0..2 {
                lanes.padded_node[m].push(4 * i[m]);
                lanes.node[m].push(3 * i[m]);
                lanes.inv_mass[m].push(w[m]);
            }
            lanes.rest.push(c.rest_length);
            lanes.compliance.push(c.compliance);
        };
        for colour in &robot.spring_colours {
            let start = self.rest.len();
            for c in &model.springs[colour.start as usize..colour.end as usize] {
                let i = [c.a, c.b].map(|x| x.wrapping_sub(base));
                if i.iter().any(|&x| x as usize >= n) {
                    return false;
                }
                push(self, i, i.map(|x| inv_mass[x as usize]), c);
            }
            let dummy = DistanceConstraint {
                a: 0,
                b: 0,
                rest_length: 0.0,
                compliance: 0.0,
            };
            while !(self.rest.len() - start).is_multiple_of(SPRING_LANES) {
                // the dummy node: after the robot's in the padded
                // displacements; its position offset is the robot's node
                // 0 (any node: the displacement term is 0 - 0 and the
                // positions' p_a - p_b of one node is 0)
                push(self, [n as u32; 2], [0.0; 2], &dummy);
                let last = self.node[0].len() - 1;
                self.node[0][last] = 0;
                self.node[1][last] = 0;
            }
            self.colours.push(start..self.rest.len());
        }
        self.nodes = n;
        true
    }
}

/// Holds one robot's packed springs for the substeps of a frame
/// ([`crate::cpu::step_robot_frame`]), as [`crate::cpu::bend::FrameLanes`]
/// does for the bend constraints.
pub struct FrameSprings<'a> {
    _model: std::marker::PhantomData<&'a Model>,
}

impl<'a> FrameSprings<'a> {
    /// Packs `robot`'s springs for this thread's next substeps (where the
    /// CPU has AVX-512F).
    pub fn hold(model: &'a Model, robot: &RobotInfo) -> Self {
        if Width::widest() == Width::Avx512 {
            let inv_mass = &model.inv_mass[robot.nodes()];
            LANES.with_borrow_mut(|lanes| {
                lanes.held = lanes
                    .pack(model, robot, inv_mass)
                    .then(|| SpringsKey::of(model, robot, inv_mass));
            });
        }
        FrameSprings {
            _model: std::marker::PhantomData,
        }
    }
}

impl Drop for FrameSprings<'_> {
    fn drop(&mut self) {
        LANES.with_borrow_mut(|lanes| lanes.held = None);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{SpringLanes, SPRING_LANES as L};
    use crate::cpu::lanes::avx512::{gather3, gather4, scatter4, xor};
    use std::arch::x86_64::*;

    /// Projects every packed spring, colour by colour, 16 at a time:
    /// [`super::project_distance`]'s arithmetic (tension only) lane by lane.
    ///
    /// # Safety
    /// The CPU must have AVX-512F; `lanes` must have been packed for a
    /// robot of `position.len()` nodes, `lanes.padded` holding them and the
    /// dummy node.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn project(lanes: &mut SpringLanes, position: &[[f32; 3]], h: f32) {
        assert!(position.len() == lanes.nodes && lanes.padded.len() == lanes.nodes + 1);
        let pos = position.as_ptr() as *const f32;
        let disp = lanes.padded.as_mut_ptr() as *mut f32;
        let zero = _mm512_setzero_ps();
        let sign = _mm512_set1_ps(-0.0);
        let tiny = _mm512_set1_ps(1e-12);
        let hh = _mm512_set1_ps(h * h);
        let lanes = &*lanes;
        for range in &lanes.colours {
            let mut k = range.start;
            while k < range.end {
                let mut node = [[0usize; L]; 2];
                let mut padded = [[0usize; L]; 2];
                for m in 0..2 {
                    let v = lanes.node[m].as_ptr().add(k);
                    let p = lanes.padded_node[m].as_ptr().add(k);
                    for l in 0..L {
                        node[m][l] = *v.add(l) as usize;
                        padded[m][l] = *p.add(l) as usize;
                    }
                }
                let pa = gather3(pos, &node[0]);
                let pb = gather3(pos, &node[1]);
                let da = gather4(disp, &padded[0]);
                let db = gather4(disp, &padded[1]);
                let wa = _mm512_loadu_ps(lanes.inv_mass[0].as_ptr().add(k));
                let wb = _mm512_loadu_ps(lanes.inv_mass[1].as_ptr().add(k));
                let rest = _mm512_loadu_ps(lanes.rest.as_ptr().add(k));
                let compliance = _mm512_loadu_ps(lanes.compliance.as_ptr().add(k));
                // delta = (p_a - p_b) + (d_a - d_b)
                let mut delta = [zero; 3];
                for j in 0..3 {
                    delta[j] =
                        _mm512_add_ps(_mm512_sub_ps(pa[j], pb[j]), _mm512_sub_ps(da[j], db[j]));
                }
                let length = _mm512_sqrt_ps(_mm512_add_ps(
                    _mm512_add_ps(
                        _mm512_mul_ps(delta[0], delta[0]),
                        _mm512_mul_ps(delta[1], delta[1]),
                    ),
                    _mm512_mul_ps(delta[2], delta[2]),
                ));
                let mut n = [zero; 3];
                for j in 0..3 {
                    n[j] = _mm512_div_ps(delta[j], length);
                }
                let violation = _mm512_sub_ps(length, rest);
                let alpha_tilde = _mm512_div_ps(compliance, hh);
                let denominator = _mm512_add_ps(_mm512_add_ps(wa, wb), alpha_tilde);
                // skipped where `length <= 1e-12`, `violation <= 0` (tension
                // only) or `denominator <= 0` (each false for NaN)
                let ok = _mm512_cmp_ps_mask::<_CMP_NLE_UQ>(length, tiny)
                    & _mm512_cmp_ps_mask::<_CMP_NLE_UQ>(violation, zero)
                    & _mm512_cmp_ps_mask::<_CMP_NLE_UQ>(denominator, zero);
                let dlambda = _mm512_div_ps(xor(violation, sign), denominator);
                let step_a = _mm512_mul_ps(wa, dlambda);
                let step_b = _mm512_mul_ps(wb, dlambda);
                let mut new_a = [zero; 3];
                let mut new_b = [zero; 3];
                for j in 0..3 {
                    let a = _mm512_add_ps(da[j], _mm512_mul_ps(n[j], step_a));
                    let b = _mm512_sub_ps(db[j], _mm512_mul_ps(n[j], step_b));
                    new_a[j] = _mm512_mask_blend_ps(ok, da[j], a);
                    new_b[j] = _mm512_mask_blend_ps(ok, db[j], b);
                }
                scatter4(disp, &padded[0], new_a);
                scatter4(disp, &padded[1], new_b);
                k += L;
            }
        }
    }
}
