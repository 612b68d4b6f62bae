//! Pipe routes on the GPU (shaders/pipe.wgsl `route_node`): the route
//! kernel against the CPU reference (`cpu::pipe::route`) for single nodes
//! on a bend's outer and inner wall, a helix, a taper and an hourglass,
//! robots shifted away from their build frame; and a batch of 64 elbows of
//! different bend radii stepped on the GPU against the CPU reference (the
//! head's arclength along the route within 1e-3 m); and a route robot run
//! through `Device::simulation` on the GPU (no CPU fallback), its progress
//! along the route per frame (shaders/metrics.wgsl `route_span`, the peak
//! wall force of shaders/pipe.wgsl) against the CPU's
//! (`cpu::route_progress`). The GPU forms the
//! route's geometry in f32 and the CPU in f64, so they agree to f32
//! rounding, not in bits (docs/physics.md, "Pipe routes"). Skips without an
//! adapter (fails with `BRAIDWORM_REQUIRE_GPU=1`).

mod support;

use braidworm::builder::{default_params, single_node};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::control::Control;
use braidworm::cpu::robot_views;
use braidworm::gpu::GpuBatch;
use braidworm::model::Model;
use braidworm::route::{Profile, Route, SectionSpec};
use braidworm::scenario::ELBOW_90_TOML;
use braidworm::sim::{Device, Simulation};
use braidworm::state::{State, RECENTRE_QUANTUM};
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::sync::Arc;
use support::gpu::gpu;
use support::scenarios::{models, scenario};

const H: f64 = 1e-4;
/// Pipe radius of the single-node routes, m.
const R: f64 = 0.15;

fn wave() -> TravellingWave {
    TravellingWave::from_frequency(Waveform::Sine, 1.0, 1.0, 1.0, WaveDirection::HeadToTail)
        .unwrap()
}

/// A 90 degree elbow of bend radius 1 m turning toward +y at x = 0.
fn elbow(profile: Profile) -> Route {
    Route::build(
        DVec3::new(-1.0, 0.0, 0.0),
        &[
            SectionSpec::Straight { length: 1.0 },
            SectionSpec::Arc {
                radius: 1.0,
                angle: FRAC_PI_2,
                azimuth: 0.0,
            },
            SectionSpec::Straight { length: 1.0 },
        ],
        profile,
    )
}

/// Two turns of a helix between straights.
fn helix() -> Route {
    Route::build(
        DVec3::ZERO,
        &[
            SectionSpec::Straight { length: 0.5 },
            SectionSpec::Helix {
                radius: 0.4,
                pitch: 0.5,
                turns: 2.0,
                azimuth: FRAC_PI_2,
            },
            SectionSpec::Straight { length: 0.5 },
        ],
        Profile::Constant(R),
    )
}

/// A straight pipe narrowing from 0.15 to 0.11 m over s in [1, 1.4] m.
fn taper() -> Route {
    Route::build(
        DVec3::new(-1.0, 0.0, 0.0),
        &[SectionSpec::Straight { length: 3.0 }],
        Profile::Table(vec![(1.0, 0.15), (1.4, 0.11)]),
    )
}

/// A straight pipe of 3 m from x = -1 with `profile`.
fn straight(profile: Profile) -> Route {
    Route::build(
        DVec3::new(-1.0, 0.0, 0.0),
        &[SectionSpec::Straight { length: 3.0 }],
        profile,
    )
}

/// One node case: the route, the node's build-frame position (a point on
/// the wall's contact surface moved by `depth` along the outward radial
/// direction at arclength `s`, around the centreline by `around` rad),
/// and its displacement along the route's tangent.
struct Case {
    route: Route,
    s: f64,
    around: f64,
    depth: f64,
    slide: f64,
    /// Origin shift from the build frame, quanta (x, y).
    quanta: [i32; 2],
}

