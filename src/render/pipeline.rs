//! The render pipelines, their bind group layouts and the per-tile view
//! uniform.
//!
//! | group | binding | what | used by |
//! |---|---|---|---|
//! | 0 | 0 | [`ViewUniform`] per tile (dynamic offset) | every pass |
//! | 1 | 0 | `nodes`: `(total_nodes,)` vec4 f32, robot-local position xyz | capsules |
//! | 1 | 1 | `tubes`: `(tubes,)` [`TubeInstance`](super::scene::TubeInstance) | capsules |
//! | 1 | 2 | `styles`: [`Style`](super::scene::Style) table | capsules |
//! | 1 | 3 | `unit`: the unit meshes' [`UnitVertex`](super::mesh::UnitVertex)es | capsules |
//! | 2 | 0 | shadow map, depth 2-D array (a layer per tile) | main pass |
//! | 2 | 1 | comparison sampler | main pass |
//!
//! plus, for the composite pass alone, group 0 binding 0: the resolved
//! robot layer (a 2-D texture read with `textureLoad`).
//!
//! Pipelines, by pass ([`super::target`] explains the two layers):
//! shadow: `capsules-shadow` (depth only, from the light); background (one
//! sample): `ground`, `pipe-inside` (the far wall, opaque) or, for a pipe
//! route, `route-inside` (the same of the tube mesh of [`super::tube`], a
//! vertex buffer of [`super::tube::TubeVertex`]); robot (MSAA):
//! `capsules` (strands, crossings, hoops); composite (one sample):
//! `composite` (premultiplied over) and `pipe-outside` / `route-outside`
//! (the near wall, blended). The WGSL lives in `shaders/render/`; [`SHADER_FILES`] embeds
//! it and [`assemble`] prepends `common.wgsl`.

use crate::gpu::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};

/// `(name, source)` of every render shader file; `common` is prepended to
/// the others.
pub const SHADER_FILES: &[(&str, &str)] = &[
    ("common", include_str!("../../shaders/render/common.wgsl")),
    ("tubes", include_str!("../../shaders/render/tubes.wgsl")),
    ("ground", include_str!("../../shaders/render/ground.wgsl")),
    ("pipe", include_str!("../../shaders/render/pipe.wgsl")),
    (
        "composite",
        include_str!("../../shaders/render/composite.wgsl"),
    ),
];

/// Render shader files that stand alone (no `common.wgsl` in front).
const STANDALONE: &[&str] = &["composite"];

/// The module of render shader `name` (`tubes`, `ground`, `pipe`) with
/// `common.wgsl` in front, and the constant `UNIT_INDEX_SHIFT` (how the
/// index of a tube vertex splits into tube and unit-mesh vertex,
/// [`super::mesh::UNIT_INDEX_SHIFT`]).
pub fn assemble(name: &str) -> Result<String, GpuError> {
    let find = |n: &str| {
        SHADER_FILES
            .iter()
            .find(|(file, _)| *file == n)
            .map(|(_, s)| *s)
            .ok_or_else(|| GpuError::Shader(format!("no render shader named {n}")))
    };
    let body = find(name)?;
    if STANDALONE.contains(&name) {
        return Ok(format!("// ---- render/{name}.wgsl ----\n{body}"));
    }
    let common = find("common")?;
    let constants = format!(
        "const UNIT_INDEX_SHIFT: u32 = {}u;\n",
        super::mesh::UNIT_INDEX_SHIFT
    );
    Ok(format!(
        "{constants}// ---- render/common.wgsl ----\n{common}\n// ---- render/{name}.wgsl ----\n{body}"
    ))
}

/// Colour format of the frames (the hardware encodes linear to sRGB).
pub const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Depth format of the main pass and the shadow map.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Multisampling of the main pass.
pub const MSAA_SAMPLES: u32 = 4;
/// Shadow-map resolution (texels per side of each layer).
pub const SHADOW_RESOLUTION: u32 = 1024;

