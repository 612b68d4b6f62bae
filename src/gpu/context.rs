//! Adapter and device choice through wgpu 30.
//!
//! The instance honours wgpu's environment variables: `WGPU_BACKEND`
//! (e.g. `vulkan`, `gl`; [`wgpu::Backends::from_env`]), `WGPU_POWER_PREF`
//! ([`wgpu::PowerPreference::from_env`]) and `WGPU_ADAPTER_NAME` (a
//! case-insensitive substring of the adapter's name, as
//! [`wgpu::util::initialize_adapter_from_env`] matches it; an unmatched name
//! is an error here instead of wgpu's panic). The device is requested with
//! the adapter's own limits (docs/physics.md, "Solver": "request the adapter's own
//! limits"), and each batch is checked against them
//! ([`GpuError::LimitsExceeded`]).

use super::GpuError;
use std::sync::{Arc, Mutex};

/// One adapter as `braidworm info` prints it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AdapterReport {
    /// Adapter name.
    pub name: String,
    /// Backend (Vulkan, Gl, ...).
    pub backend: String,
    /// Device type (DiscreteGpu, Cpu, ...).
    pub device_type: String,
    /// Driver name.
    pub driver: String,
    /// Driver details.
    pub driver_info: String,
    /// `max_storage_buffers_per_shader_stage`.
    pub max_storage_buffers_per_shader_stage: u32,
    /// `max_storage_buffer_binding_size`, bytes.
    pub max_storage_buffer_binding_size: u64,
    /// `max_buffer_size`, bytes.
    pub max_buffer_size: u64,
    /// `max_compute_workgroup_size_x`.
    pub max_compute_workgroup_size_x: u32,
    /// `max_compute_invocations_per_workgroup`.
    pub max_compute_invocations_per_workgroup: u32,
    /// `max_compute_workgroups_per_dimension`.
    pub max_compute_workgroups_per_dimension: u32,
    /// `max_compute_workgroup_storage_size`, bytes.
    pub max_compute_workgroup_storage_size: u32,
    /// Whether the adapter has wgpu's `MEMORY_DECORATION_COHERENT`
    /// ([`GpuContext::coherent_storage`]).
    pub coherent_storage: bool,
}

impl AdapterReport {
    /// The report of `adapter`.
    pub fn of(adapter: &wgpu::Adapter) -> Self {
        let info = adapter.get_info();
        let limits = adapter.limits();
        AdapterReport {
            name: info.name,
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: info.driver,
            driver_info: info.driver_info,
            max_storage_buffers_per_shader_stage: limits.max_storage_buffers_per_shader_stage,
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_compute_workgroup_size_x: limits.max_compute_workgroup_size_x,
            max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_compute_workgroup_storage_size: limits.max_compute_workgroup_storage_size,
            coherent_storage: adapter
                .features()
                .contains(wgpu::Features::MEMORY_DECORATION_COHERENT),
        }
    }
}

/// Switches off Mesa's device-select Vulkan layer (`NODEVICE_SELECT=1`)
/// unless the user set that variable. The layer looks for a Wayland display
/// to order the GPUs and, on a headless machine, prints "error:
/// XDG_RUNTIME_DIR is invalid or not set" to stderr; braidworm never
/// presents to a display, so the layer has nothing to choose. Changes the
/// process environment: call it at program start, before any thread runs
/// (the CLI does).
pub fn quiet_headless_vulkan() {
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
}

/// The backends to search: `WGPU_BACKEND` when set, else every backend.
pub fn backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all())
}

/// A wgpu instance on `backends`, its other options from the environment
/// (`WGPU_VALIDATION`, `WGPU_DEBUG`, ...).
pub fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    descriptor.backends = backends;
    wgpu::Instance::new(descriptor)
}

/// Every adapter of every enabled backend.
pub fn enumerate_adapters() -> Vec<wgpu::Adapter> {
    let backends = backends();
    pollster::block_on(instance(backends).enumerate_adapters(backends))
}

/// Reports of every adapter found.
pub fn adapter_reports() -> Vec<AdapterReport> {
    enumerate_adapters().iter().map(AdapterReport::of).collect()
}

/// Chooses an adapter: the one `WGPU_ADAPTER_NAME` names, else wgpu's
/// default for `WGPU_POWER_PREF` (high performance when unset). Without
/// `WGPU_BACKEND` the primary backends (Vulkan, Metal, DX12) are tried
/// first and GL only when they have no adapter, so a machine with Vulkan
/// never initialises EGL.
pub fn select_adapter() -> Result<wgpu::Adapter, GpuError> {
    let all = backends();
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        let adapters = pollster::block_on(instance(all).enumerate_adapters(all));
        let needle = wanted.to_lowercase();
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&needle))
            .ok_or_else(|| GpuError::AdapterNotFound {
                wanted,
                found: if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                },
            });
    }
    let options = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::from_env()
            .unwrap_or(wgpu::PowerPreference::HighPerformance),
        force_fallback_adapter: false,
        compatible_surface: None,
        ..Default::default()
    };
    let primary = all & wgpu::Backends::PRIMARY;
    let rest = all - primary;
    for tier in [primary, rest] {
        if tier.is_empty() {
            continue;
        }
        if let Ok(adapter) = pollster::block_on(instance(tier).request_adapter(&options)) {
            return Ok(adapter);
        }
    }
    Err(GpuError::NoAdapter {
        backends: format!("{all:?}"),
    })
}

