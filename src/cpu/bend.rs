//! Strand bend (and ring bend): the sagitta of a node triple keeps
//! its rest length.
//!
//! For consecutive nodes a, b, c (along a strand, or around a ring) the
//! sagitta is `s = x_b - (x_a + x_c) / 2` and the constraint is
//! `C = |s| - s0`, with `grad_b C = e`, `grad_a C = grad_c C = -e / 2`,
//! `e = s / |s|`. The corrections sum to zero and are parallel to `s`, so
//! linear and angular momentum are kept. The gradient on the middle node
//! has unit length at any turning angle, so the constraint is as well
//! conditioned as a stretch constraint, unlike the outer-distance form
//! `|x_a - x_c|`, whose leverage on a bend vanishes as the triple
//! straightens. Where `|s| = 0` the gradient is undefined and the constraint
//! is skipped (guarded): a straight triple whose rest sagitta is 0 is then
//! satisfied. XPBD: `dlambda = -C / (w_b + (w_a + w_c) / 4 + compliance / h^2)`.
//!
//! On x86-64 the sweeps project 16 (AVX-512F) or 8 (AVX2) constraints of a
//! colour per vector, on padded copies of the positions and displacements,
//! with the scalar arithmetic's bits (docs/performance.md).
//!
//! (A form that also held the sagitta's direction against the surface
//! normal, `s . n` with `n` from the crossing strand, was tried: with exact
//! gradients it still fed energy into a free mesh every substep, so the
//! tube's roundness comes from ring bending instead; see [`crate::builder`].)

use super::lanes::{pad, unpad, Width};
use super::{relative, RobotView};
use crate::model::{BendConstraint, Model, RobotInfo};
use glam::Vec3;
use std::cell::RefCell;

/// The sagitta vector of a triple.
#[inline]
pub fn sagitta(xa: Vec3, xb: Vec3, xc: Vec3) -> Vec3 {
    xb - (xa + xc) * 0.5
}

/// `|s|` at or below this (m) leaves the constraint unprojected.
pub const SAGITTA_EPSILON: f32 = 1e-9;

/// Value `C = |s| - s0` and gradients (a, b, c) of a bend constraint, or
/// `None` where `|s| <= SAGITTA_EPSILON`.
#[inline]
pub fn bend_gradient(xa: Vec3, xb: Vec3, xc: Vec3, rest_sagitta: f32) -> Option<(f32, [Vec3; 3])> {
    let s = sagitta(xa, xb, xc);
    let length = s.length();
    if length <= SAGITTA_EPSILON {
        return None;
    }
    let e = s * (1.0 / length);
    Some((length - rest_sagitta, [e * -0.5, e, e * -0.5]))
}

/// The sagitta of nodes a, b, c during a substep, formed from differences
/// so the displacements keep their precision:
/// `s = ((x_b - x_a) + (x_b - x_c)) / 2`.
#[inline]
pub fn sagitta_of(
    position: &[[f32; 3]],
    displacement: &[[f32; 3]],
    a: usize,
    b: usize,
    c: usize,
) -> Vec3 {
    (relative(position, displacement, b, a) + relative(position, displacement, b, c)) * 0.5
}

/// Projects one bend constraint on the substep displacements, `lambda`
/// (m kg) being the multiplier the constraint has accumulated over the
/// substep's earlier sweeps (0 in the first); returns `dlambda` (m kg):
/// `dlambda = (-C - alpha~ lambda) / (w_b + (w_a + w_c) / 4 + alpha~)`,
/// `alpha~ = compliance / h^2` (XPBD, Macklin et al. 2016, eq. 18). Without
/// the `alpha~ lambda` term every sweep would pull the constraint to its
/// rest shape afresh, and `n` sweeps would make the set up to `n` times
/// stiffer than its compliance (docs/physics.md "Bending: more sweeps").
#[inline]
pub fn project_bend(
    c: &BendConstraint,
    base: u32,
    position: &[[f32; 3]],
    displacement: &mut [[f32; 3]],
    inv_mass: &[f32],
    h: f32,
    lambda: f32,
) -> f32 {
    project_bend_on(c, base, position, displacement, inv_mass, h, lambda)
}

