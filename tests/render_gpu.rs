//! Rendering on a GPU adapter (lavapipe in CI): a golden image of a fixed
//! pose of a small mesh, frames that are not blank, hoop colours that follow
//! the actuators' state, a follow camera that keeps the robot centred, the
//! simulation's own node buffer drawn like a host upload, the pipe and the
//! grid of variants.
//!
//! Without an adapter every test prints "skipped: no GPU adapter" and
//! passes, unless `BRAIDWORM_REQUIRE_GPU=1` (then it fails). The golden
//! image is regenerated with `BRAIDWORM_REGENERATE_GOLDENS=1`; on a
//! mismatch `tests/golden/NAME-actual.png` and `NAME-difference.png` are
//! written next to it.

mod support;

use braidworm::builder::build_batch;
use braidworm::control::Control;
use braidworm::gpu::GpuContext;
use braidworm::model::Model;
use braidworm::render::camera::{CameraRig, Viewport};
use braidworm::render::png::{read_png, write_png};
use braidworm::render::scene::HoopState;
use braidworm::render::{
    hoop_states, rest_centre_of_mass, CameraKind, FrameInput, NodeSource, Pipe, Renderer, TileView,
};
use braidworm::scenario::Scenario;
use braidworm::sim::Simulation;
use braidworm::state::State;
use glam::DVec3;
use std::path::PathBuf;
use std::sync::Arc;
use support::gpu::{context, gpu};
use support::scenarios::{model_of, prototype};

/// Mean absolute difference per channel (of 255) a golden may differ by.
const GOLDEN_MEAN_TOLERANCE: f64 = 1.5;

/// Sum of |RGB| differences above which a pixel counts as changed.
const CHANGED: i32 = 30;

/// A small braided mesh: 8 strands per family, 12 cm across, 16 rings, 3 hoops.
fn small_mesh() -> Scenario {
    prototype(&[
        ("geometry.rest_radius", "0.06"),
        ("geometry.length", "0.2"),
        ("geometry.strands_per_family", "8"),
        ("actuation.actuators", "3"),
        ("material.strand_radius", "0.002"),
    ])
}

/// A fixed pose: the rest positions with a waist squeezed around the
/// middle ring (radius x 0.8 there, easing off over four rings).
fn squeezed_pose(model: &Model) -> Vec<[f32; 3]> {
    let robot = &model.robots[0];
    let mid_x = {
        let ring = &robot.rings[robot.rings.len() / 2];
        model.rest_position[ring[0] as usize][0]
    };
    let axis_z = {
        let nodes = &model.rest_position[robot.nodes()];
        nodes.iter().map(|p| p[2]).sum::<f32>() / nodes.len() as f32
    };
    let spacing = robot.cell.ring_spacing as f32;
    model
        .rest_position
        .iter()
        .map(|&[x, y, z]| {
            let u = ((x - mid_x) / (4.0 * spacing)).clamp(-1.0, 1.0);
            let squeeze = 1.0 - 0.2 * (1.0 - u * u);
            [x, y * squeeze, axis_z + (z - axis_z) * squeeze]
        })
        .collect()
}

fn tile(renderer: &Renderer, kind: CameraKind, origin: DVec3, com: DVec3) -> TileView {
    let (lo, hi) = renderer.scene().rest_box(0);
    let viewport = Viewport {
        x: 0,
        y: 0,
        width: renderer.width(),
        height: renderer.height(),
    };
    let rig = CameraRig::new(
        kind,
        40f64.to_radians(),
        viewport.aspect(),
        origin + lo,
        origin + hi,
        0.0,
    );
    TileView {
        robot: 0,
        viewport,
        camera: rig.camera(com),
    }
}

fn render(
    renderer: &mut Renderer,
    positions: &[[f32; 3]],
    origin: DVec3,
    hoops: &[HoopState],
    tile: TileView,
    pipe: Option<Pipe>,
) -> Vec<u8> {
    let origins = [origin.to_array()];
    match renderer.render(&FrameInput {
        nodes: NodeSource::Host(positions),
        origins: &origins,
        hoops,
        hoop_drive: &[],
        tiles: &[tile],
        pipe,
        routes: &[],
    }) {
        Ok(pixels) => pixels,
        Err(e) => panic!("render: {e}"),
    }
}

fn renderer(ctx: &Arc<GpuContext>, model: &Model, w: u32, h: u32) -> Renderer {
    match Renderer::new(ctx.clone(), model, w, h) {
        Ok(r) => r,
        Err(e) => panic!("renderer: {e}"),
    }
}