fn cases() -> Vec<Case> {
    let c = |route, s, around, depth, slide, quanta| Case {
        route,
        s,
        around,
        depth,
        slide,
        quanta,
    };
    let glass = Profile::Hourglass {
        radius: 0.15,
        throat: 0.12,
        centre: 1.5,
        length: 0.6,
    };
    let steep = Profile::Hourglass {
        radius: 0.15,
        throat: 0.1,
        centre: 1.0,
        length: 0.2,
    };
    let steep_bend = Profile::Hourglass {
        radius: 0.15,
        throat: 0.1,
        centre: 1.5,
        length: 0.2,
    };
    vec![
        // the bend at 45 degrees: outer wall (sticks), inner wall (slides)
        c(
            elbow(Profile::Constant(R)),
            1.0 + FRAC_PI_4,
            0.0,
            2e-4,
            5e-5,
            [0, 0],
        ),
        c(
            elbow(Profile::Constant(R)),
            1.0 + FRAC_PI_4,
            std::f64::consts::PI,
            2e-4,
            4e-4,
            [64, 32],
        ),
        // the bend's bottom, the robot's origin a metre along
        c(
            elbow(Profile::Constant(R)),
            1.3,
            -FRAC_PI_2,
            1e-4,
            3e-4,
            [64, 0],
        ),
        // the first straight and past the end (the unbounded runs)
        c(elbow(Profile::Constant(R)), 0.4, 2.0, 2e-4, 4e-4, [0, 0]),
        c(elbow(Profile::Constant(R)), 3.8, 1.0, 2e-4, 4e-4, [96, 128]),
        // inside the wall: untouched
        c(elbow(Profile::Constant(R)), 1.5, 0.5, -1e-4, 4e-4, [0, 0]),
        // a helix, half way round its second turn
        c(helix(), 0.5 + 3.84, 0.7, 2e-4, 4e-4, [0, 0]),
        c(helix(), 0.5 + 1.2, -1.9, 2e-4, 1e-5, [-32, 16]),
        // a taper's cone and an hourglass's waist
        c(taper(), 1.2, -FRAC_PI_2, 2e-4, 4e-4, [32, 0]),
        c(elbow(glass), 1.45, 1.1, 2e-4, 4e-4, [0, 0]),
        // a steep hourglass (R' up to 0.79): its curve's nearest point,
        // off the node's own s, near the knee, the throat, and on the bend
        c(
            straight(steep.clone()),
            0.91,
            -FRAC_PI_2,
            3e-4,
            4e-4,
            [32, 0],
        ),
        c(straight(steep.clone()), 1.03, 0.4, 3e-4, -4e-4, [0, 16]),
        c(straight(steep.clone()), 1.0, 2.0, 2e-4, 4e-4, [0, 0]),
        c(elbow(steep_bend), 1.47, -2.5, 3e-4, 4e-4, [64, 32]),
    ]
}

/// The node's build-frame position and displacement of `case`.
fn place(case: &Case, contact_radius: f64) -> (DVec3, DVec3) {
    let (point, tangent) = case.route.at(case.s);
    let u = tangent.any_orthonormal_vector();
    let w = tangent.cross(u);
    let e_rho = u * case.around.cos() + w * case.around.sin();
    let radius = case.route.profile.radius(case.s).0;
    let at = point + e_rho * (radius - contact_radius - 1e-4);
    let d = e_rho * (1e-4 + case.depth) + tangent * case.slide;
    (at, d)
}

