//! The direct solve of a strand chain (src/cpu/stretch.rs) against answers
//! worked out by hand: a straight chain is linear in its displacements, so
//! one solve satisfies every rigid segment exactly; a compliant segment
//! keeps the XPBD share `alpha~ / (w + alpha~)` of its violation; momentum
//! is kept.

use braidworm::cpu::stretch::{solve_chain, ChainScratch};
use braidworm::model::DistanceConstraint;

/// A chain of `n` nodes on the x axis at `x`, segments of rest length `rest`.
fn chain(x: &[f32], rest: f32, compliance: f32) -> (Vec<[f32; 3]>, Vec<DistanceConstraint>) {
    let position = x.iter().map(|&x| [x, 0.0, 0.0]).collect();
    let segments = (0..x.len() as u32 - 1)
        .map(|i| DistanceConstraint {
            a: i,
            b: i + 1,
            rest_length: rest,
            compliance,
        })
        .collect();
    (position, segments)
}

fn lengths(position: &[[f32; 3]], displacement: &[[f32; 3]]) -> Vec<f32> {
    (0..position.len() - 1)
        .map(|i| {
            let a = position[i][0] + displacement[i][0];
            let b = position[i + 1][0] + displacement[i + 1][0];
            (b - a).abs()
        })
        .collect()
}

#[test]
fn a_straight_rigid_chain_is_satisfied_in_one_solve() {
    // uneven strains along a 200-segment chain, unequal masses: Gauss-Seidel
    // would need thousands of sweeps for the smooth part of this error
    let n = 201;
    let x: Vec<f32> = (0..n)
        .map(|i| {
            let s = i as f32 / (n - 1) as f32;
            i as f32 * 0.01 * (1.0 + 0.02 * (3.0 * s).sin())
        })
        .collect();
    let (position, segments) = chain(&x, 0.01, 0.0);
    let inv_mass: Vec<f32> = (0..n).map(|i| 50.0 + 30.0 * (i % 3) as f32).collect();
    let mut displacement = vec![[0.0f32; 3]; n];
    solve_chain(
        &segments,
        0,
        &position,
        &mut displacement,
        &inv_mass,
        1e-4,
        &mut ChainScratch::default(),
    );
    for (i, l) in lengths(&position, &displacement).iter().enumerate() {
        // (f32 spacing near x = 2 m is 2.4e-7 m; the strains were up to 2e-4 m)
        assert!((l - 0.01).abs() < 1e-6, "segment {i}: length {l}");
    }
    // momentum: sum m dx = 0
    let momentum: f64 = displacement
        .iter()
        .zip(&inv_mass)
        .map(|(d, w)| d[0] as f64 / *w as f64)
        .sum();
    assert!(momentum.abs() < 1e-8, "momentum {momentum}");
}

#[test]
fn a_compliant_segment_keeps_the_xpbd_share_of_its_violation() {
    // one segment, node 0 fixed: dlambda = -C / (w + alpha~), so the length
    // error left is C alpha~ / (w + alpha~)
    let (h, w, compliance) = (1e-3f32, 10.0f32, 2e-5f32);
    let (position, segments) = chain(&[0.0, 1.1], 1.0, compliance);
    let mut displacement = vec![[0.0f32; 3]; 2];
    solve_chain(
        &segments,
        0,
        &position,
        &mut displacement,
        &[0.0, w],
        h,
        &mut ChainScratch::default(),
    );
    let alpha = compliance / (h * h);
    let expected = 0.1 * alpha / (w + alpha);
    let left = lengths(&position, &displacement)[0] - 1.0;
    assert!(
        (left - expected).abs() < 1e-6,
        "left {left}, expected {expected}"
    );
}

#[test]
fn a_bent_chain_is_solved_to_first_order_and_a_fixed_end_stays() {
    // a zig-zag chain with node 0 fixed, every segment stretched by 1 %:
    // one Newton step leaves a second-order error only
    let n = 40;
    let position: Vec<[f32; 3]> = (0..n)
        .map(|i| [i as f32 * 0.0101, if i % 2 == 0 { 0.0 } else { 0.004 }, 0.0])
        .collect();
    let segments: Vec<DistanceConstraint> = (0..n as u32 - 1)
        .map(|i| {
            let (a, b) = (position[i as usize], position[i as usize + 1]);
            let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            DistanceConstraint {
                a: i,
                b: i + 1,
                rest_length: l / 1.01,
                compliance: 0.0,
            }
        })
        .collect();
    let mut inv_mass = vec![100.0f32; n];
    inv_mass[0] = 0.0;
    let mut displacement = vec![[0.0f32; 3]; n];
    solve_chain(
        &segments,
        0,
        &position,
        &mut displacement,
        &inv_mass,
        1e-4,
        &mut ChainScratch::default(),
    );
    assert_eq!(displacement[0], [0.0; 3]);
    for c in &segments {
        let (a, b) = (c.a as usize, c.b as usize);
        let d: Vec<f32> = (0..3)
            .map(|k| (position[b][k] + displacement[b][k]) - (position[a][k] + displacement[a][k]))
            .collect();
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let strain = (l / c.rest_length - 1.0).abs();
        assert!(
            strain < 1e-3,
            "segment {}: strain {strain} after one solve (was 1e-2)",
            c.a
        );
    }
}
