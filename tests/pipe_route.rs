//! Pipe routes (src/route.rs, src/cpu/pipe.rs; docs/physics.md "Pipe
//! routes"): the straight pipe keeps its numbers, bad routes are refused
//! naming key, value and reason, and a node on a bend's outer and inner
//! wall and on a taper's wall feels the closed-form normal force and
//! sticks or slides by Coulomb's rule; a device runs a route on the GPU
//! without a warning.

mod support;

use braidworm::builder::{default_params, single_node};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::model::Model;
use braidworm::route::{Profile, Route, SectionSpec};
use braidworm::scenario::Scenario;
use braidworm::sim::Simulation;
use glam::DVec3;
use std::f64::consts::FRAC_PI_4;
use std::sync::Arc;
use support::cli::run_args;
use support::files::fresh_dir;

/// `water_main` for 0.5 s on the CPU: the centre of mass, the tracked
/// node, the contact fraction and a hash of every position.
fn water_main_bits() -> Vec<u64> {
    let mut scenario = Scenario::embedded("water_main").expect("embedded");
    // (the substep water_main shipped with at f1d6448, before "auto")
    scenario.solver.substep = braidworm::scenario::Substep::Seconds(1.25e-4);
    let mut sim = Simulation::from_scenario(&scenario).expect("builds");
    sim.threads = 1;
    for _ in 0..50 {
        sim.step_frame();
    }
    let last = sim.samples[0].last().expect("a frame").clone();
    assert!(last.route.is_none(), "a straight pipe is no route");
    let mut bits: Vec<u64> = last.com.iter().map(|v| v.to_bits()).collect();
    bits.extend(last.tracked_position.iter().map(|v| v.to_bits()));
    bits.push(last.contact_fraction.to_bits());
    let mut h = 0xcbf29ce484222325u64;
    for p in &sim.state.position {
        for v in p {
            h = (h ^ v.to_bits() as u64).wrapping_mul(0x100000001b3);
        }
    }
    bits.push(h);
    bits
}

/// `[pipe] radius` alone is the straight pipe of before the routes: the
/// numbers recorded from the base commit f1d6448 (this test's function run
/// there), bit for bit; re-recorded on 24 December 2026 when the bend
/// sweeps began to accumulate their multipliers (docs/physics.md, "Bending:
/// more sweeps"; a change of the solver, not of the pipe: at one sweep the
/// fixed code writes the old code's `water_main` time series byte for
/// byte).
#[test]
fn straight_pipe_keeps_its_bits() {
    let recorded: [u64; 8] = [
        0x3f81a1f87277d68c,
        0x3f0e42475483fb0d,
        0x3fc313ccc9fac3b6,
        0x3f847ea5de2c0000,
        0xbf048f4910000000,
        0x3f796acdd6500000,
        0x3facc367cf260c36,
        0x845603436166665f,
    ];
    assert_eq!(water_main_bits(), recorded);
}

/// A `water_main` with `pipe` as its `[pipe]` section, written to a file.
fn with_pipe(dir: &std::path::Path, name: &str, pipe: &str) -> String {
    let text = braidworm::scenario::EMBEDDED
        .iter()
        .find(|(n, _)| *n == "water_main")
        .expect("water_main")
        .1;
    let (before, after) = text.split_once("[pipe]").expect("a [pipe]");
    let rest = after.split_once("[solver]").expect("a [solver]").1;
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("{before}{pipe}\n[solver]{rest}")).expect("writes");
    path.display().to_string()
}

#[track_caller]
fn refused_with(path: &str, parts: &[&str]) {
    let run = run_args(&["run", path, "--backend", "cpu"]);
    let line = run.refused();
    for p in parts {
        assert!(line.contains(p), "{p:?} not in: {line}");
    }
}

