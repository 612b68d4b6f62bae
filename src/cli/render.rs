//! `braidworm render`: simulate a scenario and write PNG frames of it (and,
//! with `--video`, an MP4 through ffmpeg or an animated GIF).
//!
//! Everything the user gives is checked first (sizes, rates, camera, output
//! folder and video file, scenario, overrides and variants); only then is
//! the device opened and the robot simulated. Frame k shows the simulation
//! at the first frame boundary at or after k / fps seconds (the overlay
//! prints the exact time).

use super::run::{load_scenario, parse_overrides, BackendArg};
use super::UsageError;
use anyhow::Context;
use braidworm::builder::build_batch;
use braidworm::gpu::GpuContext;
use braidworm::output::ensure_dir;
use braidworm::render::png::frame_name;
use braidworm::render::sink::{FrameJob, FrameSink};
use braidworm::render::video::{check_video_path, VideoWriter};
use braidworm::render::{
    check_parent_writable, Animator, CameraKind, Pipe, RenderError, RenderOptions,
};
use braidworm::scenario::Scenario;
use braidworm::sim::Device;
use clap::Args;
use glam::DVec3;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Largest accepted image side, pixels.
pub const MAX_SIDE: u32 = 8192;

/// Most variants `--grid` draws in one frame.
pub const MAX_GRID: usize = 16;

/// The built-in comparison of `--grid` without `--variant`.
pub const DEFAULT_GRID: [&str; 3] = [
    "geometry.alpha_deg=45",
    "geometry.alpha_deg=60",
    "geometry.alpha_deg=75",
];

