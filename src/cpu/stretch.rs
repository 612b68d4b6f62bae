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
//! other, a block Gauss-Seidel across the families. On x86-64, 16 (AVX-512F)
//! or 8 (AVX2) chains of equal length are solved in the lanes of vectors,
//! from a packing of the robot's chains held for the frame and on a padded
//! copy of the displacements, with the scalar arithmetic's bits
//! (docs/performance.md).

use super::lanes::{pad, unpad, Width};
use super::RobotView;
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
    /// [`solve_chains`]'s packing and padded displacements.
    group: ChainGroup,
    padded: Vec<[f32; 4]>,
    /// The 16-wide solve's.
    wide: WideScratch,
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
    if std::is_x86_feature_detected!("avx2") {
        let mut group = std::mem::take(&mut scratch.group);
        if group.pack(chains, base, inv_mass) {
            let mut padded = std::mem::take(&mut scratch.padded);
            pad(displacement, &mut padded);
            // SAFETY: the CPU has AVX2 and `pack` checked every node
            // against the robot's node count
            unsafe { avx2::solve_group(&group, position, &mut padded, h, scratch) };
            unpad(&padded, displacement);
            scratch.padded = padded;
            scratch.group = group;
            return;
        }
        scratch.group = group;
    }
    solve_lockstep(chains, base, position, displacement, inv_mass, h, scratch);
}

/// [`solve_chains`]'s scalar lockstep, on displacements of `W >= 3`
/// components (x, y, z first; a padded array's fourth left alone).
fn solve_lockstep<const W: usize>(
    chains: &[&[DistanceConstraint]],
    base: u32,
    position: &[[f32; 3]],
    displacement: &mut [[f32; W]],
    inv_mass: &[f32],
    h: f32,
    scratch: &mut ChainScratch,
) {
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
    let p = |i: usize| Vec3::from_array(position[i]);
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
            let d = |i: usize| Vec3::from_slice(&displacement[i][..3]);
            // relative(): (p_a - p_b) + (d_a - d_b)
            let delta = (p(a) - p(b)) + (d(a) - d(b));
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
            let da = Vec3::from_slice(&displacement[a][..3]) + n * (inv_mass[a] * dlambda);
            let db = Vec3::from_slice(&displacement[b][..3]) - n * (inv_mass[b] * dlambda);
            da.write_to_slice(&mut displacement[a][..3]);
            db.write_to_slice(&mut displacement[b][..3]);
        }
    }
}

/// `N` chains of one colour packed for the vector solve (8 for AVX2, 16
/// for AVX-512): of equal length, continuous (segment `i`'s node a is
/// segment `i - 1`'s node b), every node inside the robot; per segment and
/// lane its node b, rest length, compliance and node b's inverse mass, so
/// each step of the solve loads them as vectors.
#[derive(Debug, Clone)]
pub struct ChainGroup<const N: usize = CHAIN_LANES> {
    /// The chains' first node a (robot-local) and its inverse mass.
    first_a: [u32; N],
    first_wa: [f32; N],
    /// Node b (robot-local) of segment `i` in lane `l`.
    b: Vec<[u32; N]>,
    rest: Vec<[f32; N]>,
    compliance: Vec<[f32; N]>,
    wb: Vec<[f32; N]>,
    /// The robot's node count the nodes were checked against.
    nodes: usize,
}

impl<const N: usize> Default for ChainGroup<N> {
    fn default() -> Self {
        ChainGroup {
            first_a: [0; N],
            first_wa: [0.0; N],
            b: Vec::new(),
            rest: Vec::new(),
            compliance: Vec::new(),
            wb: Vec::new(),
            nodes: 0,
        }
    }
}