#[test]
fn bad_routes_are_refused_naming_key_value_and_reason() {
    let dir = fresh_dir("bad-routes");
    let kink = with_pipe(
        &dir,
        "kink",
        "[pipe]\nradius = 0.15\n[[pipe.route]]\nkind = \"straight\"\nlength = 1.0\n\
         [[pipe.route]]\nkind = \"straight\"\nlength = 1.0\ndirection = [1.0, 1.0, 0.0]\n",
    );
    refused_with(
        &kink,
        &[
            "pipe.route[1].direction",
            "[1, 1, 0]",
            "kink",
            "45.0000 deg",
        ],
    );
    let tight = with_pipe(
        &dir,
        "tight",
        "[pipe]\nradius = 0.15\nbend_radius = 0.12\nbend_angle_deg = 90.0\n\
         [[pipe.route]]\nkind = \"straight\"\nlength = 1.0\n[[pipe.route]]\nkind = \"arc\"\n",
    );
    refused_with(
        &tight,
        &[
            "pipe.route[1].bend_radius",
            "0.12",
            "exceed the pipe's radius",
        ],
    );
    let table = with_pipe(
        &dir,
        "table",
        "[pipe]\nradius = 0.15\nradius_table = [[0.0, 0.15], [2.0, 0.16], [1.5, 0.17]]\n",
    );
    refused_with(
        &table,
        &["pipe.radius_table", "[1.5, 0.17]", "increase strictly"],
    );
    let narrow = with_pipe(
        &dir,
        "narrow",
        "[pipe]\nradius = 0.15\nend_radius = 0.12\ntaper_start = 0.3\ntaper_length = 0.2\n",
    );
    refused_with(
        &narrow,
        &["pipe.start", "does not fit the pipe at its start"],
    );
    let helix = with_pipe(
        &dir,
        "helix",
        "[pipe]\nradius = 0.15\n[[pipe.route]]\nkind = \"straight\"\nlength = 1.0\n\
         [[pipe.route]]\nkind = \"helix\"\nradius = 0.5\npitch = 0.1\nturns = 2.0\n",
    );
    refused_with(&helix, &["pipe.route[1].pitch", "0.1", "must not overlap"]);
}

/// Every shipped route builds, and its robot starts where `pipe.start` says.
#[test]
fn shipped_routes_place_the_robot_at_its_start() {
    for name in [
        "elbow_90",
        "s_bend",
        "u_bend",
        "taper",
        "hourglass",
        "spiral",
    ] {
        let s = Scenario::embedded(name).expect("embedded");
        let route = s.route().expect("a route");
        let start = s.pipe.as_ref().and_then(|p| p.start).unwrap_or(0.0);
        let model = braidworm::builder::build_batch(&[s.robot_spec().expect("spec")]);
        let (lo, hi) = model
            .rest_position
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), p| {
                let q = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                let s = route.nearest(q).s;
                (lo.min(s), hi.max(s))
            });
        assert!(
            (lo - start).abs() < 1e-3,
            "{name}: tail at s = {lo}, not {start}"
        );
        assert!(
            (hi - start - s.body_length()).abs() < 1e-3,
            "{name}: head at s = {hi}"
        );
    }
}

const G: f32 = 9.81;
const MASS: f64 = 0.01;
const R: f64 = 0.15;

fn wave() -> TravellingWave {
    TravellingWave::from_frequency(Waveform::Sine, 1.0, 1.0, 1.0, WaveDirection::HeadToTail)
        .unwrap()
}

/// A single node at `at` in `route`, gravity `gravity`, friction `mu`.
fn node_in(route: Route, at: DVec3, gravity: DVec3, mu: (f32, f32)) -> Model {
    let mut params = default_params(wave(), 0.0);
    params.ground = false;
    params.gravity = gravity.as_vec3().to_array();
    params.mu_static = mu.0;
    params.mu_kinetic = mu.1;
    params.route = Some(Arc::new(route));
    single_node(MASS, at.as_vec3().to_array(), params)
}

/// A 90 degree elbow of bend radius 1 m turning toward +y at x = 0.
fn elbow() -> Route {
    Route::build(
        DVec3::new(-1.0, 0.0, 0.0),
        &[
            SectionSpec::Straight { length: 1.0 },
            SectionSpec::Arc {
                radius: 1.0,
                angle: std::f64::consts::FRAC_PI_2,
                azimuth: 0.0,
            },
            SectionSpec::Straight { length: 1.0 },
        ],
        Profile::Constant(R),
    )
}

