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
//! other, a block Gauss-Seidel across the families.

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