impl<const N: usize> ChainGroup<N> {
    /// Packs `chains` (robot-local nodes `x - base`); returns false (the
    /// scalar lockstep solves them) unless there are `N` chains of one
    /// length, each continuous, every node below `inv_mass.len()`.
    pub fn pack(&mut self, chains: &[&[DistanceConstraint]], base: u32, inv_mass: &[f32]) -> bool {
        let n = inv_mass.len();
        if chains.len() != N
            || chains[0].is_empty()
            || chains.iter().any(|c| c.len() != chains[0].len())
            || n >= u32::MAX as usize / 4
        {
            return false;
        }
        let len = chains[0].len();
        let local = |x: u32| {
            let i = x.wrapping_sub(base);
            ((i as usize) < n).then_some(i)
        };
        self.b.clear();
        self.rest.clear();
        self.compliance.clear();
        self.wb.clear();
        for l in 0..N {
            let Some(a) = local(chains[l][0].a) else {
                return false;
            };
            self.first_a[l] = a;
            self.first_wa[l] = inv_mass[a as usize];
        }
        for i in 0..len {
            let (mut b, mut rest, mut compliance, mut wb) =
                ([0u32; N], [0f32; N], [0f32; N], [0f32; N]);
            for l in 0..N {
                let c = &chains[l][i];
                if i > 0 && c.a != chains[l][i - 1].b {
                    return false;
                }
                let Some(x) = local(c.b) else {
                    return false;
                };
                b[l] = x;
                rest[l] = c.rest_length;
                compliance[l] = c.compliance;
                wb[l] = inv_mass[x as usize];
            }
            self.b.push(b);
            self.rest.push(rest);
            self.compliance.push(compliance);
            self.wb.push(wb);
        }
        self.nodes = n;
        true
    }
}

/// Chains solved side by side by the AVX-512 solve.
pub const WIDE_CHAIN_LANES: usize = 16;

/// The AVX-512 solve's values per segment and lane (its own
/// [`ChainScratch`] arrays, 16 lanes wide).
#[derive(Debug, Default)]
struct WideScratch {
    c_prime: Vec<[f32; WIDE_CHAIN_LANES]>,
    d_prime: Vec<[f32; WIDE_CHAIN_LANES]>,
    normal: Vec<[[f32; WIDE_CHAIN_LANES]; 3]>,
    a: Vec<[[f32; WIDE_CHAIN_LANES]; 4]>,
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
    use super::{ChainGroup, ChainScratch, CHAIN_LANES as L};
    use crate::cpu::lanes::avx2::{gather, gather4, scatter4};
    use std::arch::x86_64::*;

    /// The float offsets `k i` of nodes `i`.
    #[inline(always)]
    fn offsets<const K: usize>(i: &[u32; L]) -> [usize; L] {
        let mut o = [0; L];
        for l in 0..L {
            o[l] = K * i[l] as usize;
        }
        o
    }

    /// Solves the 8 chains of `group` on the padded displacements.
    ///
    /// # Safety
    /// The CPU must have AVX2; `group` must have been packed for a robot
    /// of `padded.len()` nodes.
    #[target_feature(enable = "avx2")]
    pub unsafe fn solve_group(
        group: &ChainGroup,
        position: &[[f32; 3]],
        padded: &mut [[f32; 4]],
        h: f32,
        scratch: &mut ChainScratch,
    ) {
        let n = padded.len();
        assert!(position.len() == n && group.nodes == n);
        let len = group.b.len();
        if scratch.c_prime.len() < len {
            scratch.c_prime.resize(len, [0.0; L]);
            scratch.d_prime.resize(len, [0.0; L]);
        }
        if scratch.normal_lanes.len() < len {
            scratch.normal_lanes.resize(len, [[0.0; L]; 3]);
            scratch.a_lanes.resize(len, [[0.0; L]; 4]);
        }
        let pos = position.as_ptr() as *const f32;
        let disp = padded.as_mut_ptr() as *mut f32;
        let zero = _mm256_setzero_ps();
        let sign = _mm256_set1_ps(-0.0);
        let one = _mm256_set1_ps(1.0);
        let tiny = _mm256_set1_ps(1e-12);
        let inv_h2 = _mm256_set1_ps(1.0 / (h * h));
        // forward sweep, node a carried over from the previous segment's b
        let mut pa = gather(pos, &offsets::<3>(&group.first_a));
        let mut da = gather4(disp, &offsets::<4>(&group.first_a));
        let mut wa = _mm256_loadu_ps(group.first_wa.as_ptr());
        let mut previous_normal = [zero; 3];
        let mut previous_c = zero;
        let mut previous_d = zero;
        for i in 0..len {
            let b = group.b.get_unchecked(i);
            let pb = gather(pos, &offsets::<3>(b));
            let db = gather4(disp, &offsets::<4>(b));
            let wb = _mm256_loadu_ps(group.wb.get_unchecked(i).as_ptr());
            let rest = _mm256_loadu_ps(group.rest.get_unchecked(i).as_ptr());
            let compliance = _mm256_loadu_ps(group.compliance.get_unchecked(i).as_ptr());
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
        }
        // back substitution from the chains' ends; `carry` is node b's
        // displacement with its correction as a of the next segment
        // (after the sweep `da` and `wa` hold the chains' last node b)
        let mut carry = da;
        let mut wb = wa;
        let mut next = zero;
        for i in (0..len).rev() {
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
            scatter4(disp, &offsets::<4>(group.b.get_unchecked(i)), new_b);
            carry = new_a;
            wb = wa;
        }
        scatter4(disp, &offsets::<4>(&group.first_a), carry);
    }
}