/// The per-tile view. Mirrors `View` in `shaders/render/common.wgsl`
/// (fields documented there).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct ViewUniform {
    /// World (relative to the reference) to clip space.
    pub view_proj: [[f32; 4]; 4],
    /// World to the light's clip space.
    pub light_view_proj: [[f32; 4]; 4],
    /// Camera position.
    pub eye: [f32; 4],
    /// Toward the light; w: shadow layer.
    pub light_dir: [f32; 4],
    /// Robot origin minus reference.
    pub robot_offset: [f32; 4],
    /// Sky colour (linear); w: fog start, m.
    pub background: [f32; 4],
    /// Fog end, ground half extent, minor and major grid spacing, m.
    pub fog: [f32; 4],
    /// Pipe axis point; w: radius (0 = none).
    pub pipe_point: [f32; 4],
    /// Pipe unit axis; w: half length.
    pub pipe_axis: [f32; 4],
    /// Ground centre xy; z: 1 = drawn.
    pub ground: [f32; 4],
    /// Normal offset, depth bias, strength.
    pub shadow: [f32; 4],
    /// The robot's build frame (its pipe route's) minus reference.
    pub route_offset: [f32; 4],
}

/// Bind group layouts and pipelines of the renderer.
#[derive(Debug)]
pub struct Pipelines {
    /// Group 0: the view.
    pub view_layout: wgpu::BindGroupLayout,
    /// Group 1: nodes, tubes, styles.
    pub geometry_layout: wgpu::BindGroupLayout,
    /// Group 2: shadow map and sampler.
    pub shadow_layout: wgpu::BindGroupLayout,
    /// Group 0 of the composite pass: the robot layer.
    pub composite_layout: wgpu::BindGroupLayout,
    /// Lays the robot layer over the image.
    pub composite: wgpu::RenderPipeline,
    /// Capsules in the main pass.
    pub capsules: wgpu::RenderPipeline,
    /// Capsules into the shadow map.
    pub capsules_shadow: wgpu::RenderPipeline,
    /// The ground plane.
    pub ground: wgpu::RenderPipeline,
    /// The pipe's far wall (inside).
    pub pipe_inside: wgpu::RenderPipeline,
    /// The pipe's near wall (translucent).
    pub pipe_outside: wgpu::RenderPipeline,
    /// A pipe route's far wall (inside; the tube mesh of [`super::tube`]).
    pub route_inside: wgpu::RenderPipeline,
    /// A pipe route's near wall (translucent).
    pub route_outside: wgpu::RenderPipeline,
    /// Samples of the main pass.
    pub samples: u32,
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn module(ctx: &GpuContext, name: &str) -> Result<wgpu::ShaderModule, GpuError> {
    let source = assemble(name)?;
    Ok(ctx
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&format!("braidworm:render-{name}:shader")),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        }))
}