fn pixel_diff(a: &[u8], b: &[u8], i: usize) -> i32 {
    (0..3)
        .map(|k| (a[4 * i + k] as i32 - b[4 * i + k] as i32).abs())
        .sum()
}

/// Pixels where `with` differs from `without` (the robot's pixels).
fn mask(with: &[u8], without: &[u8]) -> Vec<bool> {
    (0..with.len() / 4)
        .map(|i| pixel_diff(with, without, i) > CHANGED)
        .collect()
}

fn centroid(mask: &[bool], width: u32) -> (f64, f64, usize) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for (i, &m) in mask.iter().enumerate() {
        if m {
            sx += (i as u32 % width) as f64;
            sy += (i as u32 / width) as f64;
            n += 1;
        }
    }
    (sx / n.max(1) as f64, sy / n.max(1) as f64, n)
}

/// Hue class of a pixel: dark red (contracting) or orange (expanding).
fn is_dark_red(p: &[u8]) -> bool {
    let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
    r > 60 && r > 3 * g && r > 3 * b && g < 60
}

fn is_orange(p: &[u8]) -> bool {
    let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
    r > 150 && g > 60 && g < r - 40 && b < g / 2
}

fn count(pixels: &[u8], class: fn(&[u8]) -> bool) -> usize {
    pixels.chunks_exact(4).filter(|p| class(p)).count()
}

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Compares `pixels` with `tests/golden/NAME.png` by mean absolute channel
/// difference; regenerates it with BRAIDWORM_REGENERATE_GOLDENS=1.
fn check_golden(name: &str, pixels: &[u8], width: u32, height: u32) {
    let dir = golden_dir();
    let golden = dir.join(format!("{name}.png"));
    if std::env::var("BRAIDWORM_REGENERATE_GOLDENS").as_deref() == Ok("1") {
        std::fs::create_dir_all(&dir).unwrap();
        write_png(&golden, pixels, width, height).unwrap();
        println!("regenerated {}", golden.display());
        return;
    }
    let expected = match read_png(&golden) {
        Ok(img) => img,
        Err(e) => panic!(
            "{e}: no golden image; create it with BRAIDWORM_REGENERATE_GOLDENS=1 cargo test --release --test render_gpu"
        ),
    };
    assert_eq!(
        expected.dimensions(),
        (width, height),
        "{name}: golden size differs"
    );
    let expected = expected.into_raw();
    let total: u64 = pixels
        .chunks_exact(4)
        .zip(expected.chunks_exact(4))
        .map(|(a, b)| {
            (0..3)
                .map(|k| (a[k] as i32 - b[k] as i32).unsigned_abs() as u64)
                .sum::<u64>()
        })
        .sum();
    let mean = total as f64 / (3.0 * (width * height) as f64);
    println!("{name}: mean difference {mean:.3} of 255 (tolerance {GOLDEN_MEAN_TOLERANCE})");
    if mean > GOLDEN_MEAN_TOLERANCE {
        let actual = dir.join(format!("{name}-actual.png"));
        let difference = dir.join(format!("{name}-difference.png"));
        write_png(&actual, pixels, width, height).unwrap();
        let diff: Vec<u8> = pixels
            .chunks_exact(4)
            .zip(expected.chunks_exact(4))
            .flat_map(|(a, b)| {
                let d = |k: usize| ((a[k] as i32 - b[k] as i32).unsigned_abs() * 4).min(255) as u8;
                [d(0), d(1), d(2), 255]
            })
            .collect();
        write_png(&difference, &diff, width, height).unwrap();
        panic!(
            "{name}: mean difference {mean:.3} > {GOLDEN_MEAN_TOLERANCE}; wrote {} and {}",
            actual.display(),
            difference.display()
        );
    }
}

#[test]
fn golden_image_of_a_fixed_pose_of_a_small_mesh() {
    let Some(ctx) = context() else { return };
    let m = model_of(&small_mesh());
    let (w, h) = (320, 200);
    let mut r = renderer(&ctx, &m, w, h);
    let pose = squeezed_pose(&m);
    let hoops = [
        HoopState::Expanding,
        HoopState::Contracting,
        HoopState::Slack,
    ];
    assert_eq!(hoops.len(), m.hoops.len());
    let origin = DVec3::new(3.0, -1.0, 0.0);
    let com = rest_centre_of_mass(&m, 0, origin.to_array());
    let t = tile(&r, CameraKind::Iso, origin, com);
    let pixels = render(&mut r, &pose, origin, &hoops, t, None);
    check_golden("small_mesh_iso", &pixels, w, h);
}