/// A device and its queue, with errors captured instead of panicking.
pub struct GpuContext {
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device (created with the adapter's limits).
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description.
    pub info: wgpu::AdapterInfo,
    /// The device's limits.
    pub limits: wgpu::Limits,
    /// Whether the device was opened with wgpu's
    /// `MEMORY_DECORATION_COHERENT` (every Vulkan, DX12 and GLES adapter,
    /// Metal from 3.2): the kernels' `@coherent` storage (shaders/common.wgsl).
    pub coherent_storage: bool,
    /// The first uncaptured device error (validation, out of memory), if any.
    errors: Arc<Mutex<Option<String>>>,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.info.name)
            .field("backend", &self.info.backend)
            .finish()
    }
}

impl GpuContext {
    /// Opens the adapter chosen by [`select_adapter`].
    pub fn new() -> Result<Self, GpuError> {
        Self::from_adapter(select_adapter()?)
    }

    /// Opens a device on `adapter` with the adapter's own limits.
    pub fn from_adapter(adapter: wgpu::Adapter) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let coherent = adapter.features() & wgpu::Features::MEMORY_DECORATION_COHERENT;
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("braidworm:device"),
            required_features: coherent,
            required_limits: adapter.limits(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&descriptor)).map_err(|source| {
                GpuError::RequestDevice {
                    adapter: info.name.clone(),
                    source,
                }
            })?;
        let errors = Arc::new(Mutex::new(None::<String>));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            if let Ok(mut slot) = sink.lock() {
                slot.get_or_insert_with(|| error.to_string());
            }
        }));
        let limits = device.limits();
        Ok(GpuContext {
            adapter,
            device,
            queue,
            info,
            limits,
            coherent_storage: !coherent.is_empty(),
            errors,
        })
    }

    /// A one-line description: name, backend, device type.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }

    /// Returns (and clears) the first device error seen since the last call.
    pub fn take_error(&self) -> Result<(), GpuError> {
        match self.errors.lock() {
            Ok(mut slot) => match slot.take() {
                Some(message) => Err(GpuError::Device(message)),
                None => Ok(()),
            },
            Err(_) => Err(GpuError::Device("device error slot poisoned".into())),
        }
    }

    /// Checks `needed <= available` for one limit.
    pub fn check_limit(what: &str, needed: u64, available: u64) -> Result<(), GpuError> {
        if needed > available {
            Err(GpuError::LimitsExceeded {
                what: what.to_string(),
                needed,
                available,
            })
        } else {
            Ok(())
        }
    }
}

impl GpuContext {
    /// Maps `buffer` for reading once submission `index` is done, blocking
    /// until the mapping completes; `what` names the buffer in errors. The
    /// caller reads `buffer.get_mapped_range(..)` and then unmaps it.
    pub fn map_read_blocking(
        &self,
        buffer: &wgpu::Buffer,
        index: wgpu::SubmissionIndex,
        what: &'static str,
    ) -> Result<(), GpuError> {
        let done: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>> =
            Arc::new(Mutex::new(None));
        let sink = done.clone();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            if let Ok(mut slot) = sink.lock() {
                *slot = Some(result);
            }
        });
        let poll_error = |e: wgpu::PollError| GpuError::ReadBack {
            what,
            reason: e.to_string(),
        };
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(poll_error)?;
        let result = await_callback(&self.device, &done).map_err(poll_error)?;
        match result {
            Some(Ok(())) => Ok(()),
            Some(Err(e)) => Err(GpuError::ReadBack {
                what,
                reason: e.to_string(),
            }),
            None => Err(GpuError::ReadBack {
                what,
                reason: "the mapping never completed".into(),
            }),
        }
    }
}

/// Waits until a map callback has stored its result in `slot` (and takes
/// it). The device is polled until then: with several threads polling one
/// device (tests, a sweep beside a render), another thread's poll may be
/// running this buffer's callback when ours returns, so one poll is not
/// enough. Gives up (`Ok(None)`) after a minute.
pub fn await_callback<T>(
    device: &wgpu::Device,
    slot: &std::sync::Mutex<Option<T>>,
) -> Result<Option<T>, wgpu::PollError> {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    loop {
        if let Some(result) = slot.lock().ok().and_then(|mut d| d.take()) {
            return Ok(Some(result));
        }
        if std::time::Instant::now() > deadline {
            return Ok(None);
        }
        device.poll(wgpu::PollType::wait_indefinitely())?;
        if let Some(result) = slot.lock().ok().and_then(|mut d| d.take()) {
            return Ok(Some(result));
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
}