/// The bend's centreline point at 45 degrees and the outward direction
/// from the bend's centre there.
fn bend_45() -> (DVec3, DVec3) {
    let out = DVec3::new(FRAC_PI_4.sin(), -FRAC_PI_4.cos(), 0.0);
    (DVec3::new(0.0, 1.0, 0.0) + out, out)
}

fn run(model: Model, h: f64, frames: u32) -> Simulation {
    let mut sim = Simulation::new(model, h, 10);
    sim.threads = 1;
    for _ in 0..frames {
        sim.step_frame();
    }
    sim
}

fn position(sim: &Simulation) -> DVec3 {
    DVec3::from_array(sim.state.world_position(0, 0))
}

/// The last frame's peak wall force, N.
fn peak_wall_force(sim: &Simulation) -> f64 {
    sim.samples[0]
        .last()
        .unwrap()
        .route
        .unwrap()
        .peak_wall_force as f64
}

/// The node `sim` started at `at` on a wall of outward normal `outward`,
/// pressed on it by gravity, stayed put (within 1e-6 m), and the frame's
/// peak wall force and its contact-force sensor (the frame's 10 substeps
/// summed, crate::sensors) are `m g` against the wall, within 1e-3.
#[track_caller]
fn assert_held_by_the_wall(label: &str, sim: &Simulation, at: DVec3, outward: DVec3) {
    let moved = (position(sim) - at).length();
    assert!(moved < 1e-6, "{label}: moved {moved} m");
    let force = peak_wall_force(sim);
    let expected = MASS * G as f64;
    assert!(
        (force - expected).abs() < 1e-3 * expected,
        "{label}: wall force {force} N, m g = {expected} N"
    );
    let sensed = DVec3::from_array(sim.state.contact_force[0].map(f64::from)) / 10.0;
    let held = -outward * expected;
    assert!(
        (sensed - held).length() < 1e-3 * expected,
        "{label}: sensed {sensed} N, -m g n = {held} N"
    );
}

/// A node pressed on the bend's outer wall (gravity along the outward
/// normal there) and one pressed on its inner wall (gravity toward the
/// bend's centre) stay put, the wall holding them with `m g`, which the
/// contact-force sensor reports too.
#[test]
fn node_on_the_outer_and_inner_wall_of_a_bend() {
    let r = default_params(wave(), 0.0).contact_radius as f64;
    let (centre, out) = bend_45();
    for (side, dir) in [("outer", out), ("inner", -out)] {
        let at = centre + dir * (R - r);
        // h = 1 ms: the penetration per substep, g h^2 ~ 1e-5 m, well above
        // the f32 rounding of the positions
        let sim = run(node_in(elbow(), at, dir * G as f64, (0.5, 0.4)), 1e-3, 20);
        assert_held_by_the_wall(side, &sim, at, dir);
    }
}

/// On the outer wall with gravity tilted along the route by `tan phi`:
/// below `mu_s` it sticks, above it slides along the tangent with
/// `a = g (sin phi - mu_k cos phi)` (from rest: the curvature's
/// centripetal part is second order over the 0.05 s).
#[test]
fn coulomb_sticking_and_sliding_on_a_bend() {
    let r = default_params(wave(), 0.0).contact_radius as f64;
    let (centre, out) = bend_45();
    let tangent = DVec3::new(FRAC_PI_4.cos(), FRAC_PI_4.sin(), 0.0);
    let at = centre + out * (R - r);
    let (mu_s, mu_k) = (0.3f32, 0.2f32);
    for phi_deg in [10.0f64, 30.0] {
        let phi = phi_deg.to_radians();
        let g = (out * phi.cos() + tangent * phi.sin()) * G as f64;
        let frames = 50; // 0.05 s
        let sim = run(node_in(elbow(), at, g, (mu_s, mu_k)), 1e-4, frames);
        let t = frames as f64 * 1e-3;
        let along = (position(&sim) - at).dot(tangent);
        if phi.tan() < mu_s as f64 {
            assert!(along.abs() < 1e-7, "{phi_deg} deg: sticks, moved {along}");
        } else {
            let a = G as f64 * (phi.sin() - mu_k as f64 * phi.cos());
            let expected = 0.5 * a * t * t;
            // first order in h: the discrete sum runs h / t ahead
            assert!(
                (along - expected).abs() < 0.01 * expected,
                "{phi_deg} deg: slid {along} m, 1/2 a t^2 = {expected} m"
            );
        }
    }
}