#[test]
fn a_frame_is_not_blank_the_robot_covers_a_plausible_fraction() {
    let Some(ctx) = context() else { return };
    let m = model_of(&prototype(&[]));
    let (w, h) = (320, 180);
    let mut r = renderer(&ctx, &m, w, h);
    let hoops = vec![HoopState::Slack; m.hoops.len()];
    let origin = DVec3::ZERO;
    let com = rest_centre_of_mass(&m, 0, [0.0; 3]);
    for kind in [
        CameraKind::Side,
        CameraKind::Iso,
        CameraKind::Top,
        CameraKind::Follow,
    ] {
        let t = tile(&r, kind, origin, com);
        let with = render(&mut r, &m.rest_position, origin, &hoops, t, None);
        // the same camera with the robot 1 km away: ground and sky alone
        let away = DVec3::new(1000.0, 0.0, 0.0);
        let without = render(&mut r, &m.rest_position, away, &hoops, t, None);
        let robot = mask(&with, &without);
        let fraction = robot.iter().filter(|&&b| b).count() as f64 / robot.len() as f64;
        println!(
            "{kind:?}: robot covers {:.1} % of the frame",
            100.0 * fraction
        );
        assert!(
            (0.04..0.7).contains(&fraction),
            "{kind:?}: the robot covers {fraction:.3} of the frame"
        );
        // and the background is not flat either: the ground and its grid show
        let distinct: std::collections::HashSet<[u8; 3]> = without
            .chunks_exact(4)
            .map(|p| [p[0] / 8, p[1] / 8, p[2] / 8])
            .collect();
        assert!(distinct.len() > 4, "{kind:?}: a flat background");
    }
}

#[test]
fn hoop_colours_follow_contraction_and_expansion() {
    let Some(ctx) = context() else { return };
    let m = model_of(&small_mesh());
    let (w, h) = (320, 200);
    let mut r = renderer(&ctx, &m, w, h);
    let com = rest_centre_of_mass(&m, 0, [0.0; 3]);
    let t = tile(&r, CameraKind::Side, DVec3::ZERO, com);
    let n = m.hoops.len();
    let contracted = render(
        &mut r,
        &squeezed_pose(&m),
        DVec3::ZERO,
        &vec![HoopState::Contracting; n],
        t,
        None,
    );
    let expanded = render(
        &mut r,
        &m.rest_position,
        DVec3::ZERO,
        &vec![HoopState::Expanding; n],
        t,
        None,
    );
    let (red_c, orange_c) = (
        count(&contracted, is_dark_red),
        count(&contracted, is_orange),
    );
    let (red_e, orange_e) = (count(&expanded, is_dark_red), count(&expanded, is_orange));
    println!("contracted: {red_c} dark red, {orange_c} orange; expanded: {red_e} dark red, {orange_e} orange");
    assert!(
        red_c > 200 && orange_c * 20 < red_c,
        "contracted hoops are dark red"
    );
    assert!(
        orange_e > 200 && red_e * 20 < orange_e,
        "expanded hoops are orange"
    );
    // slack hoops are neither
    let slack = render(
        &mut r,
        &m.rest_position,
        DVec3::ZERO,
        &vec![HoopState::Slack; n],
        t,
        None,
    );
    assert!(count(&slack, is_dark_red) * 10 < red_c && count(&slack, is_orange) * 10 < orange_e);

    // The states of a running wave: a hoop contracts while its activation
    // rises and expands while it falls; both appear during a cycle.
    let period = m.robots[0].params.wave.period();
    let mut seen = std::collections::HashSet::new();
    for i in 0..40 {
        let time = 3.0 * period + period * i as f64 / 40.0;
        let (_, activation) = Control::with_activation_at_time(&m, time);
        for (k, s) in hoop_states(&m, &activation, time).into_iter().enumerate() {
            let wave = &m.robots[0].params.wave;
            let z = m.hoops[k].axial_position as f64;
            let rise =
                wave.activation(z, time + 0.01 * period) - wave.activation(z, time - 0.01 * period);
            match s {
                HoopState::Contracting => assert!(rise > -1e-9, "hoop {k} at {time}: {rise}"),
                HoopState::Expanding => assert!(rise < 1e-9, "hoop {k} at {time}: {rise}"),
                HoopState::Slack => {
                    assert!(activation[k] < HoopState::SLACK_ACTIVATION)
                }
                HoopState::Failed => panic!("no hoop failed"),
            }
            if s != HoopState::Slack {
                // clearly rising or falling hoops get the matching state
                if rise > 0.01 {
                    assert_eq!(s, HoopState::Contracting, "hoop {k} at {time}");
                } else if rise < -0.01 {
                    assert_eq!(s, HoopState::Expanding, "hoop {k} at {time}");
                }
            }
            seen.insert(format!("{s:?}"));
        }
    }
    assert!(
        seen.contains("Contracting") && seen.contains("Expanding"),
        "{seen:?}"
    );
}

