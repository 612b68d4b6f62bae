//! Headless rendering of a batch (issue 5): PNG frames and a video of the
//! peristaltic wave, drawn by wgpu without a window, straight from the
//! simulation's node buffer.
//!
//! **What is drawn.** Every strand segment (the stretch constraints' node
//! pairs) as a shaded tube with round ends, the two helix families in two
//! shades of blue; every crossing as a small sphere (both drawn as
//! camera-facing ribbons and billboards shaded as the round shapes,
//! [`mesh`], which llvmpipe draws several times faster than tessellated
//! tubes); every hoop actuator as a thicker
//! ring coloured by its state as in the paper's Fig. 5: dark red while the
//! cable contracts (activation rising), orange while it expands (falling),
//! grey when slack (activation ~ 0) and dark grey when failed. Every
//! actuator is coloured on its own: with `control.sectors` = 2 or 4 each
//! sector of a hoop (docs/control.md) is, and its colour is paled toward the
//! slack grey by how far its command reaches ([`hoop_drives`]:
//! `activation + wave_gain`, 1 for the cam), so a turning robot's weaker
//! sectors (`control.turn`) show paler than the others (the legend's
//! "paler: weaker command" entry appears then). The ground
//! z = 0 is a plane with a metric grid (minor lines a power of ten near a
//! third of the body length, 10 cm for the prototype, and major lines ten
//! times that), fogged into the sky with distance; a directional light casts
//! shadows (a shadow map per tile) so lift-off shows. A pipe given by its
//! axis and radius ([`Pipe`]) is drawn cut-away: the inside of its far wall
//! opaque with rings and lines, its near wall as faint glass. A robot in a
//! pipe route (`[[pipe.route]]`, elbow_90) has the route's wall drawn the
//! same way as a tessellated tube ([`tube`]) following the centreline
//! through its arcs, helices and tapers, with two body lengths of its
//! straight continuation beyond each end ([`RenderOptions::routes`];
//! `braidworm render --no-pipe` leaves every pipe out). Colour is
//! rendered with 4x MSAA and depth, resolved and read back
//! ([`target`]).
//!
//! **Where positions come from.** With the GPU backend the vertex shaders
//! bind the simulation's own `nodes` storage buffer
//! ([`crate::gpu::GpuBatch::node_buffer`]) on the simulation's device: no
//! per-frame copy of the mesh. With the CPU backend the host positions are
//! uploaded into the renderer's own buffer of the same layout each frame.
//! Each robot's f64 world origin enters as a per-tile offset relative to a
//! whole-metre reference point near the camera, so f32 stays precise
//! however far the robot crawls.
//!
//! **Cameras** ([`camera`]): `side`, `iso`, `top` (fixed, framing the
//! region the robot is expected to crawl over at its analytic ideal speed)
//! and `follow` (tracks the centre of mass, its view fixed in the world),
//! and for a robot in a pipe route `follow-route`: the `follow` view's
//! angles and distance taken in the route's local frame at the centre of
//! mass' arclength (forward along the centreline's chord over a body
//! length, left = up x forward), aimed at the centreline there, so the
//! robot is seen from beside and behind as the route bends (`follow` keeps
//! looking along +y and sees it end-on after a 90 deg elbow). **Grid**: a batch of several
//! robots is drawn as tiles of one frame, one robot per tile, all at the
//! same camera distance, each labelled ([`RenderOptions::labels`]).
//!
//! **Output.** [`sink::FrameSink`] encodes on a worker thread (bounded
//! channel): overlay ([`overlay`]: time, speed over the last cycle (along
//! the route for a robot in a pipe route, [`recent_route_speed`]), grid
//! spacing, hoop legend, tile labels), `frame_00000.png`, ... ([`png`]) and
//! the video ([`video`]: MP4 through `ffmpeg`'s stdin, or an animated GIF).