/// [`project_bend`] on displacements of `W >= 3` components (x, y, z
/// first; a padded array's fourth left alone).
#[inline]
fn project_bend_on<const W: usize>(
    c: &BendConstraint,
    base: u32,
    position: &[[f32; 3]],
    displacement: &mut [[f32; W]],
    inv_mass: &[f32],
    h: f32,
    lambda: f32,
) -> f32 {
    let (a, b, cc) = (
        (c.a - base) as usize,
        (c.b - base) as usize,
        (c.c - base) as usize,
    );
    let p = |i: usize| Vec3::from_array(position[i]);
    let d = |i: usize| Vec3::from_slice(&displacement[i][..3]);
    // sagitta_of: ((p_b - p_a) + (d_b - d_a) + ((p_b - p_c) + (d_b - d_c))) / 2
    let s = (((p(b) - p(a)) + (d(b) - d(a))) + ((p(b) - p(cc)) + (d(b) - d(cc)))) * 0.5;
    // bend_gradient of (0, s, 0) is that of the triple: it depends on s only.
    let Some((violation, [ga, gb, gc])) = bend_gradient(Vec3::ZERO, s, Vec3::ZERO, c.rest_sagitta)
    else {
        return 0.0;
    };
    let (wa, wb, wc) = (inv_mass[a], inv_mass[b], inv_mass[cc]);
    let alpha = c.compliance * (1.0 / (h * h));
    let denominator = wb + 0.25 * (wa + wc) + alpha;
    if denominator <= 0.0 {
        return 0.0;
    }
    let dlambda = (-violation - alpha * lambda) / denominator;
    let (da, db, dc) = (d(a), d(b), d(cc));
    (da + ga * (wa * dlambda)).write_to_slice(&mut displacement[a][..3]);
    (db + gb * (wb * dlambda)).write_to_slice(&mut displacement[b][..3]);
    (dc + gc * (wc * dlambda)).write_to_slice(&mut displacement[cc][..3]);
    dlambda
}

thread_local! {
    /// The bend stage's multipliers, one per bend constraint of the robot
    /// being stepped, accumulated over the sweeps of one substep (one per
    /// worker thread; no allocation per substep).
    static LAMBDA: RefCell<Vec<f32>> = const { RefCell::new(Vec::new()) };
}

/// Projects every bend constraint of one robot `bend_iterations` times
/// (Gauss-Seidel sweeps), in colour order, each constraint's multiplier
/// accumulated over the sweeps of the substep (XPBD), so the sweeps
/// converge on the substep's implicit solve instead of stiffening the set.
pub fn bend(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    bend_with(model, robot, view, inv_mass, h, Width::widest());
}

/// The robot's bend constraints (every colour, in order) and the index of
/// the first in [`Model::bend`].
fn robot_bends<'m>(model: &'m Model, robot: &RobotInfo) -> (usize, &'m [BendConstraint]) {
    let colours = &robot.bend_colours;
    let first = colours.iter().map(|r| r.start).min().unwrap_or(0) as usize;
    let end = colours.iter().map(|r| r.end).max().unwrap_or(0) as usize;
    (first, &model.bend[first..end.max(first)])
}