#[test]
fn the_follow_camera_keeps_the_robot_centred() {
    let Some(ctx) = context() else { return };
    let m = model_of(&prototype(&[]));
    let (w, h) = (320, 180);
    let mut r = renderer(&ctx, &m, w, h);
    let hoops = vec![HoopState::Slack; m.hoops.len()];
    let start = DVec3::ZERO;
    let start_com = rest_centre_of_mass(&m, 0, start.to_array());
    let side = tile(&r, CameraKind::Side, start, start_com);
    // the rig is built at the start and follows the centre of mass
    let follow_start = tile(&r, CameraKind::Follow, start, start_com);
    let (lo, hi) = r.scene().rest_box(0);
    let rig = CameraRig::new(
        CameraKind::Follow,
        40f64.to_radians(),
        follow_start.viewport.aspect(),
        start + lo,
        start + hi,
        0.0,
    );
    let follow_rig_tile = |origin: DVec3| TileView {
        camera: rig.camera(rest_centre_of_mass(&m, 0, origin.to_array())),
        ..follow_start
    };
    let far = DVec3::new(1000.0, 0.0, 0.0);
    let mut follow_centres = Vec::new();
    let mut side_centres = Vec::new();
    for dx in [0.0, 0.15, 0.3, 2.0] {
        let origin = DVec3::new(dx, 0.05 * dx, 0.0);
        let t = follow_rig_tile(origin);
        let with = render(&mut r, &m.rest_position, origin, &hoops, t, None);
        let without = render(&mut r, &m.rest_position, far, &hoops, t, None);
        let (cx, cy, n) = centroid(&mask(&with, &without), w);
        assert!(n > 500, "follow, dx = {dx}: the robot is in view ({n} px)");
        follow_centres.push((cx, cy));
        if dx <= 0.3 {
            let with = render(&mut r, &m.rest_position, origin, &hoops, side, None);
            let without = render(&mut r, &m.rest_position, far, &hoops, side, None);
            side_centres.push(centroid(&mask(&with, &without), w).0);
        }
    }
    println!("follow centroids {follow_centres:?}; side centroids x {side_centres:?}");
    for &(cx, cy) in &follow_centres {
        assert!(
            (cx - w as f64 / 2.0).abs() < 0.06 * w as f64,
            "follow: x {cx}"
        );
        assert!(
            (cy - h as f64 / 2.0).abs() < 0.12 * h as f64,
            "follow: y {cy}"
        );
    }
    // the fixed side view sees the robot move right
    assert!(
        side_centres[2] - side_centres[0] > 0.08 * w as f64,
        "{side_centres:?}"
    );
}

#[test]
fn the_simulations_node_buffer_draws_like_a_host_upload() {
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    let s = small_mesh();
    let m = model_of(&s);
    let mut sim = match Simulation::on_gpu(
        m.clone(),
        s.substep(),
        s.substeps_per_frame(),
        ctx.clone(),
        kernels,
    ) {
        Ok(sim) => sim,
        Err(e) => panic!("GPU simulation: {e}"),
    };
    if let Err(e) = sim.try_step_frames(30) {
        panic!("stepping: {e}");
    }
    let (w, h) = (240, 160);
    let mut r = renderer(&ctx, &m, w, h);
    let hoops = hoop_states(&m, &sim.state.hoop_activation, sim.time());
    let com = braidworm::render::centre_of_mass(&sim, 0);
    let t = tile(
        &r,
        CameraKind::Iso,
        DVec3::from_array(sim.state.origin[0]),
        com,
    );
    let Some(batch) = sim.gpu_batch() else {
        panic!("the simulation runs on the GPU")
    };
    let origins = sim.state.origin.clone();
    let from_device = match r.render(&FrameInput {
        nodes: NodeSource::Device(batch.node_buffer()),
        origins: &origins,
        hoops: &hoops,
        hoop_drive: &[],
        tiles: &[t],
        pipe: None,
        routes: &[],
    }) {
        Ok(p) => p,
        Err(e) => panic!("render from the device buffer: {e}"),
    };
    let mut state = State::at_rest(&m);
    if let Err(e) = batch.download_state(&mut state) {
        panic!("download: {e}");
    }
    let from_host = render(
        &mut r,
        &state.position,
        DVec3::from_array(state.origin[0]),
        &hoops,
        t,
        None,
    );
    let changed = (0..from_host.len() / 4)
        .filter(|&i| pixel_diff(&from_host, &from_device, i) > 3)
        .count();
    assert_eq!(
        changed, 0,
        "{changed} pixels differ between device and host positions"
    );
    // and the robot did move away from its rest pose
    let rest = render(&mut r, &m.rest_position, DVec3::ZERO, &hoops, t, None);
    assert_ne!(rest, from_host);
}

