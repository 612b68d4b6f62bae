//! The compute pipelines: the frame kernel (`step_frame` in
//! `shaders/step.wgsl`) and one single-stage entry point per stage of the
//! stage table (`crate::stages`, for the per-stage parity tests), all from one shader module and one
//! bind group layout, so one bind group per batch serves every pipeline.
//! Built once per device and shared by every batch on it; nothing here is
//! created per frame. The stage pipelines are compiled on first use.

use super::context::GpuContext;
use super::{shaders, GpuError};
use crate::stages::SUBSTEP_STAGES;
use std::sync::{Mutex, OnceLock};

/// The name of the end-of-frame test entry point's stage (`metrics_stage`
/// in shaders/metrics.wgsl): re-centring and reductions.
pub const METRICS_STAGE: &str = "metrics";

/// The names of every stage with a one-stage test entry point: the stage
/// table's, in order, then [`METRICS_STAGE`].
pub fn stage_names() -> Vec<&'static str> {
    SUBSTEP_STAGES
        .iter()
        .map(|s| s.name)
        .chain(std::iter::once(METRICS_STAGE))
        .collect()
}

fn stage_index(name: &str) -> Option<usize> {
    stage_names().iter().position(|&n| n == name)
}

/// Binding numbers of bind group 0 (shaders/common.wgsl).
pub mod binding {
    /// `globals`, uniform.
    pub const GLOBALS: u32 = 0;
    /// `nodes`, read-write storage.
    pub const NODES: u32 = 1;
    /// `distance`, read-only storage.
    pub const DISTANCE: u32 = 2;
    /// `bends`, read-only storage.
    pub const BENDS: u32 = 3;
    /// `hoops`, read-only storage.
    pub const HOOPS: u32 = 4;
    /// `robots`, read-only storage.
    pub const ROBOTS: u32 = 5;
    /// `colours`, read-only storage.
    pub const COLOURS: u32 = 6;
    /// `robot_frames`, read-write storage.
    pub const ROBOT_FRAMES: u32 = 7;
    /// `hoop_frames`, read-write storage.
    pub const HOOP_FRAMES: u32 = 8;
    /// `node_lists`, read-only storage.
    pub const NODE_LISTS: u32 = 9;
    /// `chambers`, read-only storage.
    pub const CHAMBERS: u32 = 10;
    /// `df64_table`, read-only storage.
    pub const DF64_TABLE: u32 = 11;
    /// `chain_scratch`, read-write storage.
    pub const CHAIN_SCRATCH: u32 = 12;
    /// `commands`, read-only storage.
    pub const COMMANDS: u32 = 13;
    /// `sensors`, read-write storage.
    pub const SENSORS: u32 = 14;
    /// `bend_lambda`, read-write storage.
    pub const BEND_LAMBDA: u32 = 15;
    /// Storage buffers per shader stage the kernels need.
    pub const STORAGE_BUFFERS: u32 = 15;
}

/// Where a batch's frame kernel keeps the substep's displacements, the
/// per-node array every constraint of every colour reads and writes
/// (shaders/common.wgsl `DISPLACEMENTS_IN_WORKGROUP`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisplacementStore {
    /// In the `nodes` storage buffer (device memory), as the one-stage
    /// test entry points always do.
    Nodes,
    /// In the workgroup's own memory, room for robots of up to `nodes`
    /// nodes (12 bytes a node); written back to `nodes` at the end of
    /// each dispatch.
    Workgroup {
        /// Nodes of the workgroup array (a multiple of
        /// [`WORKGROUP_DISPLACEMENT_QUANTUM`]).
        nodes: u32,
    },
}

/// What a batch asks for ([`DisplacementStore::choose`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisplacementPreference {
    /// [`Self::Workgroup`] on a hardware adapter, [`Self::Nodes`] on a
    /// software one (lavapipe, llvmpipe: there workgroup memory is
    /// ordinary memory reached by gathers, and the kernel ran slower with
    /// it, `braidworm bench --displacements auto,workgroup,nodes`).
    Auto,
    /// Workgroup memory where the batch's largest robot fits, else `nodes`.
    Workgroup,
    /// Always the `nodes` buffer.
    Nodes,
}

impl DisplacementPreference {
    /// The environment variable that chooses (`auto`, the default,
    /// `workgroup` or `nodes`).
    pub const ENV: &'static str = "BRAIDWORM_GPU_DISPLACEMENTS";