/// [`bend`], with the sweeps in vectors of at most `width` (as wide as the
/// CPU has) or every constraint projected on its own ([`Width::Scalar`]);
/// the same bits at every width (a benchmark's baseline and a test's
/// reference).
pub fn bend_with(
    model: &Model,
    robot: &RobotInfo,
    view: &mut RobotView,
    inv_mass: &[f32],
    h: f32,
    width: Width,
) {
    let width = width.at_most_widest();
    let vector = width >= Width::Avx2;
    let base = robot.robot_node_start;
    let (first, constraints) = robot_bends(model, robot);
    let colour_ranges = || {
        robot
            .bend_colours
            .iter()
            .map(move |c| c.start as usize - first..c.end as usize - first)
    };
    LAMBDA.with_borrow_mut(|lambda| {
        lambda.clear();
        LANES.with_borrow_mut(|lanes| {
            let key = LanesKey::of(constraints, &robot.bend_colours, base, inv_mass);
            let packed = vector
                && (lanes.held == Some(key)
                    || lanes.pack(constraints, colour_ranges(), base, inv_mass));
            #[cfg(target_arch = "x86_64")]
            if packed {
                // the sweeps on padded copies of the positions and
                // displacements (one 16-byte move per node in and out of
                // the vectors), with the dummy node the packing's filler
                // constraints name at the end
                lambda.resize(lanes.rest.len(), 0.0);
                PADDED.with_borrow_mut(|(padded_position, padded)| {
                    let n = view.displacement.len();
                    pad(view.position, padded_position);
                    padded_position.push([0.0; 4]);
                    pad(view.displacement, padded);
                    padded.push([0.0; 4]);
                    for sweep in 0..robot.params.bend_iterations.max(1) {
                        for colour in 0..lanes.colours.len() {
                            let range = lanes.colours[colour].clone();
                            // sweep 0 of this substep forms the position terms
                            let first = sweep == 0;
                            let mut done = range.start;
                            if width == Width::Avx512 {
                                // SAFETY: as below, and the CPU has AVX-512F
                                // (`width` is at most the widest it has)
                                done = unsafe {
                                    avx512::project_packed(
                                        lanes,
                                        range.clone(),
                                        padded_position,
                                        padded,
                                        h,
                                        lambda,
                                        first,
                                    )
                                };
                            }
                            // SAFETY: `pack` returns true only where the
                            // CPU has AVX2, and it checked every node
                            // against the robot's node count
                            let done = unsafe {
                                avx2::project_packed(
                                    lanes,
                                    done..range.end,
                                    padded_position,
                                    padded,
                                    h,
                                    lambda,
                                    first,
                                )
                            };
                            // (every packed colour is whole chunks)
                            debug_assert_eq!(done, range.end);
                        }
                    }
                    unpad(&padded[..n], view.displacement);
                });
                return;
            }
            lambda.resize(constraints.len(), 0.0);
            for _ in 0..robot.params.bend_iterations.max(1) {
                for range in colour_ranges() {
                    for k in range {
                        lambda[k] += project_bend(
                            &constraints[k],
                            base,
                            view.position,
                            view.displacement,
                            inv_mass,
                            h,
                            lambda[k],
                        );
                    }
                }
            }
        });
    });
}

/// Nodes as `[x, y, z, 0]` ([`crate::cpu::lanes::pad`]).
type Padded = Vec<[f32; 4]>;

thread_local! {
    /// The padded copies of the positions and displacements the vector
    /// sweeps work on.
    static PADDED: RefCell<(Padded, Padded)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

thread_local! {
    /// The robot's bend constraints repacked for the vector sweeps (one per
    /// worker thread; no allocation per substep once grown).
    static LANES: RefCell<BendLanes> = RefCell::new(BendLanes::default());
}

/// What a packing of [`BendLanes`] was made from: the constraints', the
/// colours' and the inverse masses' addresses and lengths and the robot's
/// first node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct LanesKey([usize; 7]);

impl LanesKey {
    fn of(
        constraints: &[BendConstraint],
        colours: &[std::ops::Range<u32>],
        base: u32,
        inv_mass: &[f32],
    ) -> Self {
        LanesKey([
            constraints.as_ptr() as usize,
            constraints.len(),
            colours.as_ptr() as usize,
            colours.len(),
            base as usize,
            inv_mass.as_ptr() as usize,
            inv_mass.len(),
        ])
    }
}

/// Holds one robot's packed bend constraints for the substeps of a frame
/// ([`crate::cpu::step_robot_frame`]): while it lives, the bend stage on
/// this thread reuses the packing instead of repacking every substep. The
/// model is borrowed for the guard's life, so it cannot change under it;
/// outside a frame (a stage called on its own) the stage packs afresh.
pub struct FrameLanes<'a> {
    _model: std::marker::PhantomData<&'a Model>,
}

impl<'a> FrameLanes<'a> {
    /// Packs `robot`'s bend constraints for this thread's next substeps.
    pub fn hold(model: &'a Model, robot: &RobotInfo) -> Self {
        let (first, constraints) = robot_bends(model, robot);
        let inv_mass = &model.inv_mass[robot.nodes()];
        let base = robot.robot_node_start;
        let colours = robot
            .bend_colours
            .iter()
            .map(|c| c.start as usize - first..c.end as usize - first);
        LANES.with_borrow_mut(|lanes| {
            lanes.held = lanes
                .pack(constraints, colours, base, inv_mass)
                .then(|| LanesKey::of(constraints, &robot.bend_colours, base, inv_mass));
        });
        FrameLanes {
            _model: std::marker::PhantomData,
        }
    }
}

impl Drop for FrameLanes<'_> {
    fn drop(&mut self) {
        LANES.with_borrow_mut(|lanes| lanes.held = None);
    }
}