/// A node on the bottom of a taper (radius falling 4 cm over 10 cm along
/// +x, a wall inclined by beta = atan 0.4 to the axis), gravity down: the
/// wall is an incline of angle beta; it holds the node with
/// `m g cos beta` and the node slides toward the wide end with
/// `a = g (sin beta - mu_k cos beta)` (tan beta > mu_s).
#[test]
fn node_on_a_taper_wall_slides_down_its_incline() {
    let r = default_params(wave(), 0.0).contact_radius as f64;
    let route = Route::build(
        DVec3::new(-1.0, 0.0, 0.0),
        &[SectionSpec::Straight { length: 2.0 }],
        Profile::Table(vec![(0.9, 0.15), (1.1, 0.07)]),
    );
    let slope = -0.4f64;
    let beta = slope.abs().atan();
    // on the bottom line at s = 1.0, radius 0.11, at distance r from the wall
    let wall = DVec3::new(0.0, 0.0, -0.11);
    let normal = DVec3::new(-slope, 0.0, -1.0).normalize(); // outward
    let at = wall - normal * r;
    let (mu_s, mu_k) = (0.2f32, 0.1f32);
    // h = 1 ms (the penetration g h^2 cos beta well above the f32
    // rounding of the positions), 30 substeps: it stays on the taper
    let (h, frames) = (1e-3, 3);
    let sim = run(
        node_in(route, at, DVec3::new(0.0, 0.0, -G as f64), (mu_s, mu_k)),
        h,
        frames,
    );
    let n = (frames * 10) as f64;
    let down = DVec3::new(-beta.cos(), 0.0, -beta.sin()); // toward the wide end
    let moved = position(&sim) - at;
    let a = G as f64 * (beta.sin() - mu_k as f64 * beta.cos());
    // symplectic Euler under a constant a: x_n = a h^2 n (n + 1) / 2
    let expected = a * h * h * n * (n + 1.0) / 2.0;
    assert!(
        (moved.dot(down) - expected).abs() < 1e-3 * expected,
        "slid {} m, a h^2 n (n + 1) / 2 = {expected} m",
        moved.dot(down)
    );
    assert!(
        moved.dot(normal).abs() < 1e-6,
        "left the wall: {}",
        moved.dot(normal)
    );
    let force = peak_wall_force(&sim);
    let expected = MASS * G as f64 * beta.cos();
    assert!(
        (force - expected).abs() < 1e-3 * expected,
        "wall force {force} N, m g cos beta = {expected} N"
    );
}

/// A point a distance `delta` along the normal of an hourglass's
/// curve at `x` (closer than its curvature radius) has that point as
/// its nearest: `wall` finds it to 1e-12, inside and outside, where
/// the tangent cone at the point's own `s` is off by up to 1.7e-5 m.
#[test]
fn an_hourglass_wall_is_the_nearest_point_of_its_curve() {
    // steep: R' up to 0.79, curvature radius 4 cm at the throat and knees
    let glass = Profile::Hourglass {
        radius: 0.15,
        throat: 0.1,
        centre: 1.0,
        length: 0.2,
    };
    let mut cone_worst = 0.0f64;
    for i in 0..=40 {
        let x = 0.85 + 0.3 * i as f64 / 40.0;
        let (r, slope) = glass.radius(x);
        let norm = (1.0 + slope * slope).sqrt();
        let (n_s, n_rho) = (-slope / norm, 1.0 / norm);
        for delta in [0.003, 0.0005, -0.001] {
            // delta > 0: inside the tube
            let (s, rho) = (x - delta * n_s, r - delta * n_rho);
            let (d, ns, nr) = glass.wall(s, rho).unwrap();
            assert!((d + delta).abs() < 1e-12, "x {x}, delta {delta}: d {d}");
            assert!(
                (ns - n_s).abs() < 1e-9 && (nr - n_rho).abs() < 1e-9,
                "x {x}: normal ({ns}, {nr}) against ({n_s}, {n_rho})"
            );
            let (rs, ds) = glass.radius(s);
            let cone = (rho - rs) / (1.0 + ds * ds).sqrt();
            cone_worst = cone_worst.max((cone + delta).abs());
        }
    }
    assert!(cone_worst > 1e-5, "the cone's error {cone_worst}");
    // the throat: the circle of its radius
    let (d, ns, nr) = glass.wall(1.0, 0.097).unwrap();
    assert!((d + 0.003).abs() < 1e-12 && ns.abs() < 1e-12 && (nr - 1.0).abs() < 1e-12);
    // away from the waist: the cylinder
    let (d, _, _) = glass.wall(0.5, 0.149).unwrap();
    assert!((d + 0.001).abs() < 1e-12, "{d}");
}