    /// The preference [`Self::ENV`] names (`Auto` where unset).
    pub fn from_env() -> Result<Self, GpuError> {
        match std::env::var(Self::ENV) {
            Err(_) => Ok(Self::Auto),
            Ok(v) => match v.trim() {
                "" => Ok(Self::Auto),
                other => Self::from_name(other).ok_or_else(|| {
                    GpuError::Unsupported(format!(
                        "{} = {other:?}: allowed {}",
                        Self::ENV,
                        Self::ALLOWED
                    ))
                }),
            },
        }
    }

    /// The allowed names, for messages.
    pub const ALLOWED: &'static str = "auto (workgroup memory on a hardware adapter where a \
        robot fits), workgroup (workgroup memory where a robot fits), nodes (device memory)";

    /// The preference named `name` (`auto`, `workgroup`, `nodes`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "auto" => Some(Self::Auto),
            "workgroup" => Some(Self::Workgroup),
            "nodes" => Some(Self::Nodes),
            _ => None,
        }
    }
}

/// The workgroup displacement array is sized in whole multiples of this
/// many nodes, so nearby robot sizes share one compiled kernel.
pub const WORKGROUP_DISPLACEMENT_QUANTUM: u32 = 256;

/// Workgroup memory of a frame kernel whose displacement array holds
/// `displacement_nodes` nodes (0: the module with them in `nodes`, whose
/// unused array is one node's 12 bytes), bytes: metrics.wgsl's vec4 per
/// thread for reductions and a few words of workgroup state, volume.wgsl's
/// area and gap per ring and dlambda per chamber, and common.wgsl's
/// displacement array.
pub fn workgroup_bytes(displacement_nodes: u32) -> u64 {
    super::layout::WORKGROUP_SIZE as u64 * 16
        + 64
        + 12 * super::layout::MAX_VOLUME_RINGS as u64
        + 12 * displacement_nodes.max(1) as u64
}

impl DisplacementStore {
    /// The store for robots of up to `largest` nodes on `ctx`: workgroup
    /// memory where `preference` allows it and `largest` (rounded up to
    /// [`WORKGROUP_DISPLACEMENT_QUANTUM`]) fits the adapter's
    /// `max_compute_workgroup_storage_size`, else `nodes`.
    pub fn choose(ctx: &GpuContext, largest: u32, preference: DisplacementPreference) -> Self {
        let software = ctx.info.device_type == wgpu::DeviceType::Cpu;
        let wanted = match preference {
            DisplacementPreference::Auto => !software,
            DisplacementPreference::Workgroup => true,
            DisplacementPreference::Nodes => false,
        };
        if !wanted || largest == 0 {
            return Self::Nodes;
        }
        let nodes =
            largest.div_ceil(WORKGROUP_DISPLACEMENT_QUANTUM) * WORKGROUP_DISPLACEMENT_QUANTUM;
        if workgroup_bytes(nodes) <= ctx.limits.max_compute_workgroup_storage_size as u64 {
            Self::Workgroup { nodes }
        } else {
            Self::Nodes
        }
    }

    /// The name the bench prints.
    pub fn name(self) -> String {
        match self {
            Self::Nodes => "nodes".to_string(),
            Self::Workgroup { nodes } => format!("workgroup ({nodes} nodes)"),
        }
    }
}

/// The pipelines of the GPU path and their layout.
pub struct GpuKernels {
    /// Bind group 0 layout (see [`binding`]).
    pub bind_group_layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// The frame kernel `step_frame`, its displacements in `nodes`.
    pub frame: wgpu::ComputePipeline,
    stages: Vec<OnceLock<wgpu::ComputePipeline>>,
    /// The assembled source of the module (for the workgroup variants).
    source: String,
    /// The frame kernels with the displacements in workgroup memory, by
    /// the array's node count, compiled on first use.
    workgroup_frames: Mutex<Vec<(u32, wgpu::ComputePipeline)>>,
}