#[test]
fn a_pipe_is_drawn_around_the_robot() {
    let Some(ctx) = context() else { return };
    let m = model_of(&prototype(&[]));
    let (w, h) = (320, 180);
    let mut r = renderer(&ctx, &m, w, h);
    let hoops = vec![HoopState::Slack; m.hoops.len()];
    let com = rest_centre_of_mass(&m, 0, [0.0; 3]);
    let t = tile(&r, CameraKind::Iso, DVec3::ZERO, com);
    let without = render(&mut r, &m.rest_position, DVec3::ZERO, &hoops, t, None);
    let pipe = Pipe {
        point: DVec3::new(0.0, 0.0, 0.15),
        axis: DVec3::X,
        radius: 0.15,
        length: 4.0,
    };
    let with = render(&mut r, &m.rest_position, DVec3::ZERO, &hoops, t, Some(pipe));
    let changed = mask(&with, &without).iter().filter(|&&b| b).count();
    println!("the pipe changes {changed} pixels");
    assert!(changed as f64 > 0.1 * (w * h) as f64, "the pipe shows");
    // the robot inside stays visible: its strands' blue is still there
    let blue = |px: &[u8]| px[2] as i32 > px[0] as i32 + 25;
    let blue_with = with.chunks_exact(4).filter(|p| blue(p)).count();
    let blue_without = without.chunks_exact(4).filter(|p| blue(p)).count();
    assert!(
        blue_with * 2 > blue_without,
        "{blue_with} vs {blue_without}"
    );
}

