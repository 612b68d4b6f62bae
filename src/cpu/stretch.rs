//! Strand stretch: a direct solve per strand chain (docs/physics.md,
//! "Strand stretch: a direct solve per chain").
//!
//! The segments of one strand form a chain, segment `i` from node `a_i` to
//! node `b_i = a_{i+1}`, with `C_i = |x_{a_i} - x_{b_i}| - l_i` and
//! gradients `n_i` on `a_i`, `-n_i` on `b_i`. Instead of projecting each
//! segment on its own (Gauss-Seidel, which removes a strain that is smooth
//! along the strand only over hundreds of sweeps), the linearised system of
//! the whole chain is solved exactly, once per substep:
//!
//! `(J W J^T + alpha~) dlambda = -C`, a tridiagonal system with
//! `A_ii = w_{a_i} + w_{b_i} + compliance_i / h^2` and
//! `A_{i,i+1} = -w_{b_i} n_i . n_{i+1}` (the shared node's inverse mass),
//! solved by the Thomas algorithm (the matrix is symmetric, diagonally
//! dominant and positive definite, so no pivoting is needed); then
//! `dx_{a_i} += w n_i dlambda_i`, `dx_{b_i} -= w n_i dlambda_i`. This is the
//! XPBD update of every segment at once (Deul et al. 2018, direct
//! position-based rods), one Newton step per substep. The corrections of
//! every segment sum to zero, so momentum is kept. Chains of one colour
//! share no node and are solved independently (in parallel on the GPU);
//! the colours (the two helix families of a braid) run one after the
//! other, a block Gauss-Seidel across the families. On x86-64 with AVX2, 8
//! chains of equal length are solved in the lanes of 8-wide vectors, with
//! the scalar arithmetic's bits (docs/performance.md).

use super::{relative, RobotView};
use crate::model::{DistanceConstraint, Model, RobotInfo};
use glam::Vec3;
use std::cell::RefCell;

/// Chains solved side by side by [`solve_chains`]: the Thomas sweeps are a
/// serial chain of divisions along each strand, so one strand alone leaves
/// the core waiting on each division; the strands of one colour share no
/// node, so stepping several of them in lockstep overlaps their divisions
/// and computes exactly what solving them one after the other does.
pub const CHAIN_LANES: usize = 8;

/// The forward sweep's values per segment and lane, reused from chain to
/// chain.
#[derive(Debug, Default)]
pub struct ChainScratch {
    normal: Vec<[Vec3; CHAIN_LANES]>,
    c_prime: Vec<[f32; CHAIN_LANES]>,
    d_prime: Vec<[f32; CHAIN_LANES]>,
    /// The vector solve's directions, per segment x, y, z lanes.
    normal_lanes: Vec<[[f32; CHAIN_LANES]; 3]>,
    /// The vector solve's node `a` per segment: its displacement (x, y, z
    /// lanes) and inverse mass as the forward sweep gathered them (the
    /// back substitution's values: nothing writes them in between).
    a_lanes: Vec<[[f32; CHAIN_LANES]; 4]>,
}

/// Solves one strand chain (`segments`, in order along the strand) on the
/// substep displacements; `base` is the robot's first global node.
/// `scratch` is the caller's, reused from chain to chain (no allocation
/// once it has grown to the longest chain).
pub fn solve_chain(
    segments: &[DistanceConstraint],
    base: u32,
    position: &[[f32; 3]],
    displacement: &mut [[f32; 3]],
    inv_mass: &[f32],
    h: f32,
    scratch: &mut ChainScratch,
) {
    solve_chains(
        &[segments],
        base,
        position,
        displacement,
        inv_mass,
        h,
        scratch,
    );
}