impl std::fmt::Debug for GpuKernels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuKernels").finish_non_exhaustive()
    }
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl GpuKernels {
    /// Compiles the shader module and the frame pipeline on `ctx`'s device.
    pub fn new(ctx: &GpuContext) -> Result<Self, GpuError> {
        GpuContext::check_limit(
            "storage buffers per shader stage",
            binding::STORAGE_BUFFERS as u64,
            ctx.limits.max_storage_buffers_per_shader_stage as u64,
        )?;
        GpuContext::check_limit(
            "compute workgroup size x",
            super::layout::WORKGROUP_SIZE as u64,
            ctx.limits.max_compute_workgroup_size_x as u64,
        )?;
        GpuContext::check_limit(
            "compute invocations per workgroup",
            super::layout::WORKGROUP_SIZE as u64,
            ctx.limits.max_compute_invocations_per_workgroup as u64,
        )?;
        GpuContext::check_limit(
            "compute workgroup storage size (bytes)",
            workgroup_bytes(0),
            ctx.limits.max_compute_workgroup_storage_size as u64,
        )?;
        let device = &ctx.device;
        let mut source = shaders::assemble(shaders::FRAME_MODULE)?;
        if !ctx.coherent_storage {
            source = shaders::without_coherent(&source);
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("braidworm:step:module"),
            source: wgpu::ShaderSource::Wgsl(source.clone().into()),
        });
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("braidworm:batch:bind-group-layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: binding::GLOBALS,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage_entry(binding::NODES, false),
                storage_entry(binding::DISTANCE, true),
                storage_entry(binding::BENDS, true),
                storage_entry(binding::HOOPS, true),
                storage_entry(binding::ROBOTS, true),
                storage_entry(binding::COLOURS, true),
                storage_entry(binding::ROBOT_FRAMES, false),
                storage_entry(binding::HOOP_FRAMES, false),
                storage_entry(binding::NODE_LISTS, true),
                storage_entry(binding::CHAMBERS, true),
                storage_entry(binding::DF64_TABLE, true),
                storage_entry(binding::CHAIN_SCRATCH, false),
                storage_entry(binding::COMMANDS, true),
                storage_entry(binding::SENSORS, false),
                storage_entry(binding::BEND_LAMBDA, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("braidworm:batch:pipeline-layout"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let frame = Self::pipeline(device, &pipeline_layout, &module, "step_frame", "step");
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(error.to_string()));
        }
        ctx.take_error()?;
        Ok(GpuKernels {
            bind_group_layout,
            pipeline_layout,
            module,
            frame,
            stages: stage_names().iter().map(|_| OnceLock::new()).collect(),
            source,
            workgroup_frames: Mutex::new(Vec::new()),
        })
    }

    /// The frame kernel for `store`: [`Self::frame`] for `nodes`, or the
    /// kernel with a workgroup displacement array of `store`'s size
    /// (compiled on first use and kept).
    pub fn frame_for(
        &self,
        ctx: &GpuContext,
        store: DisplacementStore,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        let DisplacementStore::Workgroup { nodes } = store else {
            return Ok(self.frame.clone());
        };
        let mut kept = self
            .workgroup_frames
            .lock()
            .map_err(|_| GpuError::Device("workgroup kernel cache poisoned".into()))?;
        if let Some((_, p)) = kept.iter().find(|(n, _)| *n == nodes) {
            return Ok(p.clone());
        }
        let source = shaders::with_workgroup_displacements(&self.source, nodes);
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("braidworm:step-workgroup:module"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        let pipeline = Self::pipeline(
            &ctx.device,
            &self.pipeline_layout,
            &module,
            "step_frame",
            "step-workgroup",
        );
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(error.to_string()));
        }
        ctx.take_error()?;
        kept.push((nodes, pipeline.clone()));
        Ok(pipeline)
    }

    fn pipeline(
        device: &wgpu::Device,
        layout: &wgpu::PipelineLayout,
        module: &wgpu::ShaderModule,
        entry_point: &str,
        name: &str,
    ) -> wgpu::ComputePipeline {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(&format!("braidworm:{name}:pipeline")),
            layout: Some(layout),
            module,
            entry_point: Some(entry_point),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        })
    }

    /// The single-stage pipeline of the stage named `name` (a stage of
    /// the table, or [`METRICS_STAGE`]), compiled on first use.
    pub fn stage(&self, ctx: &GpuContext, name: &str) -> Result<&wgpu::ComputePipeline, GpuError> {
        let index = stage_index(name)
            .ok_or_else(|| GpuError::Shader(format!("no stage named `{name}`")))?;
        let slot = &self.stages[index];
        if let Some(p) = slot.get() {
            return Ok(p);
        }
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let entry_point = format!("{name}_stage");
        let pipeline = Self::pipeline(
            &ctx.device,
            &self.pipeline_layout,
            &self.module,
            &entry_point,
            name,
        );
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(error.to_string()));
        }
        Ok(slot.get_or_init(|| pipeline))
    }
}