/// The chain solve on 16 chains at once (AVX-512): [`avx2`]'s kernel in
/// 16-wide vectors, lane by lane the same arithmetic, with mask registers
/// for the degenerate and fixed segments.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{ChainGroup, WideScratch, WIDE_CHAIN_LANES as L};
    use crate::cpu::lanes::avx512::{gather3, gather4, scatter4, xor};
    use std::arch::x86_64::*;

    /// The float offsets `k i` of nodes `i`.
    #[inline(always)]
    fn offsets<const K: usize>(i: &[u32; L]) -> [usize; L] {
        let mut o = [0; L];
        for l in 0..L {
            o[l] = K * i[l] as usize;
        }
        o
    }

    /// Solves the 16 chains of `group` on the padded displacements.
    ///
    /// # Safety
    /// The CPU must have AVX-512F; `group` must have been packed for a
    /// robot of `padded.len()` nodes.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn solve_group(
        group: &ChainGroup<L>,
        position: &[[f32; 3]],
        padded: &mut [[f32; 4]],
        h: f32,
        scratch: &mut WideScratch,
    ) {
        let n = padded.len();
        assert!(position.len() == n && group.nodes == n);
        let len = group.b.len();
        if scratch.c_prime.len() < len {
            scratch.c_prime.resize(len, [0.0; L]);
            scratch.d_prime.resize(len, [0.0; L]);
            scratch.normal.resize(len, [[0.0; L]; 3]);
            scratch.a.resize(len, [[0.0; L]; 4]);
        }
        let pos = position.as_ptr() as *const f32;
        let disp = padded.as_mut_ptr() as *mut f32;
        let zero = _mm512_setzero_ps();
        let sign = _mm512_set1_ps(-0.0);
        let one = _mm512_set1_ps(1.0);
        let tiny = _mm512_set1_ps(1e-12);
        let inv_h2 = _mm512_set1_ps(1.0 / (h * h));
        // forward sweep, node a carried over from the previous segment's b
        let mut pa = gather3(pos, &offsets::<3>(&group.first_a));
        let mut da = gather4(disp, &offsets::<4>(&group.first_a));
        let mut wa = _mm512_loadu_ps(group.first_wa.as_ptr());
        let mut previous_normal = [zero; 3];
        let mut previous_c = zero;
        let mut previous_d = zero;
        for i in 0..len {
            let b = group.b.get_unchecked(i);
            let pb = gather3(pos, &offsets::<3>(b));
            let db = gather4(disp, &offsets::<4>(b));
            let wb = _mm512_loadu_ps(group.wb.get_unchecked(i).as_ptr());
            let rest = _mm512_loadu_ps(group.rest.get_unchecked(i).as_ptr());
            let compliance = _mm512_loadu_ps(group.compliance.get_unchecked(i).as_ptr());
            // delta = (p_a - p_b) + (d_a - d_b)
            let mut delta = [zero; 3];
            for j in 0..3 {
                delta[j] = _mm512_add_ps(_mm512_sub_ps(pa[j], pb[j]), _mm512_sub_ps(da[j], db[j]));
            }
            let length = _mm512_sqrt_ps(_mm512_add_ps(
                _mm512_add_ps(
                    _mm512_mul_ps(delta[0], delta[0]),
                    _mm512_mul_ps(delta[1], delta[1]),
                ),
                _mm512_mul_ps(delta[2], delta[2]),
            ));
            // length > 1e-12 (false for NaN): a direction, else none
            let has = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(length, tiny);
            let inv_length = _mm512_div_ps(one, length);
            let mut normal = [zero; 3];
            for j in 0..3 {
                normal[j] = _mm512_maskz_mov_ps(has, _mm512_mul_ps(delta[j], inv_length));
            }
            let violation = _mm512_maskz_mov_ps(has, _mm512_sub_ps(length, rest));
            let diagonal = _mm512_add_ps(_mm512_add_ps(wa, wb), _mm512_mul_ps(compliance, inv_h2));
            let (pivot, rhs) = if i > 0 {
                // coupling = -w_a (n_{i-1} . n_i)
                let dot = _mm512_add_ps(
                    _mm512_add_ps(
                        _mm512_mul_ps(previous_normal[0], normal[0]),
                        _mm512_mul_ps(previous_normal[1], normal[1]),
                    ),
                    _mm512_mul_ps(previous_normal[2], normal[2]),
                );
                let coupling = _mm512_mul_ps(xor(wa, sign), dot);
                previous_c = _mm512_mul_ps(previous_c, coupling);
                _mm512_storeu_ps(
                    scratch.c_prime.get_unchecked_mut(i - 1).as_mut_ptr(),
                    previous_c,
                );
                (
                    _mm512_sub_ps(diagonal, _mm512_mul_ps(coupling, previous_c)),
                    _mm512_sub_ps(xor(violation, sign), _mm512_mul_ps(coupling, previous_d)),
                )
            } else {
                (diagonal, xor(violation, sign))
            };
            // pivot <= 0 (false for NaN): every node fixed, nothing moves
            let solvable = !_mm512_cmp_ps_mask::<_CMP_LE_OQ>(pivot, zero);
            let inv_pivot = _mm512_div_ps(one, pivot);
            let c = _mm512_maskz_mov_ps(solvable, inv_pivot);
            let d = _mm512_maskz_mov_ps(solvable, _mm512_mul_ps(rhs, inv_pivot));
            _mm512_storeu_ps(scratch.c_prime.get_unchecked_mut(i).as_mut_ptr(), c);
            _mm512_storeu_ps(scratch.d_prime.get_unchecked_mut(i).as_mut_ptr(), d);
            let slot = scratch.normal.get_unchecked_mut(i);
            for j in 0..3 {
                _mm512_storeu_ps(slot[j].as_mut_ptr(), normal[j]);
            }
            let a_slot = scratch.a.get_unchecked_mut(i);
            for j in 0..3 {
                _mm512_storeu_ps(a_slot[j].as_mut_ptr(), da[j]);
            }
            _mm512_storeu_ps(a_slot[3].as_mut_ptr(), wa);
            previous_normal = normal;
            previous_c = c;
            previous_d = d;
            pa = pb;
            da = db;
            wa = wb;
        }
        // back substitution from the chains' ends (see avx2::solve_group)
        let mut carry = da;
        let mut wb = wa;
        let mut next = zero;
        for i in (0..len).rev() {
            let a_slot = scratch.a.get_unchecked(i);
            let wa = _mm512_loadu_ps(a_slot[3].as_ptr());
            let c = _mm512_loadu_ps(scratch.c_prime.get_unchecked(i).as_ptr());
            let d = _mm512_loadu_ps(scratch.d_prime.get_unchecked(i).as_ptr());
            let dlambda = if i + 1 < len {
                _mm512_sub_ps(d, _mm512_mul_ps(c, next))
            } else {
                d
            };
            next = dlambda;
            let slot = scratch.normal.get_unchecked(i);
            let mut da = [zero; 3];
            for j in 0..3 {
                da[j] = _mm512_loadu_ps(a_slot[j].as_ptr());
            }
            let step_a = _mm512_mul_ps(wa, dlambda);
            let step_b = _mm512_mul_ps(wb, dlambda);
            let mut new_a = [zero; 3];
            let mut new_b = [zero; 3];
            for j in 0..3 {
                let nj = _mm512_loadu_ps(slot[j].as_ptr());
                new_a[j] = _mm512_add_ps(da[j], _mm512_mul_ps(nj, step_a));
                new_b[j] = _mm512_sub_ps(carry[j], _mm512_mul_ps(nj, step_b));
            }
            scatter4(disp, &offsets::<4>(group.b.get_unchecked(i)), new_b);
            carry = new_a;
            wb = wa;
        }
        scatter4(disp, &offsets::<4>(&group.first_a), carry);
    }
}