/// Solves up to [`CHAIN_LANES`] strand chains that share no node (chains of
/// one colour), stepping along them in lockstep; each chain's arithmetic is
/// that of [`solve_chain`] on it alone, so the result does not depend on
/// which chains are solved together.
pub fn solve_chains(
    chains: &[&[DistanceConstraint]],
    base: u32,
    position: &[[f32; 3]],
    displacement: &mut [[f32; 3]],
    inv_mass: &[f32],
    h: f32,
    scratch: &mut ChainScratch,
) {
    assert!(chains.len() <= CHAIN_LANES, "at most {CHAIN_LANES} chains");
    #[cfg(target_arch = "x86_64")]
    if chains.len() == CHAIN_LANES
        && chains.iter().all(|c| c.len() == chains[0].len())
        && std::is_x86_feature_detected!("avx2")
    {
        // SAFETY: the CPU has AVX2 (checked above)
        let solved = unsafe {
            avx2::solve_chains(chains, base, position, displacement, inv_mass, h, scratch)
        };
        if solved {
            return;
        }
    }
    let longest = chains.iter().map(|c| c.len()).max().unwrap_or(0);
    if scratch.normal.len() < longest {
        scratch.normal.resize(longest, [Vec3::ZERO; CHAIN_LANES]);
        scratch.c_prime.resize(longest, [0.0; CHAIN_LANES]);
        scratch.d_prime.resize(longest, [0.0; CHAIN_LANES]);
    }
    let (normal, c_prime, d_prime) = (
        &mut scratch.normal[..longest],
        &mut scratch.c_prime[..longest],
        &mut scratch.d_prime[..longest],
    );
    let inv_h2 = 1.0 / (h * h);
    // Thomas algorithm: each segment's direction, the forward sweep's
    // modified super-diagonal c' and right-hand side d'.
    for i in 0..longest {
        for (l, segments) in chains.iter().enumerate() {
            let Some(c) = segments.get(i) else {
                continue;
            };
            let a = (c.a - base) as usize;
            let b = (c.b - base) as usize;
            let delta = relative(position, displacement, a, b);
            let length = delta.length();
            // A degenerate (zero-length) segment gets no direction: its row
            // decouples (its own diagonal, zero right-hand side).
            let (n, violation) = if length > 1e-12 {
                (delta * (1.0 / length), length - c.rest_length)
            } else {
                (Vec3::ZERO, 0.0)
            };
            normal[i][l] = n;
            let diagonal = inv_mass[a] + inv_mass[b] + c.compliance * inv_h2;
            let (pivot, rhs) = if i > 0 {
                // coupling to the previous segment through node a (= its b):
                // A_{i,i-1} = A_{i-1,i}, which completes c'_{i-1} = A_{i-1,i} / pivot_{i-1}
                // (stored as 1 / pivot_{i-1} until this segment's direction is known)
                let coupling = -inv_mass[a] * normal[i - 1][l].dot(n);
                c_prime[i - 1][l] *= coupling;
                (
                    diagonal - coupling * c_prime[i - 1][l],
                    -violation - coupling * d_prime[i - 1][l],
                )
            } else {
                (diagonal, -violation)
            };
            if pivot <= 0.0 {
                // every node of the segment fixed: nothing moves
                c_prime[i][l] = 0.0;
                d_prime[i][l] = 0.0;
                continue;
            }
            let inv_pivot = 1.0 / pivot;
            c_prime[i][l] = inv_pivot;
            d_prime[i][l] = rhs * inv_pivot;
        }
    }
    // Back substitution and the corrections, from each chain's end.
    let mut next = [0.0f32; CHAIN_LANES];
    for i in (0..longest).rev() {
        for (l, segments) in chains.iter().enumerate() {
            let Some(c) = segments.get(i) else {
                continue;
            };
            let dlambda = if i + 1 < segments.len() {
                d_prime[i][l] - c_prime[i][l] * next[l]
            } else {
                d_prime[i][l]
            };
            next[l] = dlambda;
            let a = (c.a - base) as usize;
            let b = (c.b - base) as usize;
            let n = normal[i][l];
            let da = Vec3::from_array(displacement[a]) + n * (inv_mass[a] * dlambda);
            let db = Vec3::from_array(displacement[b]) - n * (inv_mass[b] * dlambda);
            displacement[a] = da.to_array();
            displacement[b] = db.to_array();
        }
    }
}

