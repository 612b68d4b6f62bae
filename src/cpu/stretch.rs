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

/// The forward sweep's values per segment, reused from chain to chain.
#[derive(Debug, Default)]
pub struct ChainScratch {
    normal: Vec<Vec3>,
    c_prime: Vec<f32>,
    d_prime: Vec<f32>,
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
    let k = segments.len();
    // Thomas algorithm: each segment's direction, the forward sweep's
    // modified super-diagonal c' and right-hand side d'.
    scratch.normal.clear();
    scratch.normal.resize(k, Vec3::ZERO);
    scratch.c_prime.clear();
    scratch.c_prime.resize(k, 0.0);
    scratch.d_prime.clear();
    scratch.d_prime.resize(k, 0.0);
    let (normal, c_prime, d_prime) = (
        &mut scratch.normal,
        &mut scratch.c_prime,
        &mut scratch.d_prime,
    );
    let inv_h2 = 1.0 / (h * h);
    for (i, c) in segments.iter().enumerate() {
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
        normal[i] = n;
        let diagonal = inv_mass[a] + inv_mass[b] + c.compliance * inv_h2;
        let (pivot, rhs) = if i > 0 {
            // coupling to the previous segment through node a (= its b):
            // A_{i,i-1} = A_{i-1,i}, which completes c'_{i-1} = A_{i-1,i} / pivot_{i-1}
            // (stored as 1 / pivot_{i-1} until this segment's direction is known)
            let coupling = -inv_mass[a] * normal[i - 1].dot(n);
            c_prime[i - 1] *= coupling;
            (
                diagonal - coupling * c_prime[i - 1],
                -violation - coupling * d_prime[i - 1],
            )
        } else {
            (diagonal, -violation)
        };
        if pivot <= 0.0 {
            // every node of the segment fixed: nothing moves
            c_prime[i] = 0.0;
            d_prime[i] = 0.0;
            continue;
        }
        let inv_pivot = 1.0 / pivot;
        c_prime[i] = inv_pivot;
        d_prime[i] = rhs * inv_pivot;
    }
    // Back substitution and the corrections, from the chain's end.
    let mut next = 0.0f32;
    for i in (0..k).rev() {
        let dlambda = if i + 1 < k {
            d_prime[i] - c_prime[i] * next
        } else {
            d_prime[i]
        };
        next = dlambda;
        let c = &segments[i];
        let a = (c.a - base) as usize;
        let b = (c.b - base) as usize;
        let n = normal[i];
        let da = Vec3::from_array(displacement[a]) + n * (inv_mass[a] * dlambda);
        let db = Vec3::from_array(displacement[b]) - n * (inv_mass[b] * dlambda);
        displacement[a] = da.to_array();
        displacement[b] = db.to_array();
    }
}

/// Solves every strand chain of one robot, chain colour by chain colour.
pub fn stretch(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let mut scratch = ChainScratch::default();
    for colour in &robot.chain_colours {
        for chain in &model.chains[colour.start as usize..colour.end as usize] {
            solve_chain(
                &model.stretch[chain.start as usize..chain.end as usize],
                robot.robot_node_start,
                view.position,
                view.displacement,
                inv_mass,
                h,
                &mut scratch,
            );
        }
    }
}