pub mod camera;
mod frame;
pub mod mesh;
pub mod overlay;
pub mod pipeline;
pub mod png;
mod renderer;
pub mod scene;
pub mod sink;
pub mod target;
pub mod tube;
pub mod video;

pub use camera::{Camera, CameraKind, CameraRig, RouteFollow, Viewport};
pub use frame::{FrameInput, NodeSource, Pipe, TileView};
pub use renderer::{grid_spacing, Renderer};
pub use scene::HoopState;

use crate::controller::HoopCommand;
use crate::gpu::{GpuContext, GpuError};
use crate::metrics::FrameSample;
use crate::model::Model;
use crate::sim::Simulation;
use glam::DVec3;
use overlay::{Overlay, OverlayItem};
use std::path::Path;
use std::sync::Arc;

/// Errors of rendering and encoding.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The device failed, or the frame's input does not fit the renderer.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// An encoder failed.
    #[error("encoding {what}: {message}")]
    Encode {
        /// PNG, GIF, a frame.
        what: String,
        /// Why.
        message: String,
    },
    /// ffmpeg could not be started or failed.
    #[error("{0}")]
    Ffmpeg(String),
    /// A bad request by the user (a file name, a size): the CLI exits with 2.
    #[error("{0}")]
    Usage(String),
}

impl From<crate::Error> for RenderError {
    fn from(e: crate::Error) -> Self {
        match e {
            crate::Error::Io { path, source } => RenderError::Io { path, source },
            other => RenderError::Encode {
                what: "output".into(),
                message: other.to_string(),
            },
        }
    }
}

/// How frames are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Image width, pixels (default 1280).
    pub width: u32,
    /// Image height, pixels (default 720).
    pub height: u32,
    /// The view (default `iso`).
    pub camera: CameraKind,
    /// Vertical field of view, degrees (default 40).
    pub fov_deg: f64,
    /// Draw time, speed, grid spacing and the hoop legend over the frame.
    pub overlay: bool,
    /// A pipe to draw, if any.
    pub pipe: Option<Pipe>,
    /// Draw the wall of each robot's pipe route, if it is in one (default
    /// true; [`tube`]).
    pub routes: bool,
    /// Per robot, a label drawn in its tile (empty: none).
    pub labels: Vec<String>,
    /// Simulated time the frames will cover, s: fixed cameras frame the
    /// distance the robot would crawl in it at its analytic ideal speed.
    pub duration: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 1280,
            height: 720,
            camera: CameraKind::Iso,
            fov_deg: 40.0,
            overlay: false,
            pipe: None,
            routes: true,
            labels: Vec::new(),
            duration: 0.0,
        }
    }
}

/// The state of every hoop of `model` at time `t` (s) from the actuators'
/// activations (`activation`, [`crate::state::State::hoop_activation`]): failed, slack (activation below
/// [`HoopState::SLACK_ACTIVATION`]), or contracting / expanding by the sign
/// of the wave's rate of change ([`crate::cam::TravellingWave::contracting`]).
pub fn hoop_states(model: &Model, activation: &[f32], t: f64) -> Vec<HoopState> {
    let mut states = vec![HoopState::Slack; model.hoops.len()];
    for robot in &model.robots {
        for k in robot.hoops.start as usize..robot.hoops.end as usize {
            let Some(hoop) = model.hoops.get(k) else {
                continue;
            };
            let activation = activation.get(k).copied().unwrap_or(0.0);
            states[k] = if hoop.failed {
                HoopState::Failed
            } else if activation < HoopState::SLACK_ACTIVATION {
                HoopState::Slack
            } else if robot.params.wave.contracting(hoop.axial_position as f64, t) {
                HoopState::Contracting
            } else {
                HoopState::Expanding
            };
        }
    }
    states
}

