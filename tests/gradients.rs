//! Finite-difference checks of every constraint's gradient (stretch, bend,
//! hoop perimeter, return spring, contact) against central differences of
//! the constraint functions written out here independently in f64, plus
//! contract tests that each projection moves its nodes along `w_i grad_i C`
//! with one common multiplier and removes the violation of a rigid
//! constraint to first order.

mod support;

use braidworm::cpu::bend::{bend_gradient, project_bend};
use braidworm::cpu::contact::ground_penetration;
use braidworm::cpu::distance::{distance_gradient, project_distance};
use braidworm::cpu::hoops::path_gradient;
use braidworm::model::{BendConstraint, DistanceConstraint};
use glam::{DVec3, Vec3};

/// Relative tolerance of an f32 gradient against f64 central differences.
const GRADIENT_TOLERANCE: f64 = 2e-4;
const STEP: f64 = 1e-6;

fn fd_gradient(x: &[DVec3], f: impl Fn(&[DVec3]) -> f64) -> Vec<DVec3> {
    (0..x.len())
        .map(|i| {
            let mut g = DVec3::ZERO;
            for k in 0..3 {
                let mut plus = x.to_vec();
                let mut minus = x.to_vec();
                plus[i][k] += STEP;
                minus[i][k] -= STEP;
                g[k] = (f(&plus) - f(&minus)) / (2.0 * STEP);
            }
            g
        })
        .collect()
}

fn assert_gradients_match(name: &str, analytic: &[Vec3], numeric: &[DVec3]) {
    let scale = numeric
        .iter()
        .map(|g| g.length())
        .fold(0.0, f64::max)
        .max(1e-12);
    for (i, (a, n)) in analytic.iter().zip(numeric).enumerate() {
        let err = (a.as_dvec3() - *n).length() / scale;
        assert!(
            err < GRADIENT_TOLERANCE,
            "{name}: node {i}: analytic {a:?} vs finite difference {n:?} (relative error {err:.2e})"
        );
    }
}

fn f32s(x: &[DVec3]) -> Vec<Vec3> {
    x.iter().map(|p| p.as_vec3()).collect()
}

/// A few non-degenerate configurations.
fn configurations() -> Vec<Vec<DVec3>> {
    vec![
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.013, 0.004, 0.002),
            DVec3::new(0.027, 0.001, -0.003),
        ],
        vec![
            DVec3::new(0.1, -0.02, 0.05),
            DVec3::new(0.11, -0.015, 0.058),
            DVec3::new(0.125, -0.019, 0.061),
        ],
        vec![
            DVec3::new(-0.3, 0.2, 0.1),
            DVec3::new(-0.28, 0.23, 0.12),
            DVec3::new(-0.25, 0.21, 0.1),
        ],
    ]
}

#[test]
fn stretch_and_spring_gradient_matches_finite_differences() {
    for x in configurations() {
        let rest = 0.01;
        let (c, g) = distance_gradient(x[0].as_vec3(), x[1].as_vec3(), rest as f32).unwrap();
        let f = |p: &[DVec3]| (p[0] - p[1]).length() - rest;
        assert!((c as f64 - f(&x)).abs() < 1e-7, "value {c} vs {}", f(&x));
        assert_gradients_match("distance", &g, &fd_gradient(&x[..2], f));
    }
}

#[test]
fn bend_gradient_matches_finite_differences() {
    for x in configurations() {
        let rest = 0.0005;
        let f = |p: &[DVec3]| (p[1] - 0.5 * (p[0] + p[2])).length() - rest;
        let v = f32s(&x);
        let (c, g) = bend_gradient(v[0], v[1], v[2], rest as f32).unwrap();
        assert!((c as f64 - f(&x)).abs() < 1e-7);
        assert_gradients_match("bend", &g, &fd_gradient(&x, f));
    }
}