/// The chain solve on 8 chains of equal length at once, one chain per lane
/// of 8-wide AVX2 vectors: lane by lane the arithmetic of the scalar
/// lockstep in the same order (no fused multiply-add; IEEE division and
/// square root), so the result is bit for bit the same. Along a chain
/// segment `i`'s node `a` is segment `i - 1`'s node `b`, so each step
/// gathers only its node `b` and carries node `a` over in registers; in the
/// back substitution a node's two corrections (as `a` of segment `i + 1`,
/// then as `b` of segment `i`) are applied in registers and it is written
/// once.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{ChainScratch, CHAIN_LANES as L};
    use crate::cpu::lanes::avx2::{gather, lanes_of, scatter};
    use crate::model::DistanceConstraint;
    use std::arch::x86_64::*;

    /// The float offsets `3 i` of nodes `i`.
    #[inline(always)]
    fn offsets(i: &[usize; L]) -> [usize; L] {
        let mut o = [0; L];
        for l in 0..L {
            o[l] = 3 * i[l];
        }
        o
    }

    /// Node `a` (`b`) of segment `i` of every chain, robot-local, or `None`
    /// where one is out of range.
    #[inline(always)]
    unsafe fn nodes(
        chains: &[&[DistanceConstraint]],
        i: usize,
        base: u32,
        n: usize,
        b: bool,
    ) -> Option<[usize; L]> {
        let mut out = [0usize; L];
        let mut inside = true;
        for l in 0..L {
            let c = chains.get_unchecked(l).get_unchecked(i);
            let x = if b { c.b } else { c.a }.wrapping_sub(base) as usize;
            inside &= x < n;
            out[l] = x;
        }
        inside.then_some(out)
    }

    /// Solves 8 chains of equal length; returns false, having written
    /// nothing, where a chain is not continuous (segment `i`'s `a` other
    /// than segment `i - 1`'s `b`) or a node is out of range: the scalar
    /// lockstep then solves them.
    ///
    /// # Safety
    /// The CPU must have AVX2; `chains` must hold 8 chains of one length.
    #[target_feature(enable = "avx2")]
    pub unsafe fn solve_chains(
        chains: &[&[DistanceConstraint]],
        base: u32,
        position: &[[f32; 3]],
        displacement: &mut [[f32; 3]],
        inv_mass: &[f32],
        h: f32,
        scratch: &mut ChainScratch,
    ) -> bool {
        assert!(chains.len() == L && chains.iter().all(|c| c.len() == chains[0].len()));
        let n = displacement.len();
        assert!(position.len() == n && inv_mass.len() == n);
        let len = chains[0].len();
        if len == 0 {
            return true;
        }
        // (the scalar lockstep's AoS directions are not needed here)
        if scratch.c_prime.len() < len {
            scratch.c_prime.resize(len, [0.0; L]);
            scratch.d_prime.resize(len, [0.0; L]);
        }
        if scratch.normal_lanes.len() < len {
            scratch.normal_lanes.resize(len, [[0.0; L]; 3]);
            scratch.a_lanes.resize(len, [[0.0; L]; 4]);
        }
        let pos = position.as_ptr() as *const f32;
        let disp = displacement.as_mut_ptr() as *mut f32;
        let zero = _mm256_setzero_ps();
        let sign = _mm256_set1_ps(-0.0);
        let one = _mm256_set1_ps(1.0);
        let tiny = _mm256_set1_ps(1e-12);
        let inv_h2 = _mm256_set1_ps(1.0 / (h * h));
        // forward sweep, node a carried over from the previous segment's b
        let Some(first_a) = nodes(chains, 0, base, n, false) else {
            return false;
        };
        let mut pa = gather(pos, &offsets(&first_a));
        let mut da = gather(disp, &offsets(&first_a));
        let mut wa = lanes_of(inv_mass, &first_a);
        let mut previous_b = first_a;
        let mut previous_normal = [zero; 3];
        let mut previous_c = zero;
        let mut previous_d = zero;
        for i in 0..len {
            if i > 0 {
                let Some(a) = nodes(chains, i, base, n, false) else {
                    return false;
                };
                if a != previous_b {
                    return false;
                }
            }
            let Some(b) = nodes(chains, i, base, n, true) else {
                return false;
            };
            let pb = gather(pos, &offsets(&b));
            let db = gather(disp, &offsets(&b));
            let wb = lanes_of(inv_mass, &b);
            // (inserted lane by lane: a vector load of 8 scalar stores
            // would wait for them to retire)
            let c = |l: usize| chains.get_unchecked(l).get_unchecked(i);
            let rest = _mm256_setr_ps(
                c(0).rest_length,
                c(1).rest_length,
                c(2).rest_length,
                c(3).rest_length,
                c(4).rest_length,
                c(5).rest_length,
                c(6).rest_length,
                c(7).rest_length,
            );
            let compliance = _mm256_setr_ps(
                c(0).compliance,
                c(1).compliance,
                c(2).compliance,
                c(3).compliance,
                c(4).compliance,
                c(5).compliance,
                c(6).compliance,
                c(7).compliance,
            );
            // delta = (p_a - p_b) + (d_a - d_b)
            let mut delta = [zero; 3];
            for j in 0..3 {
                delta[j] = _mm256_add_ps(_mm256_sub_ps(pa[j], pb[j]), _mm256_sub_ps(da[j], db[j]));
            }
            let length = _mm256_sqrt_ps(_mm256_add_ps(
                _mm256_add_ps(
                    _mm256_mul_ps(delta[0], delta[0]),
                    _mm256_mul_ps(delta[1], delta[1]),
                ),
                _mm256_mul_ps(delta[2], delta[2]),
            ));
            // length > 1e-12 (false for NaN): a direction, else none
            let has = _mm256_cmp_ps::<_CMP_GT_OQ>(length, tiny);
            let inv_length = _mm256_div_ps(one, length);
            let mut normal = [zero; 3];
            for j in 0..3 {
                normal[j] = _mm256_and_ps(_mm256_mul_ps(delta[j], inv_length), has);
            }
            let violation = _mm256_and_ps(_mm256_sub_ps(length, rest), has);
            let diagonal = _mm256_add_ps(_mm256_add_ps(wa, wb), _mm256_mul_ps(compliance, inv_h2));
            let (pivot, rhs) = if i > 0 {
                // coupling = -w_a (n_{i-1} . n_i)
                let dot = _mm256_add_ps(
                    _mm256_add_ps(
                        _mm256_mul_ps(previous_normal[0], normal[0]),
                        _mm256_mul_ps(previous_normal[1], normal[1]),
                    ),
                    _mm256_mul_ps(previous_normal[2], normal[2]),
                );
                let coupling = _mm256_mul_ps(_mm256_xor_ps(wa, sign), dot);
                previous_c = _mm256_mul_ps(previous_c, coupling);
                _mm256_storeu_ps(
                    scratch.c_prime.get_unchecked_mut(i - 1).as_mut_ptr(),
                    previous_c,
                );
                (
                    _mm256_sub_ps(diagonal, _mm256_mul_ps(coupling, previous_c)),
                    _mm256_sub_ps(
                        _mm256_xor_ps(violation, sign),
                        _mm256_mul_ps(coupling, previous_d),
                    ),
                )
            } else {
                (diagonal, _mm256_xor_ps(violation, sign))
            };
            // pivot <= 0 (false for NaN): every node fixed, nothing moves
            let fixed = _mm256_cmp_ps::<_CMP_LE_OQ>(pivot, zero);
            let inv_pivot = _mm256_div_ps(one, pivot);
            let c = _mm256_andnot_ps(fixed, inv_pivot);
            let d = _mm256_andnot_ps(fixed, _mm256_mul_ps(rhs, inv_pivot));
            _mm256_storeu_ps(scratch.c_prime.get_unchecked_mut(i).as_mut_ptr(), c);
            _mm256_storeu_ps(scratch.d_prime.get_unchecked_mut(i).as_mut_ptr(), d);
            let slot = scratch.normal_lanes.get_unchecked_mut(i);
            for j in 0..3 {
                _mm256_storeu_ps(slot[j].as_mut_ptr(), normal[j]);
            }
            let a_slot = scratch.a_lanes.get_unchecked_mut(i);
            for j in 0..3 {
                _mm256_storeu_ps(a_slot[j].as_mut_ptr(), da[j]);
            }
            _mm256_storeu_ps(a_slot[3].as_mut_ptr(), wa);
            previous_normal = normal;
            previous_c = c;
            previous_d = d;
            pa = pb;
            da = db;
            wa = wb;
            previous_b = b;
        }
        // back substitution from the chains' ends; `carry` is node b's
        // displacement with its correction as a of the next segment
        // (after the sweep `da` and `wa` hold the chains' last node b)
        let mut carry = da;
        let mut b_nodes = previous_b;
        let mut wb = wa;
        let mut next = zero;
        for i in (0..len).rev() {
            let a = nodes(chains, i, base, n, false).expect("checked in the forward sweep");
            let a_slot = scratch.a_lanes.get_unchecked(i);
            let wa = _mm256_loadu_ps(a_slot[3].as_ptr());
            let c = _mm256_loadu_ps(scratch.c_prime.get_unchecked(i).as_ptr());
            let d = _mm256_loadu_ps(scratch.d_prime.get_unchecked(i).as_ptr());
            let dlambda = if i + 1 < len {
                _mm256_sub_ps(d, _mm256_mul_ps(c, next))
            } else {
                d
            };
            next = dlambda;
            let slot = scratch.normal_lanes.get_unchecked(i);
            let mut da = [zero; 3];
            for j in 0..3 {
                da[j] = _mm256_loadu_ps(a_slot[j].as_ptr());
            }
            let step_a = _mm256_mul_ps(wa, dlambda);
            let step_b = _mm256_mul_ps(wb, dlambda);
            let mut new_a = [zero; 3];
            let mut new_b = [zero; 3];
            for j in 0..3 {
                let nj = _mm256_loadu_ps(slot[j].as_ptr());
                new_a[j] = _mm256_add_ps(da[j], _mm256_mul_ps(nj, step_a));
                new_b[j] = _mm256_sub_ps(carry[j], _mm256_mul_ps(nj, step_b));
            }
            scatter(disp, &offsets(&b_nodes), new_b);
            carry = new_a;
            b_nodes = a;
            wb = wa;
        }
        scatter(disp, &offsets(&b_nodes), carry);
        true
    }
}

thread_local! {
    /// The stretch stage's scratch, one per worker thread (no allocation
    /// per substep).
    static SCRATCH: RefCell<ChainScratch> = RefCell::new(ChainScratch::default());
}

/// Solves every strand chain of one robot, chain colour by chain colour,
/// [`CHAIN_LANES`] chains of a colour at a time.
pub fn stretch(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    SCRATCH.with_borrow_mut(|scratch| {
        let mut block: [&[DistanceConstraint]; CHAIN_LANES] = [&[]; CHAIN_LANES];
        for colour in &robot.chain_colours {
            let chains = &model.chains[colour.start as usize..colour.end as usize];
            for group in chains.chunks(CHAIN_LANES) {
                for (slot, chain) in block.iter_mut().zip(group) {
                    *slot = &model.stretch[chain.start as usize..chain.end as usize];
                }
                solve_chains(
                    &block[..group.len()],
                    robot.robot_node_start,
                    view.position,
                    view.displacement,
                    inv_mass,
                    h,
                    scratch,
                );
            }
        }
    });
}