/// How far the command of every actuator of `model` reaches, 0..1:
/// `activation + wave_gain` of its [`HoopCommand`] (`State::hoop_command`),
/// clamped: 1 for the open-loop cam (the wave's full stroke), `1 - turn`
/// for the right sectors of a turning cam (docs/control.md), the held
/// activation of an oscillator. The renderer pales a hoop's colour by it
/// ([`HoopState::shaded_srgb`]), so sectors commanded differently show
/// different colours. A missing command counts as 1.
pub fn hoop_drives(model: &Model, commands: &[HoopCommand]) -> Vec<f32> {
    (0..model.hoops.len())
        .map(|k| {
            commands.get(k).map_or(1.0, |c| {
                let reach = c.activation + c.wave_gain;
                if reach.is_finite() {
                    reach.clamp(0.0, 1.0)
                } else {
                    1.0
                }
            })
        })
        .collect()
}

/// Mass-weighted centre of robot `robot`'s rest positions placed at
/// `origin` (world, m).
pub fn rest_centre_of_mass(model: &Model, robot: usize, origin: [f64; 3]) -> DVec3 {
    let Some(info) = model.robots.get(robot) else {
        return DVec3::from_array(origin);
    };
    let (mut sum, mut mass) = (DVec3::ZERO, 0.0);
    for i in info.nodes() {
        let w = model.inv_mass.get(i).copied().unwrap_or(0.0);
        let m = if w > 0.0 { 1.0 / w as f64 } else { 0.0 };
        let p = model.rest_position[i];
        sum += m * DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        mass += m;
    }
    DVec3::from_array(origin) + if mass > 0.0 { sum / mass } else { DVec3::ZERO }
}

/// The centre of mass of robot `robot` now: the last frame sample's, or
/// (before the first frame) its rest positions'.
pub fn centre_of_mass(sim: &Simulation, robot: usize) -> DVec3 {
    match sim.samples.get(robot).and_then(|s| s.last()) {
        Some(sample) => DVec3::from_array(sample.com),
        None => rest_centre_of_mass(
            &sim.model,
            robot,
            sim.state.origin.get(robot).copied().unwrap_or([0.0; 3]),
        ),
    }
}

/// Forward (+x) speed of the centre of mass over the last `period` s of
/// `samples` (or since the first sample, when shorter), m/s.
pub fn recent_speed(samples: &[FrameSample], period: f64) -> Option<f64> {
    let last = samples.last()?;
    let first = samples.first()?;
    let since = last.time - period;
    let start = samples
        .iter()
        .rev()
        .find(|s| s.time <= since + 1e-12)
        .unwrap_or(first);
    let dt = last.time - start.time;
    (dt > 0.0).then(|| (last.com[0] - start.com[0]) / dt)
}

/// Speed of the centre of mass along its pipe route (the arclength of its
/// nearest centreline point, [`crate::metrics::RouteSample::com_s`]) over
/// the last `period` s of `samples`, m/s; `None` without route samples.
pub fn recent_route_speed(samples: &[FrameSample], period: f64) -> Option<f64> {
    let last = samples.last()?;
    let end = last.route?.com_s;
    let since = last.time - period;
    let start = samples
        .iter()
        .rev()
        .find(|s| s.time <= since + 1e-12)
        .or(samples.first())?;
    let dt = last.time - start.time;
    let begun = start.route?.com_s;
    (dt > 0.0).then(|| (end - begun) / dt)
}

/// A speed for the overlay.
pub fn format_speed(v: f64) -> String {
    if v.abs() < 1.0 {
        format!("{:.1} mm/s", 1000.0 * v)
    } else {
        format!("{v:.3} m/s")
    }
}

/// A length for the overlay (grid spacing).
pub fn format_length(m: f64) -> String {
    if m >= 1.0 {
        format!("{m} m")
    } else if m >= 0.01 {
        format!("{} cm", (100.0 * m).round())
    } else {
        format!("{} mm", (1000.0 * m * 10.0).round() / 10.0)
    }
}