#[test]
fn hoop_perimeter_gradient_matches_finite_differences() {
    // an irregular closed ring of 7 nodes and an open 2-node cable
    let ring: Vec<DVec3> = (0..7)
        .map(|j| {
            let t = j as f64 / 7.0 * std::f64::consts::TAU;
            let r = 0.1 + 0.01 * (3.0 * t).sin();
            DVec3::new(0.002 * j as f64, r * t.cos(), r * t.sin())
        })
        .collect();
    let closed_length = |p: &[DVec3]| {
        (0..p.len())
            .map(|j| (p[(j + 1) % p.len()] - p[j]).length())
            .sum::<f64>()
    };
    let (length, g) = path_gradient(&f32s(&ring), true);
    assert!((length as f64 - closed_length(&ring)).abs() < 1e-6);
    assert_gradients_match("hoop (closed)", &g, &fd_gradient(&ring, closed_length));
    let gradient_sum: Vec3 = g.iter().copied().sum();
    assert!(
        gradient_sum.length() < 1e-5,
        "hoop gradients sum to {gradient_sum:?}"
    );

    let cable = vec![DVec3::new(0.0, 0.0, 0.25), DVec3::new(0.01, 0.0, 0.0)];
    let open_length = |p: &[DVec3]| (p[1] - p[0]).length();
    let (length, g) = path_gradient(&f32s(&cable), false);
    assert!((length as f64 - open_length(&cable)).abs() < 1e-7);
    assert_gradients_match("hoop (open)", &g, &fd_gradient(&cable, open_length));
}

#[test]
fn contact_gradient_is_the_ground_normal() {
    // C = z - r; the stage pushes along +z by exactly the penetration.
    let r = 0.003;
    assert_eq!(ground_penetration(0.004, r), None);
    let c = ground_penetration(0.001, r).unwrap();
    assert!((c - (0.001 - r)).abs() < 1e-9);
    let f = |p: &[DVec3]| p[0].z - r as f64;
    let g = fd_gradient(&[DVec3::new(0.1, 0.2, 0.001)], f);
    assert_gradients_match("contact", &[Vec3::Z], &g);
}

/// One rigid projection moves each node by `w_i grad_i C dlambda` (one common
/// `dlambda`) and removes the violation to first order.
#[test]
fn distance_projection_moves_along_the_gradient() {
    let x = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.012, 0.001, 0.0)];
    let inv_mass = [2.0f32, 1.0];
    let start = [x[0].to_array(), x[1].to_array()];
    let mut displacement = [[0.0f32; 3]; 2];
    let c = DistanceConstraint {
        a: 0,
        b: 1,
        rest_length: 0.01,
        compliance: 0.0,
    };
    let dlambda = project_distance(&c, 0, &start, &mut displacement, &inv_mass, 1e-4, false);
    let position = [0, 1].map(|i| (x[i] + Vec3::from_array(displacement[i])).to_array());
    let (c0, g) = distance_gradient(x[0], x[1], 0.01).unwrap();
    for i in 0..2 {
        let moved = Vec3::from_array(position[i]) - x[i];
        let expected = g[i] * (inv_mass[i] * dlambda);
        assert!((moved - expected).length() < 1e-9, "node {i}");
    }
    let (c1, _) = distance_gradient(
        Vec3::from_array(position[0]),
        Vec3::from_array(position[1]),
        0.01,
    )
    .unwrap();
    assert!(c0.abs() > 1e-3 && c1.abs() < 1e-7, "violation {c0} -> {c1}");
    // weighted corrections cancel: momentum is kept
    let momentum: Vec3 = (0..2)
        .map(|i| (Vec3::from_array(position[i]) - x[i]) / inv_mass[i])
        .sum();
    assert!(momentum.length() < 1e-9);
}

#[test]
fn tension_only_spring_ignores_compression() {
    let position = [[0.0, 0.0, 0.0], [0.005, 0.0, 0.0]];
    let mut displacement = [[0.0f32; 3]; 2];
    let c = DistanceConstraint {
        a: 0,
        b: 1,
        rest_length: 0.01,
        compliance: 0.0,
    };
    let dlambda = project_distance(&c, 0, &position, &mut displacement, &[1.0, 1.0], 1e-4, true);
    assert_eq!(dlambda, 0.0);
    assert_eq!(displacement, [[0.0f32; 3]; 2]);
}