/// One robot's bend constraints in struct-of-arrays form, as the vector
/// sweeps read them: per constraint its three robot-local nodes, rest
/// sagitta, compliance and the nodes' inverse masses, each in its own
/// contiguous array.
#[derive(Debug, Default)]
pub struct BendLanes {
    /// Nodes a, b, c as offsets `4 i` into the padded positions and
    /// displacements (`[x, y, z, 0]` per node, [`crate::cpu::lanes::pad`]).
    padded_node: [Vec<u32>; 3],
    rest: Vec<f32>,
    compliance: Vec<f32>,
    inv_mass: [Vec<f32>; 3],
    /// `p_b - p_a` and `p_b - p_c` per component, from the substep's
    /// positions (fixed over its sweeps): the terms of the sagitta's
    /// `((p_b - p_a) + (d_b - d_a)) + ((p_b - p_c) + (d_b - d_c))` that do
    /// not change from sweep to sweep, formed by the first sweep and
    /// loaded by the later ones.
    position_differences: [[Vec<f32>; 3]; 2],
    /// The colours as ranges of the packing, each a whole number of
    /// chunks of 16: a colour's last chunk is filled up with constraints
    /// on the dummy node (`nodes - 1`, after the robot's: no mass, no
    /// compliance, zero sagitta, so skipped), and no constraint is left to
    /// the scalar projection.
    colours: Vec<std::ops::Range<usize>>,
    /// The padded arrays' length: the robot's nodes and the dummy node.
    nodes: usize,
    /// The packing a [`FrameLanes`] holds for the current frame.
    held: Option<LanesKey>,
}

impl BendLanes {
    /// Repacks `constraints` (robot-local nodes `x - base`), colour by
    /// colour (`colours`, ranges into `constraints`), each colour filled up
    /// to whole chunks of [`WIDE_BEND_LANES`]; returns false (and packs
    /// nothing) where the vector sweeps cannot run: no AVX2, or a node
    /// outside `inv_mass`'s range.
    fn pack(
        &mut self,
        constraints: &[BendConstraint],
        colours: impl Iterator<Item = std::ops::Range<usize>>,
        base: u32,
        inv_mass: &[f32],
    ) -> bool {
        self.held = None;
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            let n = inv_mass.len();
            if n >= u32::MAX as usize / 4 - 1 {
                return false;
            }
            for v in self.padded_node.iter_mut() {
                v.clear();
            }
            for v in self.inv_mass.iter_mut() {
                v.clear();
            }
            self.rest.clear();
            self.compliance.clear();
            self.colours.clear();
            for range in colours {
                let start = self.rest.len();
                for c in &constraints[range] {
                    let i = [c.a, c.b, c.c].map(|x| x.wrapping_sub(base));
                    if i.iter().any(|&x| x as usize >= n) {
                        return false;
                    }
                    for m in 0..3 {
                        self.padded_node[m].push(4 * i[m]);
                        self.inv_mass[m].push(inv_mass[i[m] as usize]);
                    }
                    self.rest.push(c.rest_sagitta);
                    self.compliance.push(c.compliance);
                }
                while !(self.rest.len() - start).is_multiple_of(WIDE_BEND_LANES) {
                    for m in 0..3 {
                        self.padded_node[m].push(4 * n as u32);
                        self.inv_mass[m].push(0.0);
                    }
                    self.rest.push(0.0);
                    self.compliance.push(0.0);
                }
                self.colours.push(start..self.rest.len());
            }
            for v in self.position_differences.iter_mut().flatten() {
                v.clear();
                v.resize(self.rest.len(), 0.0);
            }
            self.nodes = n + 1;
            return true;
        }
        let _ = (constraints, colours, base, inv_mass);
        false
    }
}

/// Constraints of one colour projected side by side by the vector sweeps:
/// on x86-64 with AVX2, the bend stage gathers 8 constraints of a colour
/// (no two share a node) into 8-wide vectors and projects them together,
/// lane by lane the arithmetic of [`project_bend`] in the same order (no
/// fused multiply-add; IEEE division and square root), so the result is
/// bit for bit that of projecting them one after the other, as every
/// constraint is on other CPUs.
pub const BEND_LANES: usize = 8;