/// The device to render a simulation on: the simulation's own with the
/// GPU backend (so its node buffer can be bound), else a new one.
pub fn render_context(sim: &Simulation) -> Result<Arc<GpuContext>, GpuError> {
    match sim.gpu_batch() {
        Some(batch) => Ok(batch.context().clone()),
        None => Ok(Arc::new(GpuContext::new()?)),
    }
}

/// One rendered frame, before its overlay is drawn.
#[derive(Debug, Clone)]
pub struct RenderedFrame {
    /// RGBA8 pixels.
    pub pixels: Vec<u8>,
    /// To draw over them (on the encoding thread).
    pub overlay: Overlay,
    /// Simulated time, s.
    pub time: f64,
    /// The tiles drawn.
    pub tiles: Vec<TileView>,
}

/// Renders a simulation frame after frame: a [`Renderer`], a camera rig per
/// robot and the tiles of the image.
#[derive(Debug)]
pub struct Animator {
    renderer: Renderer,
    rigs: Vec<CameraRig>,
    viewports: Vec<Viewport>,
    options: RenderOptions,
    /// `(robots,)` grid minor spacing, m.
    grid: Vec<f64>,
}

impl Animator {
    /// An animator of `sim`'s robots on `ctx` (use [`render_context`]):
    /// one tile per robot, each framed from the robot's place now.
    pub fn new(
        ctx: Arc<GpuContext>,
        sim: &Simulation,
        options: RenderOptions,
    ) -> Result<Self, RenderError> {
        if options.width == 0 || options.height == 0 {
            return Err(RenderError::Usage(format!(
                "an image of {} x {} pixels has no pixels",
                options.width, options.height
            )));
        }
        if let Some(batch) = sim.gpu_batch() {
            if !Arc::ptr_eq(batch.context(), &ctx) {
                return Err(RenderError::Gpu(GpuError::Mismatch(
                    "the renderer must use the simulation's device to bind its node buffer \
                     (render::render_context gives it)"
                        .into(),
                )));
            }
        }
        let renderer = Renderer::new(ctx, &sim.model, options.width, options.height)?;
        let robots = sim.model.robots.len();
        let fov = options.fov_deg.clamp(1.0, 170.0).to_radians();
        let (forward, up) = options.camera.orientation();
        // Boxes of every robot now, and their aspect as the camera sees them.
        let mut boxes = Vec::with_capacity(robots);
        let mut travels = Vec::with_capacity(robots);
        for (r, robot) in sim.model.robots.iter().enumerate() {
            let (lo, hi) = renderer.scene().rest_box(r);
            let com = centre_of_mass(sim, r);
            let centre = 0.5 * (lo + hi);
            let shift = DVec3::new(com.x - centre.x, com.y - centre.y, 0.0);
            boxes.push((lo + shift, hi + shift));
            let ideal = crate::metrics::ideal_mean_strain(robot)
                .map_or(0.0, |eps| eps * robot.params.wave.wave_speed());
            let sign = robot.params.wave.direction.sign();
            travels.push(sign * ideal * options.duration.max(0.0));
        }
        let right = forward.cross(up).normalize_or(DVec3::X);
        let true_up = right.cross(forward);
        let aspect_of = |(lo, hi): (DVec3, DVec3), travel: f64| {
            let (mut lo, mut hi) = (lo, hi);
            if !options.camera.follows() {
                lo.x = lo.x.min(lo.x + travel);
                hi.x = hi.x.max(hi.x + travel);
            }
            let (mut xs, mut ys) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
            for corner in 0..8 {
                let c = DVec3::new(
                    if corner & 1 == 0 { lo.x } else { hi.x },
                    if corner & 2 == 0 { lo.y } else { hi.y },
                    if corner & 4 == 0 { lo.z.min(0.0) } else { hi.z },
                );
                let (x, y) = (c.dot(right), c.dot(true_up));
                xs = (xs.0.min(x), xs.1.max(x));
                ys = (ys.0.min(y), ys.1.max(y));
            }
            (xs.1 - xs.0) / (ys.1 - ys.0).max(1e-9)
        };
        let robot_aspect = boxes
            .iter()
            .zip(&travels)
            .map(|(b, &t)| aspect_of(*b, t))
            .fold(0.0f64, f64::max)
            .max(1e-3);
        let viewports = if robots <= 1 {
            vec![Viewport {
                x: 0,
                y: 0,
                width: options.width,
                height: options.height,
            }]
        } else {
            camera::tiles(options.width, options.height, robots, robot_aspect)
        };
        let mut rigs: Vec<CameraRig> = boxes
            .iter()
            .zip(&travels)
            .zip(&viewports)
            .map(|(((lo, hi), &travel), v)| {
                CameraRig::new(options.camera, fov, v.aspect(), *lo, *hi, travel)
            })
            .collect();
        // One scale for every tile, so designs compare by eye.
        let distance = rigs
            .iter()
            .map(|r| (r.base.eye - r.base.target).length())
            .fold(0.0f64, f64::max);
        for rig in &mut rigs {
            let offset = rig.base.eye - rig.base.target;
            let d = offset.length();
            if d > 0.0 {
                rig.base.eye = rig.base.target + offset * (distance / d);
                rig.base.far += distance - d;
            }
        }
        if options.camera == CameraKind::FollowRoute {
            for (r, rig) in rigs.iter_mut().enumerate() {
                let robot = &sim.model.robots[r];
                if let Some(route) = &robot.params.route {
                    let frame_origin = sim.state.frame_origin.get(r).copied().unwrap_or([0.0; 3]);
                    *rig = rig.clone().with_route(RouteFollow {
                        route: route.clone(),
                        frame_origin: DVec3::from_array(frame_origin),
                        window: robot.cell.body_length,
                    });
                }
            }
        }
        let grid = sim
            .model
            .robots
            .iter()
            .map(|r| grid_spacing(r.cell.body_length).0)
            .collect();
        Ok(Animator {
            renderer,
            rigs,
            viewports,
            options,
            grid,
        })
    }