#[test]
fn bend_projection_restores_the_sagitta_and_keeps_momentum() {
    let x = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.01, 0.003, 0.0),
        Vec3::new(0.02, 0.0, 0.0),
    ];
    let inv_mass = [1.0f32, 3.0, 2.0];
    let start = x.map(|p| p.to_array());
    let mut displacement = [[0.0f32; 3]; 3];
    let c = BendConstraint {
        a: 0,
        b: 1,
        c: 2,
        rest_sagitta: 0.001,
        compliance: 0.0,
    };
    project_bend(&c, 0, &start, &mut displacement, &inv_mass, 1e-4, 0.0);
    let p = [0, 1, 2].map(|i| x[i] + Vec3::from_array(displacement[i]));
    let s = p[1] - 0.5 * (p[0] + p[2]);
    assert!((s.length() - 0.001).abs() < 1e-7, "sagitta {}", s.length());
    let momentum: Vec3 = (0..3).map(|i| (p[i] - x[i]) / inv_mass[i]).sum();
    assert!(momentum.length() < 1e-8, "momentum change {momentum:?}");
    // angular momentum: corrections are parallel to the sagitta
    let torque: Vec3 = (0..3)
        .map(|i| x[i].cross((p[i] - x[i]) / inv_mass[i]))
        .sum();
    assert!(torque.length() < 1e-9, "torque {torque:?}");
}

/// The bend stage's displacement corrections on the prototype mesh from a
/// jittered state, with `sweeps` Gauss-Seidel sweeps at substep `h`.
fn bend_corrections(sweeps: u32, h: f32) -> Vec<[f32; 3]> {
    use braidworm::control::Control;
    use braidworm::cpu::{bend::bend, robot_views};
    let mut model = support::scenarios::model_of(&support::scenarios::prototype(&[]));
    model.robots[0].params.bend_iterations = sweeps;
    let mut state = support::state::perturbed_state(&model, 2e-3, 0.05, h);
    let before = state.displacement.clone();
    let mut control = Control::slack(&model);
    {
        let mut views = robot_views(&model, &mut state, &mut control);
        let robot = &model.robots[0];
        bend(
            &model,
            robot,
            &mut views[0],
            &model.inv_mass[robot.nodes()],
            h,
        );
    }
    state
        .displacement
        .iter()
        .zip(&before)
        .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
        .collect()
}

/// `|a - b| / |b|` over every node's correction.
fn relative_difference(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        for k in 0..3 {
            diff += ((x[k] - y[k]) as f64).powi(2);
            norm += (y[k] as f64).powi(2);
        }
    }
    (diff / norm).sqrt()
}

/// XPBD's sweeps solve one substep's implicit system: each sweep adds to a
/// constraint's multiplier what the system still asks of it
/// (`dlambda = (-C - alpha~ lambda) / (w + alpha~)`), so more sweeps
/// converge on one answer. Where the compliance dominates (`alpha~ >> w`,
/// a soft set at a small substep) the first sweep is already almost that
/// answer. A sweep that forgets the multiplier (`dlambda = -C / (w +
/// alpha~)`) pulls every constraint to its rest shape afresh: eight sweeps
/// then correct about eight times as much as one, and the set is that much
/// stiffer than its compliance (docs/physics.md, "Bending: more sweeps").
#[test]
fn more_bend_sweeps_converge_instead_of_stiffening_the_mesh() {
    // soft: at h = 1e-5 s the prototype's stiffest bend has omega h = 0.11
    let h = 1e-5;
    let one = bend_corrections(1, h);
    let eight = bend_corrections(8, h);
    let magnitude = |d: &[[f32; 3]]| d.iter().map(|v| norm(*v) as f64).sum::<f64>();
    println!(
        "soft: |8 sweeps| / |1 sweep| = {:.4}, relative difference {:.2e}",
        magnitude(&eight) / magnitude(&one),
        relative_difference(&eight, &one)
    );
    assert!(
        relative_difference(&eight, &one) < 0.05,
        "eight sweeps differ from one by {:.3}",
        relative_difference(&eight, &one)
    );
    // stiff: at the old fixed 1.25e-4 s (omega h = 1.4) the sweeps converge
    let h = 1.25e-4;
    let corrections: Vec<_> = [4, 8, 16].map(|n| bend_corrections(n, h)).into();
    let (d48, d816) = (
        relative_difference(&corrections[0], &corrections[1]),
        relative_difference(&corrections[1], &corrections[2]),
    );
    println!("stiff: 4 -> 8 sweeps {d48:.2e}, 8 -> 16 sweeps {d816:.2e}");
    assert!(d816 < 0.5 * d48 && d816 < 0.05, "{d48}, {d816}");
}

fn norm(v: [f32; 3]) -> f32 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}