thread_local! {
    /// The stretch stage's scratch, one per worker thread (no allocation
    /// per substep).
    static SCRATCH: RefCell<ChainScratch> = RefCell::new(ChainScratch::default());
    /// The robot's chains as the stage solves them (one per worker thread).
    static PACKING: RefCell<ChainPacking> = RefCell::new(ChainPacking::default());
}

/// How the stage solves a block of chains of one colour.
#[derive(Debug)]
enum Block {
    /// 16 chains packed for the AVX-512 solve.
    Wide(Box<ChainGroup<WIDE_CHAIN_LANES>>),
    /// 8 chains packed for the AVX2 solve.
    Vector(ChainGroup),
    /// By the scalar lockstep: a range of [`Model::chains`].
    Scalar(std::ops::Range<usize>),
}

/// What a packing was made from: the addresses and lengths of the
/// model's segments and chains, the robot's chain colours and inverse
/// masses, and its first node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct PackingKey([usize; 10]);

impl PackingKey {
    fn of(model: &Model, robot: &RobotInfo, inv_mass: &[f32], width: Width) -> Self {
        PackingKey([
            width as usize,
            model.stretch.as_ptr() as usize,
            model.stretch.len(),
            model.chains.as_ptr() as usize,
            model.chains.len(),
            robot.chain_colours.as_ptr() as usize,
            robot.chain_colours.len(),
            inv_mass.as_ptr() as usize,
            inv_mass.len(),
            robot.robot_node_start as usize,
        ])
    }
}