/// Constraints projected side by side by the AVX-512 sweeps.
pub const WIDE_BEND_LANES: usize = 16;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{BendLanes, BEND_LANES as L, SAGITTA_EPSILON};
    use crate::cpu::lanes::avx2::{gather4, scatter4};
    use std::arch::x86_64::*;

    /// The vector constants of the sweeps.
    struct Constants {
        inv_h2: __m256,
        half: __m256,
        quarter: __m256,
        minus_half: __m256,
        epsilon: __m256,
        zero: __m256,
        sign: __m256,
    }

    /// One chunk of 8 constraints in flight.
    struct Chunk {
        node: [[usize; L]; 3],
        rest: __m256,
        compliance: __m256,
        w: [__m256; 3],
        /// `p_b - p_a`, `p_b - p_c`
        p: [[__m256; 3]; 2],
        d: [[__m256; 3]; 3],
        lam: __m256,
        e: [__m256; 3],
        dlambda: __m256,
        ok: __m256,
    }

    /// Gathers chunk `k..k + 8` of the packed constraints. In a substep's
    /// first sweep (`FIRST`) the position terms are formed from the padded
    /// positions `pos` and kept in `differences` for the later sweeps,
    /// which load them from there.
    #[inline(always)]
    unsafe fn load<const FIRST: bool>(
        lanes: &BendLanes,
        k: usize,
        disp: *const f32,
        pos: *const f32,
        differences: &[[*mut f32; 3]; 2],
        lam: *const f32,
    ) -> Chunk {
        let mut node = [[0usize; L]; 3];
        for m in 0..3 {
            let v = lanes.padded_node[m].as_ptr().add(k);
            for l in 0..L {
                node[m][l] = *v.add(l) as usize;
            }
        }
        // (loops, not closures: a closure would not inherit AVX2)
        let zero = _mm256_setzero_ps();
        let mut w = [zero; 3];
        let mut p = [[zero; 3]; 2];
        let mut d = [[zero; 3]; 3];
        for m in 0..3 {
            w[m] = _mm256_loadu_ps(lanes.inv_mass[m].as_ptr().add(k));
            d[m] = gather4(disp, &node[m]);
        }
        if FIRST {
            let mut x = [[zero; 3]; 3];
            for m in 0..3 {
                x[m] = gather4(pos, &node[m]);
            }
            for j in 0..3 {
                // p_b - p_a, p_b - p_c
                p[0][j] = _mm256_sub_ps(x[1][j], x[0][j]);
                p[1][j] = _mm256_sub_ps(x[1][j], x[2][j]);
                _mm256_storeu_ps(differences[0][j].add(k), p[0][j]);
                _mm256_storeu_ps(differences[1][j].add(k), p[1][j]);
            }
        } else {
            for q in 0..2 {
                for j in 0..3 {
                    p[q][j] = _mm256_loadu_ps(differences[q][j].add(k));
                }
            }
        }
        Chunk {
            rest: _mm256_loadu_ps(lanes.rest.as_ptr().add(k)),
            compliance: _mm256_loadu_ps(lanes.compliance.as_ptr().add(k)),
            w,
            p,
            d,
            lam: _mm256_loadu_ps(lam.add(k)),
            node,
            e: [zero; 3],
            dlambda: zero,
            ok: zero,
        }
    }

    /// The chunk's `dlambda` (0 in a skipped lane), direction and mask:
    /// [`super::project_bend`]'s arithmetic, lane by lane.
    #[inline(always)]
    unsafe fn solve(mut c: Chunk, k: &Constants) -> Chunk {
        let (p, d) = (&c.p, &c.d);
        // s = ((p_b - p_a) + (d_b - d_a) + ((p_b - p_c) + (d_b - d_c))) * 0.5
        let mut s = [k.zero; 3];
        for j in 0..3 {
            let ba = _mm256_add_ps(p[0][j], _mm256_sub_ps(d[1][j], d[0][j]));
            let bc = _mm256_add_ps(p[1][j], _mm256_sub_ps(d[1][j], d[2][j]));
            s[j] = _mm256_mul_ps(_mm256_add_ps(ba, bc), k.half);
        }
        let length = _mm256_sqrt_ps(_mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(s[0], s[0]), _mm256_mul_ps(s[1], s[1])),
            _mm256_mul_ps(s[2], s[2]),
        ));
        let inv_length = _mm256_div_ps(_mm256_set1_ps(1.0), length);
        for j in 0..3 {
            c.e[j] = _mm256_mul_ps(s[j], inv_length);
        }
        let violation = _mm256_sub_ps(length, c.rest);
        let alpha = _mm256_mul_ps(c.compliance, k.inv_h2);
        let w = &c.w;
        let denominator = _mm256_add_ps(
            _mm256_add_ps(w[1], _mm256_mul_ps(k.quarter, _mm256_add_ps(w[0], w[2]))),
            alpha,
        );
        // project_bend skips a lane where `length <= eps` or
        // `denominator <= 0` (false for NaN): "not less or equal"
        c.ok = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_NLE_UQ>(length, k.epsilon),
            _mm256_cmp_ps::<_CMP_NLE_UQ>(denominator, k.zero),
        );
        let dl = _mm256_div_ps(
            _mm256_sub_ps(
                _mm256_xor_ps(violation, k.sign),
                _mm256_mul_ps(alpha, c.lam),
            ),
            denominator,
        );
        c.dlambda = _mm256_and_ps(dl, c.ok);
        c
    }

    /// Writes the chunk's multipliers and corrected displacements.
    #[inline(always)]
    unsafe fn store(c: Chunk, k: usize, disp: *mut f32, lam: *mut f32, consts: &Constants) {
        _mm256_storeu_ps(lam.add(k), _mm256_add_ps(c.lam, c.dlambda));
        let mut outer = c.e;
        for o in outer.iter_mut() {
            *o = _mm256_mul_ps(*o, consts.minus_half);
        }
        for m in 0..3 {
            let g = if m == 1 { c.e } else { outer };
            let step = _mm256_mul_ps(c.w[m], c.dlambda);
            let mut out = [consts.zero; 3];
            for j in 0..3 {
                let moved = _mm256_add_ps(c.d[m][j], _mm256_mul_ps(g[j], step));
                out[j] = _mm256_blendv_ps(c.d[m][j], moved, c.ok);
            }
            scatter4(disp, &c.node[m], out);
        }
    }

    /// Projects the packed constraints `range` of one colour, 8 at a time,
    /// on the padded displacements, accumulating into `lambda[range]`;
    /// returns where it stopped (the last `len % 8`, none in a packed
    /// colour, would be left to the scalar projection). `first`: the
    /// substep's first sweep, which forms the position terms from the
    /// padded positions `position` (the later sweeps reuse them).
    ///
    /// # Safety
    /// The CPU must have AVX2, and `lanes` must have been packed for these
    /// node arrays (every node below `lanes.nodes`); a sweep that is not
    /// the first must follow a first sweep of the same substep.
    #[target_feature(enable = "avx2")]
    pub unsafe fn project_packed(
        lanes: &mut BendLanes,
        range: std::ops::Range<usize>,
        position: &[[f32; 4]],
        displacement: &mut [[f32; 4]],
        h: f32,
        lambda: &mut [f32],
        first: bool,
    ) -> usize {
        assert!(lanes.nodes == displacement.len() && lanes.nodes == position.len());
        assert!(range.end <= lanes.rest.len() && lambda.len() == lanes.rest.len());
        let whole = range.start + (range.end - range.start) / L * L;
        let constants = Constants {
            inv_h2: _mm256_set1_ps(1.0 / (h * h)),
            half: _mm256_set1_ps(0.5),
            quarter: _mm256_set1_ps(0.25),
            minus_half: _mm256_set1_ps(-0.5),
            epsilon: _mm256_set1_ps(SAGITTA_EPSILON),
            zero: _mm256_setzero_ps(),
            sign: _mm256_set1_ps(-0.0),
        };
        let disp = displacement.as_mut_ptr() as *mut f32;
        let pos = position.as_ptr() as *const f32;
        let lam = lambda.as_mut_ptr();
        let [ba, bc] = &mut lanes.position_differences;
        let differences = [
            [ba[0].as_mut_ptr(), ba[1].as_mut_ptr(), ba[2].as_mut_ptr()],
            [bc[0].as_mut_ptr(), bc[1].as_mut_ptr(), bc[2].as_mut_ptr()],
        ];
        let lanes = &*lanes;
        let mut k = range.start;
        if first {
            while k < whole {
                let chunk = load::<true>(lanes, k, disp, pos, &differences, lam);
                store(solve(chunk, &constants), k, disp, lam, &constants);
                k += L;
            }
        } else {
            while k < whole {
                let chunk = load::<false>(lanes, k, disp, pos, &differences, lam);
                store(solve(chunk, &constants), k, disp, lam, &constants);
                k += L;
            }
        }
        whole
    }
}

