//! [`Renderer`]: draws one frame of a batch into the offscreen target and
//! reads it back.
//!
//! Passes ([`super::target`] explains the two layers): per tile (one robot
//! seen by one camera in one rectangle of the image) a depth-only pass of
//! the robot's tubes from the light into the tile's layer of the shadow
//! map; the background (one sample: sky, the ground with its grid, the
//! pipe's far wall, or a pipe route's: the tube of [`super::tube`]); the
//! robots (4x MSAA, onto transparent black); the composite (the robot
//! layer over the background, then the pipe's or route's near wall,
//! blended), every tile in its viewport. The only per-frame uploads are the
//! views (a few hundred bytes per tile), the style table (hoop colours)
//! and, with [`NodeSource::Host`], the node positions; with
//! [`NodeSource::Device`] the vertex shader reads the simulation's own
//! storage buffer.
//!
//! One type, kept in one file: the renderer's GPU resources (pipelines,
//! buffers, bind groups, shadow maps) and the passes that use them share
//! its private fields. What a frame draws is in [`super::frame`].

use super::camera::{light_view_proj, reference_point, Viewport};
use super::frame::{FrameInput, NodeSource, Pipe, TileView};
use super::mesh::{batch_indices, unit_meshes, Shape};
use super::pipeline::{
    Pipelines, ViewUniform, DEPTH_FORMAT, MSAA_SAMPLES, PIPE_VERTICES, SHADOW_RESOLUTION,
};
use super::scene::{linear, palette, SceneGeometry, TUBE_CROSSING};
use super::target::RenderTarget;
use crate::gpu::{GpuContext, GpuError};
use crate::model::Model;
use crate::state::RECENTRE_DISTANCE;
use glam::DVec3;
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// Unit vector toward the light: above, from the camera's side (-y) and a
/// little from behind (-x), so shadows fall behind the robot and ahead.
pub const TOWARD_LIGHT: DVec3 = DVec3::new(-0.32, -0.5, 1.0);

/// Darkness of a full shadow (0 none, 1 black).
pub const SHADOW_STRENGTH: f32 = 0.6;

/// Grid spacing (minor, major) in m for a robot of `body_length` m: powers
/// of ten, about a third of the body for the minor lines (10 cm and 1 m
/// for the 60 cm prototype).
pub fn grid_spacing(body_length: f64) -> (f64, f64) {
    let l = if body_length.is_finite() && body_length > 0.0 {
        body_length
    } else {
        1.0
    };
    let minor = 10f64.powf((l / 3.0).log10().floor()).clamp(1e-4, 1.0);
    (minor, 10.0 * minor)
}

/// A robot's pipe route wall on the device ([`super::tube::route_tube`]).
struct RouteTube {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// Straight continuation of a route drawn beyond each of its ends: this
/// many body lengths (and at least four of the pipe's largest radii).
pub const ROUTE_MARGIN_BODIES: f64 = 2.0;

struct ShadowMaps {
    layers: u32,
    views: Vec<wgpu::TextureView>,
    bind_group: wgpu::BindGroup,
}

/// The renderer of one batch at one image size.
pub struct Renderer {
    ctx: Arc<GpuContext>,
    pipelines: Pipelines,
    target: RenderTarget,
    scene: SceneGeometry,
    node_count: usize,
    ground: Vec<bool>,
    body_length: Vec<f64>,
    /// The unit meshes' vertices.
    unit_vertices: wgpu::Buffer,
    /// Indices of the main pass and, per robot, its range of them.
    main_indices: wgpu::Buffer,
    main_ranges: Vec<std::ops::Range<u32>>,
    /// Indices of the shadow pass and, per robot, its range of them.
    shadow_indices: wgpu::Buffer,
    shadow_ranges: Vec<std::ops::Range<u32>>,
    tube_buffer: wgpu::Buffer,
    style_buffer: wgpu::Buffer,
    view_buffer: wgpu::Buffer,
    view_stride: u64,
    view_capacity: usize,
    view_bind_group: wgpu::BindGroup,
    own_nodes: Option<wgpu::Buffer>,
    staging: Vec<[f32; 4]>,
    geometry: Option<(wgpu::Buffer, wgpu::BindGroup)>,
    shadow: ShadowMaps,
    sampler: wgpu::Sampler,
    /// The composite pass's view of the robot layer.
    composite_bind_group: wgpu::BindGroup,
    /// `(robots,)` the wall of each robot's pipe route, if it has one.
    routes: Vec<Option<RouteTube>>,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("width", &self.target.width)
            .field("height", &self.target.height)
            .field("samples", &self.target.samples)
            .field("tubes", &self.scene.tubes.len())
            .finish_non_exhaustive()
    }
}