    /// The renderer.
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// The tiles of the image, one per robot.
    pub fn viewports(&self) -> &[Viewport] {
        &self.viewports
    }

    /// The tiles of a frame with the robots where they are now.
    pub fn tiles(&self, sim: &Simulation) -> Vec<TileView> {
        self.rigs
            .iter()
            .zip(&self.viewports)
            .enumerate()
            .map(|(r, (rig, &viewport))| TileView {
                robot: r,
                viewport,
                camera: rig.camera(centre_of_mass(sim, r)),
            })
            .collect()
    }

    /// Draws the simulation as it is now.
    pub fn render(&mut self, sim: &Simulation) -> Result<RenderedFrame, RenderError> {
        let time = sim.time();
        let hoops = hoop_states(&sim.model, &sim.state.hoop_activation, time);
        let drives = hoop_drives(&sim.model, &sim.state.hoop_command);
        let tiles = self.tiles(sim);
        let nodes = match sim.gpu_batch() {
            Some(batch) => NodeSource::Device(batch.node_buffer()),
            None => NodeSource::Host(&sim.state.position),
        };
        let pixels = self.renderer.render(&FrameInput {
            nodes,
            origins: &sim.state.origin,
            hoops: &hoops,
            hoop_drive: &drives,
            tiles: &tiles,
            pipe: self.options.pipe,
            routes: if self.options.routes {
                &sim.state.frame_origin
            } else {
                &[]
            },
        })?;
        let overlay = self.overlay(sim, &tiles, &drives);
        Ok(RenderedFrame {
            pixels,
            overlay,
            time,
            tiles,
        })
    }