/// A node on the bottom of a steep hourglass's waist (0.15 to 0.10 m over
/// 0.2 m), between the throat and the knee, frictionless, gravity along the
/// wall's outward normal at the point `x` it rests on: the wall is the
/// curve's nearest point, so it holds the node with `m g` along that normal
/// and the node stays put. (The tangent cone at the node's own `s`, r sin
/// beta = 1.6 mm behind `x`, tilts the normal by about 0.05 rad there: the
/// node slid along the wall.)
#[test]
fn node_on_an_hourglass_wall_rests_on_its_nearest_point() {
    let r = default_params(wave(), 0.0).contact_radius as f64;
    let glass = Profile::Hourglass {
        radius: 0.15,
        throat: 0.1,
        centre: 1.0,
        length: 0.2,
    };
    let x = 1.0 + 0.2 / 6.0;
    let (radius, slope) = glass.radius(x);
    let route = Route::build(
        DVec3::new(-1.0, 0.0, 0.0),
        &[SectionSpec::Straight { length: 2.0 }],
        glass,
    );
    // the bottom line: s along +x from x = -1, e_rho = -z
    let wall = DVec3::new(x - 1.0, 0.0, -radius);
    let normal = DVec3::new(-slope, 0.0, -1.0).normalize(); // outward
    let at = wall - normal * r;
    let sim = run(node_in(route, at, normal * G as f64, (0.0, 0.0)), 1e-3, 20);
    assert_held_by_the_wall("hourglass", &sim, at, normal);
}

/// A device runs a simulation with a route on the GPU, without a
/// warning: the batch steps the route's wall contact and measures the
/// progress along it (tests/gpu_route.rs).
#[test]
fn a_route_runs_on_the_gpu_without_a_warning() {
    let Some((ctx, kernels)) = support::gpu::gpu() else {
        return;
    };
    let s = Scenario::embedded("elbow_90").expect("embedded");
    let model = braidworm::builder::build_batch(&[s.robot_spec().expect("spec")]);
    let device = braidworm::sim::Device::gpu(ctx, kernels);
    let sim = device
        .simulation(model, s.substep(), s.substeps_per_frame())
        .expect("a simulation");
    assert_eq!(sim.backend_name(), "gpu");
    assert!(
        sim.fallback_warning().is_none(),
        "{:?}",
        sim.fallback_warning()
    );
}

/// `braidworm run` of a route writes its progress: the tail, centre of
/// mass and head arclength in `timeseries.csv` (the head ahead of the
/// tail by about a body length, the centre of mass advancing) and the
/// route's figures in `summary.json`.
#[test]
fn a_route_run_reports_its_progress() {
    let out = support::files::temp_dir("elbow-run");
    let out_s = out.display().to_string();
    support::cli::run_ok(support::cli::braidworm().args([
        "run",
        "elbow_90",
        "--backend",
        "cpu",
        "--duration",
        "3.98",
        "--out",
        &out_s,
    ]));
    let (header, rows) = support::files::read_csv_numbers(&out.join("timeseries.csv"));
    let tail = support::files::column(&header, "tail_s_m");
    let com = support::files::column(&header, "com_s_m");
    let head = support::files::column(&header, "head_s_m");
    let force = support::files::column(&header, "peak_wall_force_n");
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    assert!(
        (first[tail] - 0.2).abs() < 0.01,
        "tail starts at pipe.start: {}",
        first[tail]
    );
    assert!(last[head] - last[tail] > 0.5 && last[head] - last[tail] < 0.8);
    assert!(
        last[com] > first[com] + 0.01,
        "it advances: {} -> {}",
        first[com],
        last[com]
    );
    assert!(
        rows.iter().all(|r| r[force] > 0.0),
        "the wall holds it every frame"
    );
    let json = support::files::read_json(&out.join("summary.json"));
    let summary = &json["summary"];
    let speed = summary["route_speed_m_per_s"]
        .as_f64()
        .expect("a route speed");
    assert!(speed > 0.0, "{speed}");
    assert_eq!(
        summary["route"]["sections"].as_array().map(Vec::len),
        Some(3)
    );
}