#[test]
fn a_grid_of_variants_draws_each_robot_in_its_own_tile() {
    let Some((ctx, _)) = gpu() else {
        return;
    };
    let specs: Vec<_> = ["45", "60", "75"]
        .iter()
        .map(
            |a| match prototype(&[("geometry.alpha_deg", a)]).robot_spec() {
                Ok(s) => s,
                Err(e) => panic!("{e}"),
            },
        )
        .collect();
    let m = build_batch(&specs);
    let sim = Simulation::new(m, 1.25e-4, 80);
    let options = braidworm::render::RenderOptions {
        width: 480,
        height: 270,
        camera: CameraKind::Side,
        labels: vec!["alpha 45".into(), "alpha 60".into(), "alpha 75".into()],
        ..Default::default()
    };
    let mut animator = match braidworm::render::Animator::new(ctx, &sim, options) {
        Ok(a) => a,
        Err(e) => panic!("{e}"),
    };
    let frame = match animator.render(&sim) {
        Ok(f) => f,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(frame.tiles.len(), 3);
    let blue = |px: &[u8]| px[2] as i32 > px[0] as i32 + 25 && px[2] > 80;
    for tile in &frame.tiles {
        let v = tile.viewport;
        let mut n = 0;
        for y in v.y..v.y + v.height {
            for x in v.x..v.x + v.width {
                let i = 4 * (y * 480 + x) as usize;
                if blue(&frame.pixels[i..i + 4]) {
                    n += 1;
                }
            }
        }
        println!("tile of robot {} at {v:?}: {n} strand pixels", tile.robot);
        assert!(
            n as f64 > 0.02 * (v.width * v.height) as f64,
            "robot {} shows",
            tile.robot
        );
    }
    // each tile is labelled
    assert_eq!(
        frame
            .overlay
            .items
            .iter()
            .filter(|i| matches!(i, braidworm::render::overlay::OverlayItem::Text { .. }))
            .count(),
        3
    );
}

/// [`render`] with the hoops' command drives and the pipe routes' frame
/// origins (`FrameInput::hoop_drive`, `FrameInput::routes`).
#[allow(clippy::too_many_arguments)]
fn render_with(
    renderer: &mut Renderer,
    positions: &[[f32; 3]],
    origin: DVec3,
    hoops: &[HoopState],
    drives: &[f32],
    tile: TileView,
    routes: &[[f64; 3]],
) -> Vec<u8> {
    let origins = [origin.to_array()];
    match renderer.render(&FrameInput {
        nodes: NodeSource::Host(positions),
        origins: &origins,
        hoops,
        hoop_drive: drives,
        tiles: &[tile],
        pipe: None,
        routes,
    }) {
        Ok(pixels) => pixels,
        Err(e) => panic!("render: {e}"),
    }
}

/// Moves the rest pose of a robot in a horizontal route `ds` m along it:
/// each node keeps its offset from its nearest centreline point in the
/// route's local frame (along, left = z x tangent, up = z).
fn carried_along(route: &braidworm::route::Route, rest: &[[f32; 3]], ds: f64) -> Vec<[f32; 3]> {
    let left = |t: DVec3| DVec3::Z.cross(t).normalize();
    rest.iter()
        .map(|p| {
            let q = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            let n = route.nearest(q);
            let off = q - n.point;
            let (a, b, c) = (off.dot(n.tangent), off.dot(left(n.tangent)), off.z);
            let (point, t) = route.at(n.s + ds);
            (point + a * t + b * left(t) + c * DVec3::Z)
                .as_vec3()
                .to_array()
        })
        .collect()
}

fn mean_of(positions: &[[f32; 3]]) -> DVec3 {
    positions
        .iter()
        .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .sum::<DVec3>()
        / positions.len().max(1) as f64
}

/// Where `p` (world) falls in a `w` x `h` image of `camera`, pixels.
fn to_pixel(camera: &braidworm::render::Camera, w: u32, h: u32, p: DVec3) -> (f64, f64) {
    let c = camera.view_proj(w as f64 / h as f64, DVec3::ZERO) * p.as_vec3().extend(1.0);
    let ndc = c.truncate() / c.w;
    (
        (0.5 + 0.5 * ndc.x as f64) * w as f64,
        (0.5 - 0.5 * ndc.y as f64) * h as f64,
    )
}

/// elbow_90's route is drawn as a tube: it covers much of the frame (the
/// robot alone, the same frame without `routes`, differs from it), it
/// shows beyond the robot's head where the bend is, and the robot inside
/// stays visible.
#[test]
fn a_pipe_route_is_drawn_as_a_tube_around_the_bend() {
    let Some(ctx) = context() else { return };
    let Some(s) = Scenario::embedded("elbow_90") else {
        panic!("elbow_90 is embedded")
    };
    let m = model_of(&s);
    let (w, h) = (320, 180);
    let mut r = renderer(&ctx, &m, w, h);
    assert!(r.has_route(0), "elbow_90's robot is in a route");
    let state = State::at_rest(&m);
    let origin = DVec3::from_array(state.origin[0]);
    let hoops = vec![HoopState::Slack; m.hoops.len()];
    let com = rest_centre_of_mass(&m, 0, origin.to_array());
    let t = tile(&r, CameraKind::Iso, origin, com);
    let routes = state.frame_origin.clone();
    let bare = render_with(&mut r, &state.position, origin, &hoops, &[], t, &[]);
    let tube = render_with(&mut r, &state.position, origin, &hoops, &[], t, &routes);
    let changed = mask(&tube, &bare);
    let n = changed.iter().filter(|&&b| b).count();
    // the columns right of the head's projection: the pipe toward the bend
    let head = m.robots[0]
        .nodes()
        .map(|i| m.rest_position[i])
        .fold(f32::MIN, |x, p| x.max(p[0]));
    let (hx, _) = to_pixel(&t.camera, w, h, origin + DVec3::new(head as f64, 0.0, 0.15));
    let ahead = changed
        .iter()
        .enumerate()
        .filter(|(i, &b)| b && (*i as u32 % w) as f64 > hx + 4.0)
        .count();
    println!(
        "the tube changes {n} of {} pixels, {ahead} ahead of the head (x > {hx:.0})",
        w * h
    );
    assert!(n as f64 > 0.25 * (w * h) as f64, "the tube shows: {n} px");
    assert!(ahead > 1000, "the tube goes on past the head: {ahead} px");
    let blue = |px: &[u8]| px[2] as i32 > px[0] as i32 + 25;
    let blue_tube = tube.chunks_exact(4).filter(|p| blue(p)).count();
    let blue_bare = bare.chunks_exact(4).filter(|p| blue(p)).count();
    println!("strand-blue pixels: {blue_tube} in the tube, {blue_bare} without it");
    assert!(
        blue_tube * 2 > blue_bare,
        "the robot stays visible: {blue_tube} vs {blue_bare}"
    );
}

/// After the robot has been carried through elbow_90's bend (its centre of
/// mass at the bend's end, the body turned 90 degrees), the follow-route
/// camera still has it in the middle of the frame, seen from the side as
/// at the start (its tail-to-head line points the same way in the image),
/// while the plain follow camera sees it turned away.
#[test]
fn the_follow_route_camera_keeps_the_robot_in_view_through_a_bend() {
    let Some(ctx) = context() else { return };
    let Some(s) = Scenario::embedded("elbow_90") else {
        panic!("elbow_90 is embedded")
    };
    let m = model_of(&s);
    let (w, h) = (320, 180);
    let mut r = renderer(&ctx, &m, w, h);
    let state = State::at_rest(&m);
    let origin = DVec3::from_array(state.origin[0]);
    let frame_origin = DVec3::from_array(state.frame_origin[0]);
    let Some(route) = m.robots[0].params.route.clone() else {
        panic!("elbow_90 has a route")
    };
    let hoops = vec![HoopState::Slack; m.hoops.len()];
    let (lo, hi) = r.scene().rest_box(0);
    let viewport = Viewport {
        x: 0,
        y: 0,
        width: w,
        height: h,
    };
    let rig = |kind: CameraKind| {
        CameraRig::new(
            kind,
            40f64.to_radians(),
            viewport.aspect(),
            origin + lo,
            origin + hi,
            0.0,
        )
        .with_route(braidworm::render::RouteFollow {
            route: route.clone(),
            frame_origin,
            window: m.robots[0].cell.body_length,
        })
    };
    let (route_rig, follow_rig) = (rig(CameraKind::FollowRoute), rig(CameraKind::Follow));
    let rest_com = mean_of(&state.position) + origin - frame_origin;
    let bend = route.sections[1];
    // the centre of mass from where it rests to the end of the bend
    let ds = bend.s_end - route.nearest(rest_com).s;
    let moved = carried_along(&route, &state.position, ds);
    let far = DVec3::new(1000.0, 0.0, 0.0);
    let routes = state.frame_origin.clone();
    let nodes = m.robots[0].nodes();
    let ring_mean = |pos: &[[f32; 3]], ring: &[u32]| {
        ring.iter()
            .map(|&i| {
                let p = pos[i as usize];
                DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
            })
            .sum::<DVec3>()
            / ring.len() as f64
    };
    let rings = &m.robots[0].rings;
    let (tail_ring, head_ring) = (&rings[0], &rings[rings.len() - 1]);
    let mut direction = Vec::new();
    for (name, positions, rig) in [
        ("rest, follow-route", &state.position, &route_rig),
        ("bend end, follow-route", &moved, &route_rig),
        ("bend end, follow", &moved, &follow_rig),
    ] {
        let com = origin + mean_of(&positions[nodes.clone()]);
        let t = TileView {
            robot: 0,
            viewport,
            camera: rig.camera(com),
        };
        let with = render_with(&mut r, positions, origin, &hoops, &[], t, &routes);
        let without = render_with(&mut r, positions, far, &hoops, &[], t, &routes);
        let robot = mask(&with, &without);
        let (cx, cy, n) = centroid(&robot, w);
        let (tx, ty) = to_pixel(&t.camera, w, h, origin + ring_mean(positions, tail_ring));
        let (hx, hy) = to_pixel(&t.camera, w, h, origin + ring_mean(positions, head_ring));
        let angle = (hy - ty).atan2(hx - tx).to_degrees();
        let length = (hx - tx).hypot(hy - ty);
        println!(
            "{name}: robot {n} px, centroid ({cx:.0}, {cy:.0}); tail to head {length:.0} px at \
             {angle:.0} deg"
        );
        if name.contains("follow-route") {
            assert!(n > 3000, "{name}: the robot is in view ({n} px)");
            assert!(
                (cx - w as f64 / 2.0).abs() < 0.1 * w as f64,
                "{name}: x {cx}"
            );
            assert!(
                (cy - h as f64 / 2.0).abs() < 0.15 * h as f64,
                "{name}: y {cy}"
            );
            if name.starts_with("bend end") {
                let png = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
                    .join("render_gpu-follow-route-bend-end.png");
                let _ = write_png(&png, &with, w, h);
                println!("wrote {}", png.display());
            }
        }
        direction.push((angle, length));
    }
    // seen from the side through the bend as at the start
    assert!(
        (direction[1].0 - direction[0].0).abs() < 10.0,
        "follow-route turns with the route: {direction:?}"
    );
    assert!(
        direction[1].1 > 0.8 * direction[0].1,
        "follow-route sees the body at its length: {direction:?}"
    );
    // the plain follow view sees the turned body at another angle or foreshortened
    assert!(
        (direction[2].0 - direction[0].0).abs() > 20.0 || direction[2].1 < 0.7 * direction[0].1,
        "follow does not turn: {direction:?}"
    );
}

/// A prototype turning with two-sector hoops (`control.turn = 0.5`: the
/// right sectors' wave gain 0.5, docs/control.md) has its sectors drawn in
/// two colours: with every actuator contracting, the commands' drives
/// change only pixels on the robot's right (-y, the lower half of the top
/// view) and make them paler, while the left sectors keep the full colour.
#[test]
fn a_turning_robots_left_and_right_sectors_get_different_colours() {
    let Some(ctx) = context() else { return };
    let s = prototype(&[("control.sectors", "2"), ("control.turn", "0.5")]);
    let m = model_of(&s);
    let mut sim = Simulation::new(m.clone(), 1.25e-4, 80);
    sim.step_frame();
    let drives = braidworm::render::hoop_drives(&m, &sim.state.hoop_command);
    let (mut left, mut right) = (0, 0);
    for (k, hoop) in m.hoops.iter().enumerate() {
        if hoop.lateral > 0.0 {
            assert!(
                (drives[k] - 1.0).abs() < 1e-6,
                "left sector {k}: {}",
                drives[k]
            );
            left += 1;
        } else if hoop.lateral < 0.0 {
            assert!(
                (drives[k] - 0.5).abs() < 1e-6,
                "right sector {k}: {}",
                drives[k]
            );
            right += 1;
        }
    }
    assert!(
        left > 0 && left == right,
        "{left} left and {right} right sectors"
    );
    let (w, h) = (320, 180);
    let mut r = renderer(&ctx, &m, w, h);
    let hoops = vec![HoopState::Contracting; m.hoops.len()];
    let com = rest_centre_of_mass(&m, 0, [0.0; 3]);
    let t = tile(&r, CameraKind::Top, DVec3::ZERO, com);
    let full = render_with(&mut r, &m.rest_position, DVec3::ZERO, &hoops, &[], t, &[]);
    let commanded = render_with(
        &mut r,
        &m.rest_position,
        DVec3::ZERO,
        &hoops,
        &drives,
        t,
        &[],
    );
    let _ = write_png(
        &std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render_gpu-sectors-turn.png"),
        &commanded,
        w,
        h,
    );
    let (_, axis_row) = to_pixel(&t.camera, w, h, com);
    let changed = mask(&commanded, &full);
    let (mut upper, mut lower) = (0usize, 0usize);
    let (mut red_full, mut red_commanded) = (0i64, 0i64);
    for (i, _) in changed.iter().enumerate().filter(|(_, &b)| b) {
        // the sectors meet at the ring's top crossing, over the axis: a
        // band of rows around it counts for neither side
        let row = (i as u32 / w) as f64;
        if row < axis_row - 0.06 * h as f64 {
            upper += 1;
        } else if row > axis_row + 0.06 * h as f64 {
            lower += 1;
        }
        let redness = |p: &[u8]| p[4 * i] as i64 - p[4 * i + 1] as i64;
        red_full += redness(&full);
        red_commanded += redness(&commanded);
    }
    let dark_red = |p: &[u8]| count(p, is_dark_red);
    println!(
        "changed pixels: {upper} left (upper half), {lower} right (lower half); red - green \
         summed {red_full} full, {red_commanded} commanded; dark red pixels {} full, {} commanded",
        dark_red(&full),
        dark_red(&commanded)
    );
    assert!(lower > 300, "the right sectors change colour: {lower} px");
    assert!(
        upper * 10 < lower,
        "the left sectors keep theirs: {upper} vs {lower} px"
    );
    assert!(red_commanded < red_full, "the right sectors are paler");
    assert!(
        dark_red(&commanded) > dark_red(&full) / 4,
        "the left sectors stay dark red"
    );
}