    /// Text over the frame: tile labels; with `overlay`, time, speed over
    /// the last wave cycle, grid spacing and the hoop legend.
    fn overlay(&self, sim: &Simulation, tiles: &[TileView], drives: &[f32]) -> Overlay {
        let size = (self.options.height as f32 / 36.0).clamp(9.0, 40.0);
        let margin = (0.5 * size) as i32;
        let mut items = Vec::new();
        let speed_line = |r: usize| {
            let period = sim
                .model
                .robots
                .get(r)
                .map_or(1.0, |robot| robot.params.wave.period());
            let samples = sim.samples.get(r).map_or(&[][..], |s| &s[..]);
            // in a pipe route: along the route (a bend turns +x away)
            if let Some(v) = recent_route_speed(samples, period) {
                return format!("speed {} along the route (last cycle)", format_speed(v));
            }
            match recent_speed(samples, period) {
                Some(v) => format!("speed {} (last cycle)", format_speed(v)),
                None => "speed -".to_string(),
            }
        };
        let time_line = format!("t = {:.2} s", sim.time());
        let single = tiles.len() == 1;
        for tile in tiles {
            let mut lines = Vec::new();
            if let Some(label) = self.options.labels.get(tile.robot) {
                if !label.is_empty() {
                    lines.push(label.clone());
                }
            }
            if self.options.overlay {
                if single {
                    lines.push(time_line.clone());
                }
                lines.push(speed_line(tile.robot));
                if single {
                    lines.push(format!("grid {}", format_length(self.grid[tile.robot])));
                }
            }
            if !lines.is_empty() {
                items.push(OverlayItem::Text {
                    x: tile.viewport.x as i32 + margin,
                    y: tile.viewport.y as i32 + margin,
                    size,
                    lines,
                });
            }
        }
        if self.options.overlay {
            if !single {
                let line = format!(
                    "{time_line}   grid {}",
                    format_length(self.grid.first().copied().unwrap_or(0.1))
                );
                let w = overlay::text_width(&line, size) + 0.8 * size;
                items.push(OverlayItem::Text {
                    x: self.options.width as i32 - w.ceil() as i32 - margin,
                    y: margin,
                    size,
                    lines: vec![line],
                });
            }
            let any_failed = sim.model.hoops.iter().any(|h| h.failed);
            let mut entries: Vec<([u8; 3], String)> = HoopState::LEGEND
                .iter()
                .filter(|(s, _)| any_failed || *s != HoopState::Failed)
                .map(|(s, text)| (s.srgb(), format!("hoop {text}")))
                .collect();
            // actuators commanded to less than the full stroke (a turn's
            // weaker sectors): the paler colour of half a stroke
            if drives.iter().any(|&d| d < 0.99) {
                entries.push((
                    HoopState::Contracting.shaded_srgb(0.5),
                    "paler: weaker command".to_string(),
                ));
            }
            items.push(OverlayItem::Legend {
                x: margin,
                y: self.options.height as i32 - (2.0 * size) as i32 - margin,
                size: 0.85 * size,
                entries,
            });
        }
        Overlay { items }
    }
}

/// Checks that `path` names a PNG file that can be written: a `.png`
/// extension and an existing, writable folder. For `--snapshot`, before
/// any simulation starts.
pub fn check_png_path(path: &Path) -> Result<(), RenderError> {
    check_png_name(path)?;
    check_parent_writable(path)
}

/// Checks that `path` names a `.png` file (its name only, not its folder).
pub fn check_png_name(path: &Path) -> Result<(), RenderError> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("png"));
    if !is_png {
        return Err(RenderError::Usage(format!(
            "{}: a snapshot must be a .png file",
            path.display()
        )));
    }
    Ok(())
}

/// Checks that the folder of `path` exists and can be written to.
pub fn check_parent_writable(path: &Path) -> Result<(), RenderError> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let probe = parent.join(format!(".braidworm-probe-{}", std::process::id()));
    match std::fs::write(&probe, b"") {
        Ok(()) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(RenderError::Usage(format!(
            "{}: cannot write into {}: {e}",
            path.display(),
            parent.display()
        ))),
    }
}