/// One robot's chain blocks, colour by colour, in the order the stage
/// solves them.
#[derive(Debug, Default)]
struct ChainPacking {
    blocks: Vec<Block>,
    /// The padded copy of the displacements the vector solve works on.
    padded: Vec<[f32; 4]>,
    /// The packing a [`FrameChains`] holds for the current frame.
    held: Option<PackingKey>,
    key: Option<PackingKey>,
}

impl ChainPacking {
    /// Packs the robot's chains for vectors of at most `width` (as wide as
    /// the CPU has), unless the packing held for the frame is that.
    fn pack<'m>(&mut self, model: &'m Model, robot: &RobotInfo, inv_mass: &[f32], width: Width) {
        let width = width.at_most_widest();
        let key = PackingKey::of(model, robot, inv_mass, width);
        if self.key == Some(key) && self.held == Some(key) {
            return;
        }
        self.held = None;
        self.key = Some(key);
        // reuse the groups' allocations
        let (mut spare, mut spare_wide) = (Vec::new(), Vec::new());
        for block in self.blocks.drain(..) {
            match block {
                Block::Wide(g) => spare_wide.push(g),
                Block::Vector(g) => spare.push(g),
                Block::Scalar(_) => {}
            }
        }
        let mut block: [&'m [DistanceConstraint]; WIDE_CHAIN_LANES] = [&[]; WIDE_CHAIN_LANES];
        let base = robot.robot_node_start;
        for colour in &robot.chain_colours {
            let (start, end) = (colour.start as usize, colour.end as usize);
            let mut first = start;
            while first < end {
                let wide_end = first + WIDE_CHAIN_LANES;
                let chains_of = |block: &mut [&'m [DistanceConstraint]],
                                 range: std::ops::Range<usize>| {
                    for (slot, chain) in block.iter_mut().zip(&model.chains[range]) {
                        *slot = &model.stretch[chain.start as usize..chain.end as usize];
                    }
                };
                if width == Width::Avx512 && wide_end <= end {
                    chains_of(&mut block, first..wide_end);
                    let mut group = spare_wide.pop().unwrap_or_default();
                    if group.pack(&block, base, inv_mass) {
                        self.blocks.push(Block::Wide(group));
                        first = wide_end;
                        continue;
                    }
                }
                let last = (first + CHAIN_LANES).min(end);
                chains_of(&mut block, first..last);
                let mut group = spare.pop().unwrap_or_default();
                if width >= Width::Avx2 && group.pack(&block[..last - first], base, inv_mass) {
                    self.blocks.push(Block::Vector(group));
                } else {
                    self.blocks.push(Block::Scalar(first..last));
                }
                first = last;
            }
        }
    }
}

/// Holds one robot's packed chains for the substeps of a frame
/// ([`crate::cpu::step_robot_frame`]): while it lives, the stretch stage
/// on this thread reuses the packing instead of repacking every substep.
/// The model is borrowed for the guard's life, so it cannot change under
/// it; outside a frame (a stage called on its own) the stage packs afresh.
pub struct FrameChains<'a> {
    _model: std::marker::PhantomData<&'a Model>,
}