/// The route kernel moves each node as the CPU reference does, to the f32
/// rounding of its geometry.
#[test]
fn route_kernel_matches_the_cpu_on_bends_helices_and_tapers() {
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    let mut params = default_params(wave(), 0.0);
    params.ground = false;
    params.mu_static = 0.5;
    params.mu_kinetic = 0.3;
    let r = params.contact_radius as f64;
    let cases = cases();
    let mut robots = Vec::new();
    let mut placed = Vec::new();
    for case in &cases {
        let (at, d) = place(case, r);
        let mut p = params.clone();
        p.route = Some(Arc::new(case.route.clone()));
        robots.push(single_node(0.01, at.as_vec3().to_array(), p));
        placed.push((at, d));
    }
    let model = Model::batch(&robots);
    let mut state = State::at_rest(&model);
    for (i, (case, (at, d))) in cases.iter().zip(&placed).enumerate() {
        // the origin `quanta` away from the build frame, the node at the
        // same build-frame point
        let shift = DVec3::new(
            case.quanta[0] as f64 * RECENTRE_QUANTUM,
            case.quanta[1] as f64 * RECENTRE_QUANTUM,
            0.0,
        );
        for axis in 0..2 {
            state.origin[i][axis] = state.frame_origin[i][axis] + shift[axis];
        }
        state.position[i] = (*at - shift).as_vec3().to_array();
        state.displacement[i] = d.as_vec3().to_array();
    }
    let control = Control::slack(&model);
    let mut batch = GpuBatch::new(ctx, kernels, &model, &state, H, 1).expect("batch");
    batch
        .upload_state(&model, &state, Some(&control))
        .expect("upload");
    batch.run_stage("pipe").expect("stage");
    let mut on_gpu = state.clone();
    batch.download_state(&mut on_gpu).expect("download");
    let mut on_cpu = state.clone();
    let mut cpu_control = control.clone();
    let mut views = robot_views(&model, &mut on_cpu, &mut cpu_control);
    for (robot, view) in model.robots.iter().zip(views.iter_mut()) {
        braidworm::cpu::pipe::pipe(robot, view, &model.inv_mass[robot.nodes()], H as f32);
    }
    drop(views);
    for (i, case) in cases.iter().enumerate() {
        let g = DVec3::from_array(on_gpu.displacement[i].map(f64::from));
        let c = DVec3::from_array(on_cpu.displacement[i].map(f64::from));
        let before = DVec3::from_array(state.displacement[i].map(f64::from));
        let diff = (g - c).length();
        println!(
            "case {i} (s = {:.3} m, depth {:.0e} m): cpu moved {:.4e} m, gpu - cpu {diff:.2e} m",
            case.s,
            case.depth,
            (c - before).length()
        );
        if case.depth < 0.0 {
            assert_eq!(
                on_gpu.displacement[i], state.displacement[i],
                "case {i}: moved"
            );
            assert_eq!(
                on_cpu.displacement[i], state.displacement[i],
                "case {i}: moved"
            );
            continue;
        }
        assert!(
            (c - before).length() > 1e-4,
            "case {i}: the CPU did not correct it"
        );
        // the wall's geometry in f32 about an anchor up to ~1 m away
        assert!(diff < 5e-7, "case {i}: gpu {g} vs cpu {c}");
    }
}