/// Renders the simulation as it is now (iso view, 1280 x 720, with the
/// overlay) into `path` (`braidworm run --snapshot`).
pub fn snapshot_png(sim: &Simulation, path: &Path) -> Result<(), RenderError> {
    let d = RenderOptions::default();
    snapshot_png_with(sim, path, d.camera, d.width, d.height)
}

/// [`snapshot_png`] from `camera`, `width` x `height` pixels (the Python
/// package's `Batch.render`, `python/src/lib.rs`).
pub fn snapshot_png_with(
    sim: &Simulation,
    path: &Path,
    camera: CameraKind,
    width: u32,
    height: u32,
) -> Result<(), RenderError> {
    let ctx = render_context(sim)?;
    let options = RenderOptions {
        overlay: true,
        camera,
        width,
        height,
        ..RenderOptions::default()
    };
    let mut animator = Animator::new(ctx, sim, options)?;
    let mut frame = animator.render(sim)?;
    overlay::draw(
        &mut frame.pixels,
        animator.renderer().width(),
        animator.renderer().height(),
        &frame.overlay,
    );
    png::write_png(
        path,
        &frame.pixels,
        animator.renderer().width(),
        animator.renderer().height(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_is_measured_over_the_last_cycle() {
        let robot = crate::model::RobotInfo {
            robot_node_start: 0,
            node_count: 0,
            stretch_colours: vec![],
            chain_colours: vec![],
            bend_colours: vec![],
            spring_colours: vec![],
            hoops: 0..0,
            chambers: 0..0,
            tracked_node: 0,
            cell: crate::model::CellGeometry {
                d: 1.0,
                alpha: 1.0,
                ring_spacing: 1.0,
                body_length: 1.0,
            },
            params: crate::builder::default_params(
                crate::cam::TravellingWave::from_frequency(
                    crate::cam::Waveform::Sine,
                    1.0,
                    1.0,
                    1.0,
                    crate::cam::WaveDirection::HeadToTail,
                )
                .unwrap(),
                0.1,
            ),
            total_mass: 1.0,
            rings: vec![],
            planar: false,
        };
        let samples: Vec<FrameSample> = (0..=30)
            .map(|i| {
                let mut s = FrameSample::begin(&robot, 0);
                s.time = 0.1 * i as f64;
                // slow for the first second, then 0.02 m/s
                s.com[0] = if s.time < 1.0 {
                    0.001 * s.time
                } else {
                    0.001 + 0.02 * (s.time - 1.0)
                };
                s
            })
            .collect();
        let v = recent_speed(&samples, 1.0).unwrap();
        assert!((v - 0.02).abs() < 1e-9, "{v}");
        assert!(recent_route_speed(&samples, 1.0).is_none());
        // along a route: the centre of mass' arclength, whatever x does
        let along: Vec<FrameSample> = samples
            .iter()
            .map(|s| {
                let mut s = s.clone();
                s.route = Some(crate::metrics::RouteSample {
                    tail_s: 0.0,
                    com_s: 0.5 + 0.03 * s.time,
                    head_s: 0.0,
                    peak_wall_force: 0.0,
                    peak_ring_wall_force: 0.0,
                });
                s.com[0] = 0.0;
                s
            })
            .collect();
        let v = recent_route_speed(&along, 1.0).unwrap();
        assert!((v - 0.03).abs() < 1e-9, "{v}");
        assert!(recent_speed(&samples[..1], 1.0).is_none());
        assert_eq!(format_speed(0.0201), "20.1 mm/s");
        assert_eq!(format_length(0.1), "10 cm");
        assert_eq!(format_length(0.001), "1 mm");
        assert_eq!(format_length(1.0), "1 m");
    }
}