impl<'a> FrameChains<'a> {
    /// Packs `robot`'s chains for this thread's next substeps.
    pub fn hold(model: &'a Model, robot: &RobotInfo) -> Self {
        let inv_mass = &model.inv_mass[robot.nodes()];
        PACKING.with_borrow_mut(|packing| {
            packing.held = None;
            packing.pack(model, robot, inv_mass, Width::widest());
            packing.held = packing.key;
        });
        FrameChains {
            _model: std::marker::PhantomData,
        }
    }
}

impl Drop for FrameChains<'_> {
    fn drop(&mut self) {
        PACKING.with_borrow_mut(|packing| packing.held = None);
    }
}

/// Solves every strand chain of one robot, chain colour by chain colour,
/// [`CHAIN_LANES`] chains of a colour at a time: 8 chains of equal length
/// in the lanes of AVX2 vectors on a padded copy of the displacements
/// (where the CPU has AVX2), other blocks by the scalar lockstep; the
/// same bits either way.
pub fn stretch(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    stretch_with(model, robot, view, inv_mass, h, Width::widest());
}

/// [`stretch`], the blocks solved in vectors of at most `width` (as wide
/// as the CPU has), or every chain by the scalar lockstep
/// ([`Width::Scalar`]); the same bits at every width.
pub fn stretch_with(
    model: &Model,
    robot: &RobotInfo,
    view: &mut RobotView,
    inv_mass: &[f32],
    h: f32,
    width: Width,
) {
    PACKING.with_borrow_mut(|packing| {
        packing.pack(model, robot, inv_mass, width);
        SCRATCH.with_borrow_mut(|scratch| {
            let base = robot.robot_node_start;
            let mut chains: [&[DistanceConstraint]; CHAIN_LANES] = [&[]; CHAIN_LANES];
            let mut block_of = |range: &std::ops::Range<usize>| {
                for (slot, chain) in chains.iter_mut().zip(&model.chains[range.clone()]) {
                    *slot = &model.stretch[chain.start as usize..chain.end as usize];
                }
                chains
            };
            let any_vector = packing
                .blocks
                .iter()
                .any(|b| !matches!(b, Block::Scalar(_)));
            if !any_vector {
                for block in &packing.blocks {
                    if let Block::Scalar(range) = block {
                        let chains = block_of(range);
                        let chains = &chains[..range.len()];
                        solve_lockstep(
                            chains,
                            base,
                            view.position,
                            view.displacement,
                            inv_mass,
                            h,
                            scratch,
                        );
                    }
                }
                return;
            }
            let padded = &mut packing.padded;
            pad(view.displacement, padded);
            for block in &packing.blocks {
                match block {
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: packed only where the CPU has AVX2, every
                    // node checked against the robot's node count
                    Block::Vector(group) => unsafe {
                        avx2::solve_group(group, view.position, padded, h, scratch)
                    },
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: packed only where the CPU has AVX-512F,
                    // every node checked against the robot's node count
                    Block::Wide(group) => unsafe {
                        avx512::solve_group(group, view.position, padded, h, &mut scratch.wide)
                    },
                    #[cfg(not(target_arch = "x86_64"))]
                    Block::Vector(_) | Block::Wide(_) => {
                        unreachable!("no vector packing off x86-64")
                    }
                    Block::Scalar(range) => {
                        let chains = block_of(range);
                        let chains = &chains[..range.len()];
                        solve_lockstep(chains, base, view.position, padded, inv_mass, h, scratch);
                    }
                }
            }
            unpad(padded, view.displacement);
        });
    });
}