fn buffer_init(
    ctx: &GpuContext,
    label: &str,
    bytes: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    // a zero-sized binding is invalid: pad empty contents
    let padded;
    let contents = if bytes.is_empty() {
        padded = [0u8; 16];
        &padded[..]
    } else {
        bytes
    };
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
}

impl Renderer {
    /// A renderer of `model`'s robots into `width` x `height` images on
    /// `ctx` (with the GPU backend: the simulation's own device, so its node
    /// buffer can be bound). Uses 4x MSAA when the adapter supports it for
    /// the colour and depth formats, else one sample.
    pub fn new(
        ctx: Arc<GpuContext>,
        model: &Model,
        width: u32,
        height: u32,
    ) -> Result<Self, GpuError> {
        let supports = |format: wgpu::TextureFormat| {
            ctx.adapter
                .get_texture_format_features(format)
                .flags
                .sample_count_supported(MSAA_SAMPLES)
        };
        let samples = if supports(super::pipeline::COLOUR_FORMAT) && supports(DEPTH_FORMAT) {
            MSAA_SAMPLES
        } else {
            1
        };
        let target = RenderTarget::new(&ctx, width, height, samples)?;
        let pipelines = Pipelines::new(&ctx, samples)?;
        let scene = SceneGeometry::new(model);
        let meshes = unit_meshes();
        let unit_vertices = buffer_init(
            &ctx,
            "braidworm:render-unit-vertices:buffer",
            bytemuck::cast_slice(&meshes.vertices),
            wgpu::BufferUsages::STORAGE,
        );
        let kind = |t: u32| {
            scene
                .tubes
                .get(t as usize)
                .map_or(TUBE_CROSSING, |tube| tube.kind)
        };
        let (main, main_ranges) = batch_indices(&meshes, &scene.robot_tubes, |t| {
            Some(if kind(t) == TUBE_CROSSING {
                Shape::Billboard
            } else {
                Shape::Ribbon
            })
        });
        // Crossings hide inside the strands' shadow.
        let (shadow, shadow_ranges) = batch_indices(&meshes, &scene.robot_tubes, |t| {
            (kind(t) != TUBE_CROSSING).then_some(Shape::Ribbon)
        });
        if (scene.tubes.len() as u64) << super::mesh::UNIT_INDEX_SHIFT > u32::MAX as u64 {
            return Err(GpuError::LimitsExceeded {
                what: "tubes in one batch".into(),
                needed: scene.tubes.len() as u64,
                available: (u32::MAX >> super::mesh::UNIT_INDEX_SHIFT) as u64,
            });
        }
        for (what, list) in [("main", &main), ("shadow", &shadow)] {
            GpuContext::check_limit(
                &format!("{what} tube index buffer (bytes)"),
                4 * list.len() as u64,
                ctx.limits.max_buffer_size,
            )?;
        }
        let main_indices = buffer_init(
            &ctx,
            "braidworm:render-main-indices:buffer",
            bytemuck::cast_slice(&main),
            wgpu::BufferUsages::INDEX,
        );
        let shadow_indices = buffer_init(
            &ctx,
            "braidworm:render-shadow-indices:buffer",
            bytemuck::cast_slice(&shadow),
            wgpu::BufferUsages::INDEX,
        );
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let tube_buffer = buffer_init(
            &ctx,
            "braidworm:render-tubes:buffer",
            bytemuck::cast_slice(&scene.tubes),
            storage,
        );
        let style_buffer = buffer_init(
            &ctx,
            "braidworm:render-styles:buffer",
            bytemuck::cast_slice(&scene.styles),
            storage,
        );
        let align = ctx.limits.min_uniform_buffer_offset_alignment.max(16) as u64;
        let view_stride = (std::mem::size_of::<ViewUniform>() as u64).div_ceil(align) * align;
        let (view_buffer, view_bind_group) = Self::views(&ctx, &pipelines, view_stride, 1);
        let sampler = ctx.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("braidworm:render-shadow:sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let shadow = Self::shadow_maps(&ctx, &pipelines, &sampler, 1);
        let composite_bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("braidworm:render-composite:bind-group"),
            layout: &pipelines.composite_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(target.robot_layer()),
            }],
        });
        let routes = model
            .robots
            .iter()
            .map(|robot| {
                let route = robot.params.route.as_ref()?;
                let margin = (ROUTE_MARGIN_BODIES * robot.cell.body_length)
                    .max(4.0 * route.profile.max_over(0.0, route.length));
                let (s0, s1) = super::tube::drawn_range(route, margin);
                let mesh = super::tube::route_tube(route, s0, s1);
                Some(RouteTube {
                    vertices: buffer_init(
                        &ctx,
                        "braidworm:render-route-vertices:buffer",
                        bytemuck::cast_slice(&mesh.vertices),
                        wgpu::BufferUsages::VERTEX,
                    ),
                    indices: buffer_init(
                        &ctx,
                        "braidworm:render-route-indices:buffer",
                        bytemuck::cast_slice(&mesh.indices),
                        wgpu::BufferUsages::INDEX,
                    ),
                    count: mesh.indices.len() as u32,
                })
            })
            .collect();
        let ground = model.robots.iter().map(|r| r.params.ground).collect();
        let body_length = model.robots.iter().map(|r| r.cell.body_length).collect();
        ctx.take_error()?;
        Ok(Renderer {
            ctx,
            pipelines,
            target,
            node_count: model.node_count(),
            scene,
            ground,
            body_length,
            unit_vertices,
            main_indices,
            main_ranges,
            shadow_indices,
            shadow_ranges,
            tube_buffer,
            style_buffer,
            view_buffer,
            view_stride,
            view_capacity: 1,
            view_bind_group,
            own_nodes: None,
            staging: Vec::new(),
            geometry: None,
            shadow,
            sampler,
            composite_bind_group,
            routes,
        })
    }

    fn views(
        ctx: &GpuContext,
        pipelines: &Pipelines,
        stride: u64,
        tiles: usize,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("braidworm:render-views:buffer"),
            size: stride * tiles.max(1) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("braidworm:render-view:bind-group"),
            layout: &pipelines.view_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<ViewUniform>() as u64),
                }),
            }],
        });
        (buffer, bind_group)
    }

    fn shadow_maps(
        ctx: &GpuContext,
        pipelines: &Pipelines,
        sampler: &wgpu::Sampler,
        layers: u32,
    ) -> ShadowMaps {
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("braidworm:render-shadow:texture"),
            size: wgpu::Extent3d {
                width: SHADOW_RESOLUTION,
                height: SHADOW_RESOLUTION,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let views = (0..layers)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("braidworm:render-shadow-layer:view"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let array = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("braidworm:render-shadow-array:view"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("braidworm:render-shadow:bind-group"),
            layout: &pipelines.shadow_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&array),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
            ],
        });
        ShadowMaps {
            layers,
            views,
            bind_group,
        }
    }

    /// The device context.
    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// Image width, pixels.
    pub fn width(&self) -> u32 {
        self.target.width
    }

    /// Image height, pixels.
    pub fn height(&self) -> u32 {
        self.target.height
    }

    /// Samples per pixel (4 with MSAA).
    pub fn samples(&self) -> u32 {
        self.target.samples
    }

    /// The tubes and styles.
    pub fn scene(&self) -> &SceneGeometry {
        &self.scene
    }

    /// Whether robot `robot` has a pipe route's wall to draw.
    pub fn has_route(&self, robot: usize) -> bool {
        self.routes.get(robot).is_some_and(Option::is_some)
    }

    /// Robot `robot`'s route wall when the frame draws routes.
    fn route_of(&self, input: &FrameInput, robot: usize) -> Option<&RouteTube> {
        if input.routes.is_empty() {
            return None;
        }
        self.routes.get(robot)?.as_ref()
    }

    /// Binds `buffer` (a vec4 per node) as the node positions, re-creating
    /// the geometry bind group only when the buffer changes.
    fn bind_nodes(&mut self, buffer: &wgpu::Buffer) -> Result<(), GpuError> {
        let needed = (self.node_count.max(1) * 16) as u64;
        if buffer.size() < needed {
            return Err(GpuError::Mismatch(format!(
                "the node buffer holds {} bytes; {} nodes need {needed}",
                buffer.size(),
                self.node_count
            )));
        }
        if self.geometry.as_ref().is_some_and(|(b, _)| b == buffer) {
            return Ok(());
        }
        let bind_group = self
            .ctx
            .device
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("braidworm:render-geometry:bind-group"),
                layout: &self.pipelines.geometry_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer,
                            offset: 0,
                            size: wgpu::BufferSize::new(needed),
                        }),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.tube_buffer.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: self.style_buffer.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: self.unit_vertices.as_entire_binding(),
                    },
                ],
            });
        self.geometry = Some((buffer.clone(), bind_group));
        Ok(())
    }

    /// Uploads host positions into the renderer's own node buffer.
    fn upload_nodes(&mut self, positions: &[[f32; 3]]) -> Result<wgpu::Buffer, GpuError> {
        if positions.len() != self.node_count {
            return Err(GpuError::Mismatch(format!(
                "{} node positions for a model of {} nodes",
                positions.len(),
                self.node_count
            )));
        }
        let buffer = match &self.own_nodes {
            Some(b) => b.clone(),
            None => {
                let b = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("braidworm:render-nodes:buffer"),
                    size: (self.node_count.max(1) * 16) as u64,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                self.own_nodes = Some(b.clone());
                b
            }
        };
        self.staging.clear();
        self.staging
            .extend(positions.iter().map(|p| [p[0], p[1], p[2], 0.0]));
        if !self.staging.is_empty() {
            self.ctx
                .queue
                .write_buffer(&buffer, 0, bytemuck::cast_slice(&self.staging));
        }
        Ok(buffer)
    }

    /// The view uniform of one tile.
    fn view_uniform(
        &self,
        tile: &TileView,
        origin: DVec3,
        layer: u32,
        pipe: Option<&Pipe>,
        frame_origin: Option<DVec3>,
    ) -> ViewUniform {
        let camera = &tile.camera;
        let reference = reference_point(camera.target);
        let (lo, hi) = self.scene.rest_box(tile.robot);
        // The robot's nodes stay near their rest box around the origin (it
        // is re-centred every RECENTRE_DISTANCE); allow for that and for
        // the body's lift and stretch.
        let slack = DVec3::new(RECENTRE_DISTANCE, RECENTRE_DISTANCE, 0.0) + 0.15 * (hi - lo);
        let (shadow_lo, shadow_hi) = (
            origin + lo - slack,
            origin + hi + slack + DVec3::new(0.0, 0.0, 0.3 * (hi.z - lo.z)),
        );
        let shadow_lo = DVec3::new(shadow_lo.x, shadow_lo.y, shadow_lo.z.min(0.0));
        let (light, texel) = light_view_proj(
            shadow_lo,
            shadow_hi,
            TOWARD_LIGHT,
            reference,
            SHADOW_RESOLUTION,
        );
        let distance = (camera.eye - camera.target).length();
        let size = (hi - lo).length().max(1e-3);
        let extent = (40.0 * size).max(4.0 * distance);
        let (minor, major) = grid_spacing(self.body_length[tile.robot]);
        let bg = linear(palette::BACKGROUND, 1.0);
        let eye = camera.eye - reference;
        let target = camera.target - reference;
        let toward_light = TOWARD_LIGHT.normalize();
        let offset = origin - reference;
        let mut pipe_point = [0.0f32; 4];
        let mut pipe_axis = [1.0f32, 0.0, 0.0, 0.0];
        if let Some(p) = pipe {
            let axis = p.axis.normalize_or(DVec3::X);
            let point = p.point - reference;
            pipe_point = [
                point.x as f32,
                point.y as f32,
                point.z as f32,
                p.radius as f32,
            ];
            pipe_axis = [
                axis.x as f32,
                axis.y as f32,
                axis.z as f32,
                0.5 * p.length as f32,
            ];
        }
        ViewUniform {
            view_proj: camera
                .view_proj(tile.viewport.aspect(), reference)
                .to_cols_array_2d(),
            light_view_proj: light.to_cols_array_2d(),
            eye: [eye.x as f32, eye.y as f32, eye.z as f32, 0.0],
            light_dir: [
                toward_light.x as f32,
                toward_light.y as f32,
                toward_light.z as f32,
                layer as f32,
            ],
            robot_offset: [offset.x as f32, offset.y as f32, offset.z as f32, 0.0],
            background: [bg[0], bg[1], bg[2], (1.5 * distance) as f32],
            fog: [
                (distance + 0.8 * extent) as f32,
                extent as f32,
                minor as f32,
                major as f32,
            ],
            pipe_point,
            pipe_axis,
            ground: [
                target.x as f32,
                target.y as f32,
                if self.ground[tile.robot] { 1.0 } else { 0.0 },
                0.0,
            ],
            shadow: [(1.5 * texel) as f32, 0.0005, SHADOW_STRENGTH, 0.0],
            route_offset: {
                let o = frame_origin.map_or(DVec3::ZERO, |f| f - reference);
                [o.x as f32, o.y as f32, o.z as f32, 0.0]
            },
        }
    }

    /// Draws one frame and returns its RGBA pixels (`width * height * 4`
    /// bytes, rows top to bottom, sRGB).
    pub fn render(&mut self, input: &FrameInput) -> Result<Vec<u8>, GpuError> {
        let robots = self.scene.robot_tubes.len();
        if input.origins.len() != robots {
            return Err(GpuError::Mismatch(format!(
                "{} origins for a batch of {robots} robots",
                input.origins.len()
            )));
        }
        let hoops = self.scene.styles.len() - self.scene.hoop_style_base as usize;
        if input.hoops.len() != hoops {
            return Err(GpuError::Mismatch(format!(
                "{} hoop states for a batch of {hoops} hoops",
                input.hoops.len()
            )));
        }
        if input.tiles.is_empty() {
            return Err(GpuError::Mismatch("a frame needs at least one tile".into()));
        }
        for tile in input.tiles {
            let v = tile.viewport;
            if tile.robot >= robots
                || v.width == 0
                || v.height == 0
                || v.x + v.width > self.target.width
                || v.y + v.height > self.target.height
            {
                return Err(GpuError::Mismatch(format!(
                    "tile of robot {} at {v:?} does not fit a batch of {robots} robots \
                     drawn at {} x {}",
                    tile.robot, self.target.width, self.target.height
                )));
            }
        }
        if !input.hoop_drive.is_empty() && input.hoop_drive.len() != hoops {
            return Err(GpuError::Mismatch(format!(
                "{} hoop drives for a batch of {hoops} hoops",
                input.hoop_drive.len()
            )));
        }
        if !input.routes.is_empty() && input.routes.len() != robots {
            return Err(GpuError::Mismatch(format!(
                "{} route frame origins for a batch of {robots} robots",
                input.routes.len()
            )));
        }
        for (k, &state) in input.hoops.iter().enumerate() {
            let drive = input.hoop_drive.get(k).copied().unwrap_or(1.0);
            self.scene.set_hoop_colour(k, state, drive);
        }
        self.ctx.queue.write_buffer(
            &self.style_buffer,
            0,
            bytemuck::cast_slice(&self.scene.styles),
        );
        let nodes = match input.nodes {
            NodeSource::Host(positions) => self.upload_nodes(positions)?,
            NodeSource::Device(buffer) => buffer.clone(),
        };
        self.bind_nodes(&nodes)?;
        let tiles = input.tiles.len();
        if tiles > self.view_capacity {
            let (buffer, bind_group) =
                Self::views(&self.ctx, &self.pipelines, self.view_stride, tiles);
            self.view_buffer = buffer;
            self.view_bind_group = bind_group;
            self.view_capacity = tiles;
        }
        GpuContext::check_limit(
            "tiles in one frame (shadow-map layers)",
            tiles as u64,
            self.ctx.limits.max_texture_array_layers as u64,
        )?;
        if tiles as u32 > self.shadow.layers {
            self.shadow =
                Self::shadow_maps(&self.ctx, &self.pipelines, &self.sampler, tiles as u32);
        }
        let mut views = vec![0u8; self.view_stride as usize * tiles];
        for (i, tile) in input.tiles.iter().enumerate() {
            let o = input.origins[tile.robot];
            let frame_origin = input.routes.get(tile.robot).map(|&f| DVec3::from_array(f));
            let uniform = self.view_uniform(
                tile,
                DVec3::from_array(o),
                i as u32,
                input.pipe.as_ref(),
                frame_origin,
            );
            let start = i * self.view_stride as usize;
            views[start..start + std::mem::size_of::<ViewUniform>()]
                .copy_from_slice(bytemuck::bytes_of(&uniform));
        }
        self.ctx.queue.write_buffer(&self.view_buffer, 0, &views);
        let Some((_, geometry)) = &self.geometry else {
            return Err(GpuError::Mismatch("no node buffer bound".into()));
        };
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("braidworm:render-frame:encoder"),
            });
        for (i, tile) in input.tiles.iter().enumerate() {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("braidworm:render-shadow:pass"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow.views[i],
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipelines.capsules_shadow);
            pass.set_bind_group(
                0,
                &self.view_bind_group,
                &[(i as u64 * self.view_stride) as u32],
            );
            pass.set_bind_group(1, geometry, &[]);
            pass.set_index_buffer(self.shadow_indices.slice(..), wgpu::IndexFormat::Uint32);
            let indices = self.shadow_ranges[tile.robot].clone();
            if !indices.is_empty() {
                pass.draw_indexed(indices, 0, 0..1);
            }
        }
        let bg = linear(palette::BACKGROUND, 1.0);
        let sky = wgpu::Color {
            r: bg[0] as f64,
            g: bg[1] as f64,
            b: bg[2] as f64,
            a: 1.0,
        };
        let view_offset = |i: usize| (i as u64 * self.view_stride) as u32;
        let set_tile = |pass: &mut wgpu::RenderPass, v: Viewport| {
            pass.set_viewport(
                v.x as f32,
                v.y as f32,
                v.width as f32,
                v.height as f32,
                0.0,
                1.0,
            );
            pass.set_scissor_rect(v.x, v.y, v.width, v.height);
        };
        {
            // sky, ground, the pipe's far wall (one sample)
            let mut pass = self.target.background_pass(&mut encoder, sky);
            pass.set_bind_group(1, geometry, &[]);
            pass.set_bind_group(2, &self.shadow.bind_group, &[]);
            for (i, tile) in input.tiles.iter().enumerate() {
                set_tile(&mut pass, tile.viewport);
                pass.set_bind_group(0, &self.view_bind_group, &[view_offset(i)]);
                if self.ground[tile.robot] {
                    pass.set_pipeline(&self.pipelines.ground);
                    pass.draw(0..6, 0..1);
                }
                if input.pipe.is_some() {
                    pass.set_pipeline(&self.pipelines.pipe_inside);
                    pass.draw(0..PIPE_VERTICES, 0..1);
                }
                if let Some(route) = self.route_of(input, tile.robot) {
                    pass.set_pipeline(&self.pipelines.route_inside);
                    pass.set_vertex_buffer(0, route.vertices.slice(..));
                    pass.set_index_buffer(route.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..route.count, 0, 0..1);
                }
            }
        }
        {
            // the robots (MSAA)
            let mut pass = self.target.robot_pass(&mut encoder);
            pass.set_bind_group(1, geometry, &[]);
            pass.set_bind_group(2, &self.shadow.bind_group, &[]);
            pass.set_index_buffer(self.main_indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.set_pipeline(&self.pipelines.capsules);
            for (i, tile) in input.tiles.iter().enumerate() {
                let indices = self.main_ranges[tile.robot].clone();
                if indices.is_empty() {
                    continue;
                }
                set_tile(&mut pass, tile.viewport);
                pass.set_bind_group(0, &self.view_bind_group, &[view_offset(i)]);
                pass.draw_indexed(indices, 0, 0..1);
            }
        }
        {
            // the robot layer over the background, then the pipe's near wall
            let mut pass = self.target.composite_pass(&mut encoder);
            pass.set_pipeline(&self.pipelines.composite);
            pass.set_bind_group(0, &self.composite_bind_group, &[]);
            pass.draw(0..3, 0..1);
            if input.pipe.is_some() {
                pass.set_pipeline(&self.pipelines.pipe_outside);
                pass.set_bind_group(1, geometry, &[]);
                pass.set_bind_group(2, &self.shadow.bind_group, &[]);
                for (i, tile) in input.tiles.iter().enumerate() {
                    set_tile(&mut pass, tile.viewport);
                    pass.set_bind_group(0, &self.view_bind_group, &[view_offset(i)]);
                    pass.draw(0..PIPE_VERTICES, 0..1);
                }
            }
            for (i, tile) in input.tiles.iter().enumerate() {
                let Some(route) = self.route_of(input, tile.robot) else {
                    continue;
                };
                pass.set_pipeline(&self.pipelines.route_outside);
                pass.set_bind_group(1, geometry, &[]);
                pass.set_bind_group(2, &self.shadow.bind_group, &[]);
                set_tile(&mut pass, tile.viewport);
                pass.set_bind_group(0, &self.view_bind_group, &[view_offset(i)]);
                pass.set_vertex_buffer(0, route.vertices.slice(..));
                pass.set_index_buffer(route.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..route.count, 0, 0..1);
            }
        }
        self.target.encode_copy(&mut encoder);
        let index = self.ctx.queue.submit([encoder.finish()]);
        self.target.read(&self.ctx, index)
    }
}