/// The bend sweeps 16 constraints at a time (AVX-512): [`avx2`]'s kernel
/// in 16-wide vectors, lane by lane the same arithmetic, with mask
/// registers for the skipped lanes.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{BendLanes, SAGITTA_EPSILON};
    use crate::cpu::lanes::avx512::{gather4, scatter4, xor, L};
    use std::arch::x86_64::*;

    /// The vector constants of the sweeps.
    struct Constants {
        inv_h2: __m512,
        half: __m512,
        quarter: __m512,
        minus_half: __m512,
        epsilon: __m512,
        zero: __m512,
        sign: __m512,
        one: __m512,
    }

    /// One chunk of 16 constraints in flight.
    struct Chunk {
        node: [[usize; L]; 3],
        rest: __m512,
        compliance: __m512,
        w: [__m512; 3],
        /// `p_b - p_a`, `p_b - p_c`
        p: [[__m512; 3]; 2],
        d: [[__m512; 3]; 3],
        lam: __m512,
        e: [__m512; 3],
        dlambda: __m512,
        ok: __mmask16,
    }

    /// Gathers chunk `k..k + 16` (see [`super::avx2`]'s `load`).
    #[inline(always)]
    unsafe fn load<const FIRST: bool>(
        lanes: &BendLanes,
        k: usize,
        disp: *const f32,
        pos: *const f32,
        differences: &[[*mut f32; 3]; 2],
        lam: *const f32,
    ) -> Chunk {
        let mut node = [[0usize; L]; 3];
        for m in 0..3 {
            let v = lanes.padded_node[m].as_ptr().add(k);
            for l in 0..L {
                node[m][l] = *v.add(l) as usize;
            }
        }
        let zero = _mm512_setzero_ps();
        let mut w = [zero; 3];
        let mut p = [[zero; 3]; 2];
        let mut d = [[zero; 3]; 3];
        for m in 0..3 {
            w[m] = _mm512_loadu_ps(lanes.inv_mass[m].as_ptr().add(k));
            d[m] = gather4(disp, &node[m]);
        }
        if FIRST {
            let mut x = [[zero; 3]; 3];
            for m in 0..3 {
                x[m] = gather4(pos, &node[m]);
            }
            for j in 0..3 {
                // p_b - p_a, p_b - p_c
                p[0][j] = _mm512_sub_ps(x[1][j], x[0][j]);
                p[1][j] = _mm512_sub_ps(x[1][j], x[2][j]);
                _mm512_storeu_ps(differences[0][j].add(k), p[0][j]);
                _mm512_storeu_ps(differences[1][j].add(k), p[1][j]);
            }
        } else {
            for q in 0..2 {
                for j in 0..3 {
                    p[q][j] = _mm512_loadu_ps(differences[q][j].add(k));
                }
            }
        }
        Chunk {
            rest: _mm512_loadu_ps(lanes.rest.as_ptr().add(k)),
            compliance: _mm512_loadu_ps(lanes.compliance.as_ptr().add(k)),
            w,
            p,
            d,
            lam: _mm512_loadu_ps(lam.add(k)),
            node,
            e: [zero; 3],
            dlambda: zero,
            ok: 0,
        }
    }

    /// The chunk's `dlambda` (0 in a skipped lane), direction and mask:
    /// [`super::project_bend`]'s arithmetic, lane by lane.
    #[inline(always)]
    unsafe fn solve(mut c: Chunk, k: &Constants) -> Chunk {
        let (p, d) = (&c.p, &c.d);
        // s = ((p_b - p_a) + (d_b - d_a) + ((p_b - p_c) + (d_b - d_c))) * 0.5
        let mut s = [k.zero; 3];
        for j in 0..3 {
            let ba = _mm512_add_ps(p[0][j], _mm512_sub_ps(d[1][j], d[0][j]));
            let bc = _mm512_add_ps(p[1][j], _mm512_sub_ps(d[1][j], d[2][j]));
            s[j] = _mm512_mul_ps(_mm512_add_ps(ba, bc), k.half);
        }
        let length = _mm512_sqrt_ps(_mm512_add_ps(
            _mm512_add_ps(_mm512_mul_ps(s[0], s[0]), _mm512_mul_ps(s[1], s[1])),
            _mm512_mul_ps(s[2], s[2]),
        ));
        let inv_length = _mm512_div_ps(k.one, length);
        for j in 0..3 {
            c.e[j] = _mm512_mul_ps(s[j], inv_length);
        }
        let violation = _mm512_sub_ps(length, c.rest);
        let alpha = _mm512_mul_ps(c.compliance, k.inv_h2);
        let w = &c.w;
        let denominator = _mm512_add_ps(
            _mm512_add_ps(w[1], _mm512_mul_ps(k.quarter, _mm512_add_ps(w[0], w[2]))),
            alpha,
        );
        // project_bend skips a lane where `length <= eps` or
        // `denominator <= 0` (false for NaN): "not less or equal"
        c.ok = _mm512_cmp_ps_mask::<_CMP_NLE_UQ>(length, k.epsilon)
            & _mm512_cmp_ps_mask::<_CMP_NLE_UQ>(denominator, k.zero);
        let dl = _mm512_div_ps(
            _mm512_sub_ps(xor(violation, k.sign), _mm512_mul_ps(alpha, c.lam)),
            denominator,
        );
        c.dlambda = _mm512_maskz_mov_ps(c.ok, dl);
        c
    }

    /// Writes the chunk's multipliers and corrected displacements.
    #[inline(always)]
    unsafe fn store(c: Chunk, k: usize, disp: *mut f32, lam: *mut f32, consts: &Constants) {
        _mm512_storeu_ps(lam.add(k), _mm512_add_ps(c.lam, c.dlambda));
        let mut outer = c.e;
        for o in outer.iter_mut() {
            *o = _mm512_mul_ps(*o, consts.minus_half);
        }
        for m in 0..3 {
            let g = if m == 1 { c.e } else { outer };
            let step = _mm512_mul_ps(c.w[m], c.dlambda);
            let mut out = [consts.zero; 3];
            for j in 0..3 {
                let moved = _mm512_add_ps(c.d[m][j], _mm512_mul_ps(g[j], step));
                out[j] = _mm512_mask_blend_ps(c.ok, c.d[m][j], moved);
            }
            scatter4(disp, &c.node[m], out);
        }
    }

    /// [`super::avx2::project_packed`], 16 at a time: returns where it
    /// stopped (the last `len % 16`, none in a packed colour, would be left
    /// to the narrower path).
    ///
    /// # Safety
    /// The CPU must have AVX-512F, and `lanes` must have been packed for
    /// these node arrays (every node below `lanes.nodes`); a sweep that is
    /// not the first must follow a first sweep of the same substep.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn project_packed(
        lanes: &mut BendLanes,
        range: std::ops::Range<usize>,
        position: &[[f32; 4]],
        displacement: &mut [[f32; 4]],
        h: f32,
        lambda: &mut [f32],
        first: bool,
    ) -> usize {
        assert!(lanes.nodes == displacement.len() && lanes.nodes == position.len());
        assert!(range.end <= lanes.rest.len() && lambda.len() == lanes.rest.len());
        let whole = range.start + (range.end - range.start) / L * L;
        let constants = Constants {
            inv_h2: _mm512_set1_ps(1.0 / (h * h)),
            half: _mm512_set1_ps(0.5),
            quarter: _mm512_set1_ps(0.25),
            minus_half: _mm512_set1_ps(-0.5),
            epsilon: _mm512_set1_ps(SAGITTA_EPSILON),
            zero: _mm512_setzero_ps(),
            sign: _mm512_set1_ps(-0.0),
            one: _mm512_set1_ps(1.0),
        };
        let disp = displacement.as_mut_ptr() as *mut f32;
        let pos = position.as_ptr() as *const f32;
        let lam = lambda.as_mut_ptr();
        let [ba, bc] = &mut lanes.position_differences;
        let differences = [
            [ba[0].as_mut_ptr(), ba[1].as_mut_ptr(), ba[2].as_mut_ptr()],
            [bc[0].as_mut_ptr(), bc[1].as_mut_ptr(), bc[2].as_mut_ptr()],
        ];
        let lanes = &*lanes;
        let mut k = range.start;
        if first {
            while k < whole {
                let chunk = load::<true>(lanes, k, disp, pos, &differences, lam);
                store(solve(chunk, &constants), k, disp, lam, &constants);
                k += L;
            }
        } else {
            while k < whole {
                let chunk = load::<false>(lanes, k, disp, pos, &differences, lam);
                store(solve(chunk, &constants), k, disp, lam, &constants);
                k += L;
            }
        }
        whole
    }
}