/// Render a scenario to PNG frames (and a video) of the peristaltic wave.
///
/// Writes DIR/frame_00000.png, frame_00001.png, ... (round(duration x fps)
/// frames, frame k at simulated time k / fps). Strands are blue tubes
/// (the two helix families in two shades), crossings light spheres, hoop
/// actuators rings coloured by state as in the paper's Fig. 5: dark red
/// contracting, orange expanding, grey slack, dark grey failed. The ground
/// has a metric grid (10 cm and 1 m lines for the prototype).
///
/// --grid draws several variants of the scenario side by side in one frame,
/// one tile each, all at the same scale, each labelled with its overrides.
/// The variants are the --variant lists (each `KEY=VALUE[;KEY=VALUE...]`,
/// applied on top of the scenario and the --set overrides; --variant
/// implies --grid), or without any --variant the built-in comparison of
/// the braid angle: geometry.alpha_deg = 45, 60 and 75. All variants are
/// simulated together as one batch.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scenario TOML file, or the name of an embedded scenario
    /// (`braidworm scenarios` lists them; default: the embedded prototype).
    pub scenario: Option<PathBuf>,
    /// Output folder for the frames (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Frames per second of simulated time.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub fps: f64,
    /// Simulated duration in s (default: the scenario's `solver.duration`).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// The view: side, iso, top, follow (tracks the centre of mass), or
    /// follow-route (for a scenario with a pipe route: the follow view
    /// turned with the route at the robot's arclength, so a bend stays in
    /// view).
    #[arg(long, default_value = "iso", value_parser = parse_camera)]
    pub camera: CameraKind,
    /// Image width, pixels.
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub width: u32,
    /// Image height, pixels.
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub height: u32,
    /// Vertical field of view, degrees.
    #[arg(
        long = "fov-deg",
        default_value_t = 40.0,
        allow_negative_numbers = true
    )]
    pub fov_deg: f64,
    /// Draw time, speed over the last cycle, grid spacing and the hoop
    /// colour legend over each frame.
    #[arg(long)]
    pub overlay: bool,
    /// Also write a video: FILE.mp4 (needs ffmpeg on PATH) or FILE.gif.
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Write only the video, no PNG frames (needs --video).
    #[arg(long)]
    pub no_frames: bool,
    /// Draw several variants side by side in one frame, one tile each, all
    /// at the same scale, each labelled with its overrides (default: the
    /// braid angle geometry.alpha_deg = 45, 60, 75).
    ///
    /// The variants are the --variant lists, applied on top of the
    /// scenario and the --set overrides; without any --variant, the
    /// built-in comparison of alpha. All variants are simulated together as
    /// one batch (they must share solver.substep and solver.frame_dt); at
    /// most 16.
    #[arg(long)]
    pub grid: bool,
    /// One variant of --grid: `KEY=VALUE[;KEY=VALUE...]` (repeatable; implies --grid).
    #[arg(long = "variant", value_name = "KEY=VALUE[;...]")]
    pub variants: Vec<String>,
    /// Override a scenario value by its dotted key, e.g.
    /// `--set geometry.alpha_deg=45` (repeatable; applies to every variant).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Draw a straight pipe of this inner radius (m) around the robot: its
    /// axis along x at height RADIUS, so its floor is the ground z = 0.
    /// A scenario with a `[pipe]` (water_main.toml) draws its own, and one
    /// with a pipe route (elbow_90) the route's wall as a tube.
    #[arg(long, value_name = "RADIUS", allow_negative_numbers = true)]
    pub pipe: Option<f64>,
    /// Draw no pipe: neither the scenario's straight pipe nor its pipe
    /// route's wall (the robot alone, e.g. to compare).
    #[arg(long, conflicts_with = "pipe")]
    pub no_pipe: bool,
    /// Backend of the simulation: `gpu` (wgpu compute on the rendering
    /// device; the renderer binds its node buffer), `cpu` (the reference
    /// solver; positions uploaded each frame), or `auto` (a hardware GPU
    /// when there is one, else the CPU: on a software adapter such as
    /// lavapipe the CPU reference is faster; WGPU_ADAPTER_NAME forces it).
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Worker threads for the CPU backend (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

fn parse_camera(s: &str) -> Result<CameraKind, String> {
    s.parse()
}

fn usage(message: impl Into<String>) -> anyhow::Error {
    UsageError(message.into()).into()
}

/// A render error as the CLI reports it (bad requests exit with code 2).
fn render_error(e: RenderError) -> anyhow::Error {
    match e {
        RenderError::Usage(m) => usage(m),
        other => other.into(),
    }
}

/// The scenarios of the render: one, or the variants of `--grid` with their labels.
fn scenarios(args: &RenderArgs) -> anyhow::Result<Vec<(Scenario, String)>> {
    if !args.grid && args.variants.is_empty() {
        let s = load_scenario(args.scenario.as_deref(), &args.overrides)?;
        return Ok(vec![(s, String::new())]);
    }
    let lists: Vec<String> = if args.variants.is_empty() {
        DEFAULT_GRID.iter().map(|s| s.to_string()).collect()
    } else {
        args.variants.clone()
    };
    if lists.len() > MAX_GRID {
        return Err(usage(format!(
            "--variant given {} times: --grid draws at most {MAX_GRID} variants in one frame",
            lists.len()
        )));
    }
    let mut out = Vec::with_capacity(lists.len());
    for list in &lists {
        let sets: Vec<String> = list
            .split(';')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        if sets.is_empty() {
            return Err(usage(format!(
                "--variant {list:?}: expected KEY=VALUE[;KEY=VALUE...]"
            )));
        }
        parse_overrides(&sets)?;
        let mut all = args.overrides.clone();
        all.extend(sets.iter().cloned());
        let scenario = load_scenario(args.scenario.as_deref(), &all)
            .with_context(|| format!("variant {list}"))?;
        out.push((scenario, sets.join(", ")));
    }
    Ok(out)
}

/// Runs `braidworm render`.
pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    // ---- check everything the user gave, before any simulation ----
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 240.0) {
        return Err(usage(format!(
            "--fps {}: must be in (0, 240] frames per second",
            args.fps
        )));
    }
    if !(args.fov_deg.is_finite() && args.fov_deg >= 1.0 && args.fov_deg <= 170.0) {
        return Err(usage(format!(
            "--fov-deg {}: must be in [1, 170] degrees",
            args.fov_deg
        )));
    }
    if let Some(r) = args.pipe {
        if !(r.is_finite() && r > 0.0 && r <= 100.0) {
            return Err(usage(format!(
                "--pipe {r}: the radius must be in (0, 100] m"
            )));
        }
    }
    if args.no_frames && args.video.is_none() {
        return Err(usage("--no-frames writes nothing without --video FILE"));
    }
    let mut variants = scenarios(&args)?;
    if args.camera == CameraKind::FollowRoute {
        if let Some((s, _)) = variants
            .iter()
            .find(|(s, _)| !s.pipe.as_ref().is_some_and(|p| p.is_route()))
        {
            return Err(usage(format!(
                "--camera follow-route: scenario {:?} has no pipe route ([[pipe.route]] or \
                 pipe.start, e.g. elbow_90); for it use one of side, iso, top, follow",
                s.name
            )));
        }
    }
    let duration = match args.duration {
        Some(d) => {
            if !(d.is_finite() && d > 0.0 && d <= 1e5) {
                return Err(usage(format!("--duration {d}: must be in (0, 1e5] s")));
            }
            for (s, _) in &mut variants {
                s.solver.duration = d;
            }
            d
        }
        None => variants[0].0.solver.duration,
    };
    let frames = (duration * args.fps).round();
    if !(1.0..=1e6).contains(&frames) {
        return Err(usage(format!(
            "--duration {duration} s at --fps {} gives {frames} frames: need 1 to 1000000",
            args.fps
        )));
    }
    let frames = frames as u64;
    // the variants run as one batch at one substep: the finest that any
    // "auto" variant needs (finer is as accurate), else the explicit one
    let frame_dt = variants[0].0.solver.frame_dt;
    let (h, substeps) = braidworm::scenario::batch_substep(variants.iter().map(|(s, _)| s))
        .map_err(|i| {
            usage(format!(
                "variant {}: every variant of --grid must share solver.substep and \
                 solver.frame_dt (they are simulated as one batch)",
                variants[i].1
            ))
        })?;
    // every check before the output folder is made, so a refused run
    // leaves nothing (a video inside --out is checked once it exists)
    let inside_out =
        |path: &std::path::Path| path.parent().is_some_and(|p| p.starts_with(&args.out));
    let video_format = match &args.video {
        Some(path) => {
            let format = check_video_path(path).map_err(render_error)?;
            if !inside_out(path) {
                check_parent_writable(path).map_err(|e| usage(format!("--video: {e}")))?;
            }
            Some(format)
        }
        None => None,
    };
    ensure_dir(&args.out).map_err(|e| usage(format!("--out: {e}")))?;
    if let Some(path) = &args.video {
        check_parent_writable(path).map_err(|e| usage(format!("--video: {e}")))?;
    }
    let specs = variants
        .iter()
        .map(|(s, _)| s.robot_spec())
        .collect::<Result<Vec<_>, _>>()?;
    let labels: Vec<String> = variants.iter().map(|(_, l)| l.clone()).collect();
    let name = match variants[0].0.name.as_str() {
        "" => "scenario".to_string(),
        n => n.to_string(),
    };

    // ---- the device, the batch, the simulation ----
    let ctx = Arc::new(GpuContext::new().context(
        "rendering needs a GPU adapter (a software one will do: Mesa's lavapipe, \
         `apt-get install mesa-vulkan-drivers`)",
    )?);
    let max = ctx.limits.max_texture_dimension_2d;
    if args.width > max || args.height > max {
        return Err(usage(format!(
            "--width {} --height {}: this device draws images of at most {max} x {max} pixels",
            args.width, args.height
        )));
    }
    let model = build_batch(&specs);
    let robots = model.robots.len();
    // the simulation's backend, by the one rule of sim::Device, on the
    // renderer's device (so a GPU simulation draws from its own buffer)
    let device = Device::on_context(ctx.clone(), args.backend.into())?;
    if let (Some(warning), BackendArg::Auto) = (device.fallback_warning(), args.backend) {
        if device.gpu_pair().is_none() && ctx.info.device_type != wgpu::DeviceType::Cpu {
            eprintln!("warning: {warning}");
        }
    }
    let mut sim = device.simulation(model, h, substeps)?;
    sim.threads = args.threads;
    // --pipe, else the scenario's own straight pipe (the first variant's;
    // a pipe route is not drawn yet: no straight pipe stands in for it)
    // (a route's wall is drawn by the renderer from the model's route, as
    // a tube: render::tube)
    let scenario_pipe = variants
        .iter()
        .find_map(|(s, _)| s.pipe.as_ref().filter(|p| !p.is_route()).map(|p| p.radius))
        .filter(|_| !args.no_pipe);
    let pipe = args.pipe.or(scenario_pipe).map(|radius| {
        let length = variants
            .iter()
            .map(|(s, _)| s.body_length())
            .fold(0.0f64, f64::max);
        Pipe {
            point: DVec3::new(0.0, 0.0, radius),
            axis: DVec3::X,
            radius,
            length: 6.0 * length.max(radius) + 2.0,
        }
    });
    let options = RenderOptions {
        width: args.width,
        height: args.height,
        camera: args.camera,
        fov_deg: args.fov_deg,
        overlay: args.overlay,
        pipe,
        routes: !args.no_pipe,
        labels,
        duration,
    };
    let mut animator = Animator::new(ctx.clone(), &sim, options).map_err(render_error)?;
    let video = match (&args.video, video_format) {
        (Some(path), Some(_)) => Some(
            VideoWriter::create(path, args.width, args.height, args.fps).map_err(render_error)?,
        ),
        _ => None,
    };
    let frames_dir = (!args.no_frames).then_some(args.out.as_path());
    let mut sink = FrameSink::start(frames_dir, video, args.width, args.height)?;

    // ---- the frames ----
    let started = Instant::now();
    let mut simulating = Duration::ZERO;
    let mut rendering = Duration::ZERO;
    let mut sim_frames = 0u64;
    let mut warned = false;
    let mut last_time = 0.0;
    let bar = super::progress::simulated("render", duration);
    for k in 0..frames {
        let t = k as f64 / args.fps;
        // the first frame boundary at or after t
        let wanted = ((t / frame_dt) - 1e-9).ceil().max(0.0) as u64;
        if wanted > sim_frames {
            let begun = Instant::now();
            sim.try_step_frames(wanted - sim_frames)?;
            simulating += begun.elapsed();
            sim_frames = wanted;
        }
        if !warned && sim.failed.iter().any(|&f| f) {
            bar.suspend(|| {
                eprintln!(
                    "warning: a robot failed its health check at t = {:.3} s (see `braidworm \
                     run`); rendering goes on",
                    sim.time()
                )
            });
            warned = true;
        }
        let begun = Instant::now();
        let frame = animator.render(&sim).map_err(render_error)?;
        rendering += begun.elapsed();
        last_time = frame.time;
        sink.send(FrameJob {
            index: k,
            pixels: frame.pixels,
            overlay: frame.overlay,
        })?;
        super::progress::set_time(&bar, last_time, duration);
    }
    bar.set_message("encoding the last frames".to_string());
    let stats = sink.finish()?;
    bar.finish_and_clear();
    let wall = started.elapsed();

    // ---- report ----
    let secs = |d: Duration| d.as_secs_f64();
    let per_s = |n: u64, d: Duration| n as f64 / secs(d).max(1e-9);
    outln!(
        "braidworm render: {name}{}, {frames} frames of {} x {} ({} camera, {}x MSAA), \
         t = 0 to {last_time:.2} s",
        if robots > 1 {
            format!(" ({robots} variants)")
        } else {
            String::new()
        },
        args.width,
        args.height,
        args.camera.name(),
        animator.renderer().samples(),
    );
    outln!(
        "  simulation     {:.2} s simulated in {:.2} s wall ({} backend: {})",
        sim.time(),
        secs(simulating),
        sim.backend_name(),
        sim.device()
    );
    outln!(
        "  render         {:.2} s for {frames} frames = {:.1} fps (draw + read-back, render thread)",
        secs(rendering),
        per_s(frames, rendering)
    );
    outln!(
        "  encode         {:.2} s busy = {:.1} fps (overlay, PNG{}, worker thread)",
        secs(stats.busy),
        per_s(stats.frames, stats.busy),
        match video_format {
            Some(braidworm::render::video::VideoFormat::Mp4) => " and MP4 pipe",
            Some(braidworm::render::video::VideoFormat::Gif) => " and GIF",
            None => "",
        }
    );
    let pipeline = wall.saturating_sub(simulating);
    outln!(
        "  render+encode  {:.2} s wall without the simulation = {:.1} fps",
        secs(pipeline),
        per_s(frames, pipeline)
    );
    if !args.no_frames {
        outln!(
            "wrote {}/{} .. {}",
            args.out.display(),
            frame_name(0),
            frame_name(frames - 1)
        );
    }
    if let Some(path) = &args.video {
        outln!("wrote {}", path.display());
    }
    Ok(())
}