impl Pipelines {
    /// Compiles every render pipeline for `samples` samples per pixel.
    pub fn new(ctx: &GpuContext, samples: u32) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("braidworm:render-view:bind-group-layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<ViewUniform>() as u64
                    ),
                },
                count: None,
            }],
        });
        let geometry_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("braidworm:render-geometry:bind-group-layout"),
            entries: &[
                storage_entry(0),
                storage_entry(1),
                storage_entry(2),
                storage_entry(3),
            ],
        });
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("braidworm:render-shadow:bind-group-layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let main_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("braidworm:render-main:pipeline-layout"),
            bind_group_layouts: &[
                Some(&view_layout),
                Some(&geometry_layout),
                Some(&shadow_layout),
            ],
            immediate_size: 0,
        });
        let shadow_pass_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("braidworm:render-shadow:pipeline-layout"),
            bind_group_layouts: &[Some(&view_layout), Some(&geometry_layout)],
            immediate_size: 0,
        });
        let composite_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("braidworm:render-composite:bind-group-layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let composite_pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("braidworm:render-composite:pipeline-layout"),
                bind_group_layouts: &[Some(&composite_layout)],
                immediate_size: 0,
            });
        let tubes = module(ctx, "tubes")?;
        let composite_module = module(ctx, "composite")?;
        let ground = module(ctx, "ground")?;
        let pipe = module(ctx, "pipe")?;
        let depth = |write: bool, bias: wgpu::DepthBiasState| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias,
        };
        let multisample = wgpu::MultisampleState {
            count: samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let single = wgpu::MultisampleState::default();
        let opaque = [Some(wgpu::ColorTargetState {
            format: COLOUR_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let blended = [Some(wgpu::ColorTargetState {
            format: COLOUR_FORMAT,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let primitive = |cull: Option<wgpu::Face>| wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: cull,
            ..Default::default()
        };
        let options = wgpu::PipelineCompilationOptions::default;
        let capsules = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("braidworm:render-capsules:pipeline"),
            layout: Some(&main_layout),
            vertex: wgpu::VertexState {
                module: &tubes,
                entry_point: Some("vs_main"),
                compilation_options: options(),
                buffers: &[],
            },
            primitive: primitive(Some(wgpu::Face::Back)),
            depth_stencil: Some(depth(true, wgpu::DepthBiasState::default())),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &tubes,
                entry_point: Some("fs_main"),
                compilation_options: options(),
                targets: &opaque,
            }),
            multiview_mask: None,
            cache: None,
        });
        let capsules_shadow = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("braidworm:render-capsules-shadow:pipeline"),
            layout: Some(&shadow_pass_layout),
            vertex: wgpu::VertexState {
                module: &tubes,
                entry_point: Some("vs_shadow"),
                compilation_options: options(),
                buffers: &[],
            },
            primitive: primitive(None),
            depth_stencil: Some(depth(
                true,
                wgpu::DepthBiasState {
                    constant: 2,
                    slope_scale: 2.0,
                    clamp: 0.0,
                },
            )),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        let ground_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("braidworm:render-ground:pipeline"),
            layout: Some(&main_layout),
            vertex: wgpu::VertexState {
                module: &ground,
                entry_point: Some("vs_main"),
                compilation_options: options(),
                buffers: &[],
            },
            primitive: primitive(None),
            depth_stencil: Some(depth(true, wgpu::DepthBiasState::default())),
            multisample: single,
            fragment: Some(wgpu::FragmentState {
                module: &ground,
                entry_point: Some("fs_main"),
                compilation_options: options(),
                targets: &opaque,
            }),
            multiview_mask: None,
            cache: None,
        });
        let route_attributes = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
        let route_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<super::tube::TubeVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &route_attributes,
        })];
        let pipe_pipeline =
            |label: &str, cull: wgpu::Face, entry: &str, write: bool, route: bool| {
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(&main_layout),
                    vertex: wgpu::VertexState {
                        module: &pipe,
                        entry_point: Some(if route { "vs_route" } else { "vs_main" }),
                        compilation_options: options(),
                        buffers: if route { &route_buffers } else { &[] },
                    },
                    primitive: primitive(Some(cull)),
                    depth_stencil: Some(depth(write, wgpu::DepthBiasState::default())),
                    multisample: single,
                    fragment: Some(wgpu::FragmentState {
                        module: &pipe,
                        entry_point: Some(entry),
                        compilation_options: options(),
                        targets: if write { &opaque } else { &blended },
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            };
        let pipe_inside = pipe_pipeline(
            "braidworm:render-pipe-inside:pipeline",
            wgpu::Face::Front,
            "fs_inside",
            true,
            false,
        );
        let pipe_outside = pipe_pipeline(
            "braidworm:render-pipe-outside:pipeline",
            wgpu::Face::Back,
            "fs_outside",
            false,
            false,
        );
        let route_inside = pipe_pipeline(
            "braidworm:render-route-inside:pipeline",
            wgpu::Face::Front,
            "fs_inside",
            true,
            true,
        );
        let route_outside = pipe_pipeline(
            "braidworm:render-route-outside:pipeline",
            wgpu::Face::Back,
            "fs_outside",
            false,
            true,
        );
        let premultiplied = [Some(wgpu::ColorTargetState {
            format: COLOUR_FORMAT,
            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let composite = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("braidworm:render-composite:pipeline"),
            layout: Some(&composite_pipeline_layout),
            vertex: wgpu::VertexState {
                module: &composite_module,
                entry_point: Some("vs_main"),
                compilation_options: options(),
                buffers: &[],
            },
            primitive: primitive(None),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample: single,
            fragment: Some(wgpu::FragmentState {
                module: &composite_module,
                entry_point: Some("fs_main"),
                compilation_options: options(),
                targets: &premultiplied,
            }),
            multiview_mask: None,
            cache: None,
        });
        ctx.take_error()?;
        Ok(Pipelines {
            composite_layout,
            composite,
            view_layout,
            geometry_layout,
            shadow_layout,
            capsules,
            capsules_shadow,
            ground: ground_pipeline,
            pipe_inside,
            pipe_outside,
            route_inside,
            route_outside,
            samples,
        })
    }
}

/// Vertices of the pipe (48 sectors, 6 per sector; see pipe.wgsl).
pub const PIPE_VERTICES: u32 = 48 * 6;