/// The taper preset's robot, frictionless (the wall's friction is the
/// ground's) and unsprung, on a 10 degree downhill with heavy damping
/// `b` (1/s) and slack hoops, in a straight route whose radius table
/// steps steeply (slope -2.5) from 0.15 m to 0.10 m at `step` m of
/// arclength.
fn pushed_at_a_step(step: f64) -> Simulation {
    let text = braidworm::scenario::EMBEDDED
        .iter()
        .find(|(n, _)| *n == "taper")
        .expect("taper")
        .1;
    // the preset's linear taper gives way to the table
    let text: String = text
        .lines()
        .filter(|l| {
            !["end_radius", "taper_start", "taper_length"]
                .iter()
                .any(|k| l.starts_with(k))
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let table = format!(
        "[[0.0, 0.15], [{step}, 0.15], [{}, 0.10], [3.0, 0.10]]",
        step + 0.02
    );
    let overrides: Vec<(String, String)> = [
        ("material.spring_preload", "0"),
        ("ground.mu_static", "0"),
        ("ground.mu_kinetic", "0"),
        ("ground.incline_deg", "-10"),
        ("control.controller", "\"oscillator\""),
        ("control.amplitude", "0"),
        ("solver.damping", "300"),
        ("pipe.radius_table", &table),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    let scenario =
        Scenario::from_toml_with_overrides(&text, "step", &overrides).expect("a valid scenario");
    Simulation::from_scenario(&scenario).expect("builds")
}

/// A frictionless robot pushed downhill toward a steep step of the radius
/// table slides at the terminal speed `g sin(incline) / b` until its head
/// ring's nodes touch the step's face, which they do within their contact
/// radius before their own arclength reaches the knot; then it comes to
/// rest against it, the head ring's contact force balancing the push
/// `m g sin(incline)` within 2 %. (The wall used to be the face's plane
/// only once a node's arclength passed the knot, extended back: a node
/// crossing it found itself 1.9 mm deep and was thrown back by ~1.75 mm
/// in one substep, ~155 N, over and over.)
#[test]
fn a_robot_pushed_against_a_step_rests_on_it_with_the_push() {
    // the head's nodes rest at s = 0.7961 m: 5.4 mm of clearance to the
    // face for their 3 mm contact radius
    let mut sim = pushed_at_a_step(0.8015);
    let robot = sim.model.robots[0].clone();
    let push = robot.total_mass * robot.params.gravity[0] as f64;
    let b = robot.params.damping as f64;
    let terminal = robot.params.gravity[0] as f64 / b;
    assert!(push > 0.0 && terminal > 5e-3, "{push} N, {terminal} m/s");
    let mut com = Vec::new();
    let mut peak = 0.0f32;
    for _ in 0..160 {
        sim.step_frame();
        let sample = sim.samples[0].last().expect("a frame");
        com.push(sample.com[0]);
        peak = peak.max(sample.route.expect("a route").peak_wall_force);
    }
    // sliding freely between 0.05 s and 0.15 s (frame 4 to frame 14)
    let speed = (com[14] - com[4]) / 0.1;
    assert!(
        (speed - terminal).abs() < 0.01 * terminal,
        "slides at {speed} m/s, g sin / b = {terminal} m/s"
    );
    // it never moves back, nor is struck
    for (k, pair) in com.windows(2).enumerate() {
        assert!(
            pair[1] - pair[0] > -1e-6,
            "frame {k}: back by {} m",
            pair[0] - pair[1]
        );
    }
    assert!(peak < 2.0, "a wall force of {peak} N on one node");
    // at rest against the face, which pushes back on the head ring
    let rest = (com[159] - com[149]) / 0.1;
    assert!(rest.abs() < 0.02 * terminal, "still moving at {rest} m/s");
    let head = sim.sensors.head_contact_force[0];
    assert!(
        (-head[0] as f64 - push).abs() < 0.02 * push,
        "head ring contact force {head:?} N against a push of {push} N"
    );
}

/// The frame's peak ring wall force (`RouteSample::peak_ring_wall_force`)
/// of `elbow_90.toml` at a bend radius of 0.6 m, open loop from rest, for
/// `seconds` at `scale` times the auto substep (the frame stays 0.01 s);
/// with each frame's one-substep node peak.
fn elbow_wall_forces(seconds: f64, scale: f64) -> Vec<(f32, f32)> {
    let mut scenario = Scenario::embedded("elbow_90").expect("embedded");
    scenario.pipe.as_mut().expect("a pipe").bend_radius = Some(0.6);
    let auto = Simulation::from_scenario(&scenario).expect("builds").h;
    scenario.solver.substep = braidworm::scenario::Substep::Seconds(auto * scale);
    let mut sim = Simulation::from_scenario(&scenario).expect("builds");
    sim.threads = 1;
    sim.run_for(seconds);
    sim.samples[0]
        .iter()
        .map(|s| {
            let r = s.route.expect("a route");
            (r.peak_ring_wall_force, r.peak_wall_force)
        })
        .collect()
}

/// The frame-mean wall force on a ring converges as the substep shrinks:
/// the open-loop elbow's first 0.3 s at the auto substep and at half of
/// it give the same peak over the frames of the largest ring force within
/// 3 % and the same mean over the frames within 5 % (measured 24 December
/// 2026: peak 36.98, 36.13, 36.28 N at h, h/2, h/4, 2.3 % from h to h/2,
/// the body settling onto the bend's wall at 0.05 s; mean 17.82, 18.09,
/// 18.09 N, 1.5 %; before the bend sweeps accumulated their multipliers,
/// docs/physics.md "Bending: more sweeps": peak 32.69, 32.58 N, mean
/// 14.97, 14.67 N).
/// Single frames differ more (up to 29 %: the stick-slip of the gait
/// shifts between substeps, docs/physics.md "Choosing the substep"); the
/// one-substep node peak is printed alongside. Both backends form it from the sensors' ring contact
/// force, which a route robot always measures.
#[test]
fn the_ring_wall_force_converges_with_the_substep() {
    let (h, half) = (elbow_wall_forces(0.3, 1.0), elbow_wall_forces(0.3, 0.5));
    assert_eq!(h.len(), half.len());
    let (mut worst, mut peak_h, mut peak_half) = (0.0f64, 0.0f32, 0.0f32);
    for (f, (a, b)) in h.iter().zip(&half).enumerate() {
        if f % 5 == 4 {
            println!(
                "frame {f}: ring {:.3} / {:.3} N, node {:.3} / {:.3} N (h / h/2)",
                a.0, b.0, a.1, b.1
            );
        }
        assert!(a.0 > 0.0 && b.0 > 0.0, "frame {f}: the wall holds it");
        worst = worst.max(((a.0 - b.0) / b.0).abs() as f64);
        peak_h = peak_h.max(a.0);
        peak_half = peak_half.max(b.0);
    }
    let peak = ((peak_h - peak_half) / peak_half).abs();
    println!(
        "peak ring wall force {peak_h:.3} N at h, {peak_half:.3} N at h/2 ({:.2} %); \
         worst frame {:.2} %",
        100.0 * peak,
        100.0 * worst
    );
    let mean = |v: &[(f32, f32)]| v.iter().map(|p| p.0 as f64).sum::<f64>() / v.len() as f64;
    let (mean_h, mean_half) = (mean(&h), mean(&half));
    let mean_rel = ((mean_h - mean_half) / mean_half).abs();
    println!("mean over the frames {mean_h:.3} N at h, {mean_half:.3} N at h/2");
    assert!(peak < 0.03, "the peak differs by {peak}");
    assert!(mean_rel < 0.05, "the mean differs by {mean_rel}");
}