/// The head's arclength: the foremost free node's nearest centreline
/// point (as `cpu::route_progress` measures it).
fn head_s(model: &Model, state: &State, r: usize) -> f64 {
    let robot = &model.robots[r];
    let route = robot.params.route.as_ref().expect("a route");
    let shift = DVec3::from_array(state.origin[r]) - DVec3::from_array(state.frame_origin[r]);
    robot
        .nodes()
        .filter(|&i| model.inv_mass[i] > 0.0)
        .map(|i| {
            let p = DVec3::from_array(state.position[i].map(f64::from))
                + DVec3::from_array(state.position_residual[i].map(f64::from));
            route.nearest(shift + p).s
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The acceptance check of issue 16: a GPU batch of 64 elbows of bend
/// radius 0.3 to 1.3 m (elbow_90.toml at its auto substep) matches the CPU
/// reference on the head's arclength within 1e-3 m, and every node within
/// 1e-3 m. Lavapipe is slow (64 x 1744 nodes): 0.011 s of simulated time
/// (2 frames of 55 substeps, half the scenario's 111 per 0.01 s frame; 3
/// whole frames took 180 s of CPU time), the robots re-centred along x and
/// y after the first frame. So that the bend matters this early, each elbow's first
/// straight is shortened from 0.85 to 0.79 m: the body's front centimetre
/// lies in the bend from the start, pressed by the bend's walls (0.17 mm
/// into the outer wall at a bend radius of 0.3 m, 0.04 mm at 1.3 m).
#[test]
fn gpu_batch_of_64_elbows_matches_the_cpu() {
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    let scenarios: Vec<_> = (0..64)
        .map(|k| {
            let radius = format!("{}", 0.3 + k as f64 / 63.0);
            scenario(ELBOW_90_TOML, &[("pipe.bend_radius", radius.as_str())])
        })
        .collect();
    let mut model = models(&scenarios);
    for (k, robot) in model.robots.iter_mut().enumerate() {
        let route = robot.params.route.as_ref().expect("a route");
        let (start, _) = route.at(0.0);
        let shorter = Route::build(
            start,
            &[
                SectionSpec::Straight { length: 0.79 },
                SectionSpec::Arc {
                    radius: 0.3 + k as f64 / 63.0,
                    angle: FRAC_PI_2,
                    azimuth: 0.0,
                },
                SectionSpec::Straight { length: 1.0 },
            ],
            route.profile.clone(),
        );
        robot.params.route = Some(Arc::new(shorter));
    }
    // the auto substep, in frames of half the scenario's substeps
    let (h, substeps) = (
        scenarios[0].substep(),
        scenarios[0].substeps_per_frame() / 2,
    );
    let frames = 2;
    let mut state = State::at_rest(&model);
    // each origin 0.25 m off its build frame along x and y (the same world
    // positions): the device starts from that offset and the first frame's
    // re-centring takes it back to zero
    let shift = [16.0 * RECENTRE_QUANTUM, -16.0 * RECENTRE_QUANTUM];
    for r in 0..model.robots.len() {
        for (o, s) in state.origin[r].iter_mut().zip(shift) {
            *o += s;
        }
        for i in model.robots[r].nodes() {
            for (p, s) in state.position[i].iter_mut().zip(shift) {
                *p -= s as f32;
            }
        }
    }
    let start = state.clone();
    let mut batch =
        GpuBatch::new(ctx, kernels, &model, &state, h, substeps).expect("a GPU batch of routes");
    batch.step_frames(frames, |_| {}).expect("frames");
    batch.download_state(&mut state).expect("download");
    let mut cpu = Simulation::new(model.clone(), h, substeps);
    cpu.state = start;
    for _ in 0..frames {
        cpu.step_frame();
    }
    let at_rest = State::at_rest(&model);
    let mut worst = (0.0f64, 0usize);
    let mut worst_node = 0.0f32;
    for r in 0..model.robots.len() {
        let (g, c) = (head_s(&model, &state, r), head_s(&model, &cpu.state, r));
        let start = head_s(&model, &at_rest, r);
        if r % 16 == 0 {
            println!(
                "bend radius {:.3} m: head s {start:.5} -> cpu {c:.6} m, gpu {g:.6} m",
                0.3 + r as f64 / 63.0
            );
        }
        if (g - c).abs() > worst.0 {
            worst = ((g - c).abs(), r);
        }
        for i in model.robots[r].nodes() {
            let a = state.world_position(r, i);
            let b = cpu.state.world_position(r, i);
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            worst_node = worst_node.max(d as f32);
        }
    }
    println!(
        "worst head arclength difference {:.3e} m (robot {}), worst node {worst_node:.3e} m",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-3, "head arclength differs by {} m", worst.0);
    // measured on lavapipe: 2.6e-4 m at worst (not yet explained: a
    // stick/slip decision flipping between the f32 and the f64 geometry
    // under the bend's initial push is the likely cause)
    assert!(worst_node < 1e-3, "a node differs by {worst_node} m");
}

/// Issue 16, "whole route runs on GPU": an elbow (elbow_90.toml, bend
/// radius 0.3 m, its first straight shortened to 0.79 m as in
/// `gpu_batch_of_64_elbows_matches_the_cpu` so that the bend presses the
/// body's front from the start) simulated through `Device::simulation` on
/// the GPU runs there, without a fallback warning, and each frame's route
/// progress matches the CPU reference: tail, centre of mass and head
/// arclength within 1e-3 m, the frame's peak wall force on a node and its
/// largest frame-mean ring wall force (the device's sensor report, which a
/// route robot always measures) within 1 %. Lavapipe
/// is slow: 4 frames of 111 substeps (at lavapipe's chunking, several
/// dispatches per frame, so the peak is carried between chunks).
#[test]
fn a_route_simulation_runs_on_the_gpu_and_measures_its_progress() {
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    let s = scenario(ELBOW_90_TOML, &[("pipe.bend_radius", "0.3")]);
    let mut model = models(std::slice::from_ref(&s));
    let route = model.robots[0].params.route.clone().expect("a route");
    let (start, _) = route.at(0.0);
    let shorter = Route::build(
        start,
        &[
            SectionSpec::Straight { length: 0.79 },
            SectionSpec::Arc {
                radius: 0.3,
                angle: FRAC_PI_2,
                azimuth: 0.0,
            },
            SectionSpec::Straight { length: 1.0 },
        ],
        route.profile.clone(),
    );
    model.robots[0].params.route = Some(Arc::new(shorter));
    let (h, substeps) = (s.substep(), s.substeps_per_frame());
    println!(
        "{substeps} substeps per frame, {} per dispatch on a software adapter",
        braidworm::gpu::batch::chunk_substeps(&model).min(substeps)
    );
    let device = Device::gpu(ctx, kernels);
    let mut gpu_sim = device
        .simulation(model.clone(), h, substeps)
        .expect("a simulation");
    assert_eq!(gpu_sim.backend_name(), "gpu", "a route runs on the GPU");
    assert!(
        gpu_sim.fallback_warning().is_none(),
        "{:?}",
        gpu_sim.fallback_warning()
    );
    let mut cpu_sim = Simulation::new(model, h, substeps);
    let frames = 4;
    for _ in 0..frames {
        gpu_sim.step_frame();
        cpu_sim.step_frame();
    }
    assert!(gpu_sim.take_gpu_error().is_none());
    let (g, c) = (&gpu_sim.samples[0], &cpu_sim.samples[0]);
    assert_eq!(g.len(), frames);
    assert_eq!(c.len(), frames);
    let (mut worst_s, mut worst_force, mut worst_ring) = (0.0f64, 0.0f64, 0.0f64);
    for (f, (g, c)) in g.iter().zip(c).enumerate() {
        let (gr, cr) = (
            g.route.expect("a GPU route sample"),
            c.route.expect("a CPU route sample"),
        );
        println!(
            "frame {f}: tail s cpu {:.6} gpu {:.6}, com s cpu {:.6} gpu {:.6}, head s cpu {:.6} gpu {:.6} m, \
             peak wall force cpu {:.6} gpu {:.6} N",
            cr.tail_s, gr.tail_s, cr.com_s, gr.com_s, cr.head_s, gr.head_s, cr.peak_wall_force,
            gr.peak_wall_force
        );
        for (name, a, b) in [
            ("tail", gr.tail_s, cr.tail_s),
            ("com", gr.com_s, cr.com_s),
            ("head", gr.head_s, cr.head_s),
        ] {
            assert!(
                (a - b).abs() < 1e-3,
                "frame {f}: {name} s gpu {a} vs cpu {b}"
            );
            worst_s = worst_s.max((a - b).abs());
        }
        assert!(
            cr.head_s - cr.tail_s > 0.5,
            "frame {f}: a body length along the route"
        );
        let (a, b) = (gr.peak_wall_force as f64, cr.peak_wall_force as f64);
        assert!(b > 0.0, "frame {f}: the wall pushes");
        let rel = (a - b).abs() / b;
        worst_force = worst_force.max(rel);
        assert!(
            rel < 0.01,
            "frame {f}: peak wall force gpu {a} vs cpu {b} N"
        );
        // the frame-mean ring wall force: the device's sensor report, the
        // host's reduction of it
        let (a, b) = (
            gr.peak_ring_wall_force as f64,
            cr.peak_ring_wall_force as f64,
        );
        println!("frame {f}: peak ring wall force cpu {b:.6} gpu {a:.6} N");
        assert!(b > 0.0, "frame {f}: the wall holds a ring");
        let rel = (a - b).abs() / b;
        worst_ring = worst_ring.max(rel);
        assert!(
            rel < 0.01,
            "frame {f}: peak ring wall force gpu {a} vs cpu {b} N"
        );
    }
    println!(
        "worst arclength difference {worst_s:.3e} m, worst peak wall force difference {:.3e} %, \
         worst ring wall force difference {:.3e} %",
        100.0 * worst_force,
        100.0 * worst_ring
    );
}

/// `braidworm run elbow_90 --backend gpu` writes the route's progress
/// columns into `timeseries.csv`, measured on the GPU, as the CPU backend
/// does: lavapipe is slow, so a short run, one wave cycle with no warm-up
/// (wave speed 5 m/s: a period of 0.06 s, 6 frames), each column within
/// 1e-3 m of `--backend cpu`'s (measured: 7.5e-4 m at worst, the tail at
/// the sixth frame). The peak wall force is only printed
/// against the CPU's: it is one node's force, `m p / h^2` of a penetration
/// p of ~0.5 mm, and the fast wave drives the nodes' f32 and f64
/// trajectories apart quickly (measured on lavapipe: 0.4 % at the first
/// frame, 1.1 % at the second, 5.7 % at the third, 39 % at the fourth, as
/// a node strikes the wall; 0.3 % at most over 4 frames at the shipped
/// wave speed,
/// `a_route_simulation_runs_on_the_gpu_and_measures_its_progress`).
#[test]
fn a_gpu_route_run_writes_its_progress_columns() {
    if gpu().is_none() {
        return;
    }
    let run = |backend: &str| {
        let out = support::files::temp_dir(&format!("elbow-run-{backend}"));
        let out_s = out.display().to_string();
        support::cli::run_ok(support::cli::braidworm().args([
            "run",
            "elbow_90",
            "--backend",
            backend,
            "--set",
            "solver.warmup_cycles=0",
            "--set",
            "actuation.wave_speed=5",
            "--duration",
            "0.06",
            "--out",
            &out_s,
        ]));
        support::files::read_csv_numbers(&out.join("timeseries.csv"))
    };
    let (header, rows) = run("gpu");
    let (cpu_header, cpu_rows) = run("cpu");
    assert_eq!(rows.len(), cpu_rows.len());
    assert!(rows.len() >= 4, "{} rows", rows.len());
    let tail = support::files::column(&header, "tail_s_m");
    let com = support::files::column(&header, "com_s_m");
    let head = support::files::column(&header, "head_s_m");
    let force = support::files::column(&header, "peak_wall_force_n");
    for (row, cpu) in rows.iter().zip(&cpu_rows) {
        println!(
            "t {} s: tail {} com {} head {} m, peak wall force {} N (cpu {} {} {} m, {} N)",
            row[0],
            row[tail],
            row[com],
            row[head],
            row[force],
            cpu[tail],
            cpu[com],
            cpu[head],
            cpu[force]
        );
        assert!(row[tail] < row[com] && row[com] < row[head]);
        assert!(row[head] - row[tail] > 0.5 && row[head] - row[tail] < 0.8);
        assert!(row[force] > 0.0, "the wall holds it every frame");
        for name in ["tail_s_m", "com_s_m", "head_s_m"] {
            let (g, c) = (
                row[support::files::column(&header, name)],
                cpu[support::files::column(&cpu_header, name)],
            );
            assert!((g - c).abs() < 1e-3, "{name}: gpu {g} vs cpu {c}");
        }
    }
}
