//! `braidworm info`: the GPU adapters wgpu finds, with the limits that
//! matter for a batch, and the one `--backend gpu` would use.

use braidworm::gpu::context::{adapter_reports, select_adapter, AdapterReport};
use clap::Args;

/// List every GPU adapter (name, backend, device type, driver, key limits).
///
/// Honours WGPU_BACKEND (e.g. vulkan, gl), WGPU_ADAPTER_NAME and
/// WGPU_POWER_PREF. Without an adapter, `--backend auto` runs on the CPU;
/// `apt-get install mesa-vulkan-drivers` provides a software one (lavapipe).
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Print the adapters as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn print_adapter(i: usize, a: &AdapterReport) {
    outln!("adapter {i}: {}", a.name);
    let rows = [
        ("backend", a.backend.clone()),
        ("device type", a.device_type.clone()),
        ("driver", a.driver.clone()),
        ("driver info", a.driver_info.clone()),
        (
            "max storage buffers per shader stage",
            a.max_storage_buffers_per_shader_stage.to_string(),
        ),
        (
            "max storage buffer binding size",
            format!(
                "{} bytes ({:.0} MiB)",
                a.max_storage_buffer_binding_size,
                a.max_storage_buffer_binding_size as f64 / (1 << 20) as f64
            ),
        ),
        (
            "max buffer size",
            format!(
                "{} bytes ({:.0} MiB)",
                a.max_buffer_size,
                a.max_buffer_size as f64 / (1 << 20) as f64
            ),
        ),
        (
            "max compute workgroup size x",
            a.max_compute_workgroup_size_x.to_string(),
        ),
        (
            "max compute invocations per workgroup",
            a.max_compute_invocations_per_workgroup.to_string(),
        ),
        (
            "max compute workgroups per dimension",
            a.max_compute_workgroups_per_dimension.to_string(),
        ),
        (
            "max compute workgroup storage size",
            format!("{} bytes", a.max_compute_workgroup_storage_size),
        ),
        (
            "coherent storage (@coherent)",
            if a.coherent_storage { "yes" } else { "no" }.to_string(),
        ),
    ];
    let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    for (k, v) in rows {
        outln!("  {k:<width$}  {v}");
    }
}

/// Runs `braidworm info`.
pub fn run(args: InfoArgs) -> anyhow::Result<()> {
    let adapters = adapter_reports();
    let chosen = select_adapter().map(|a| a.get_info().name);
    if args.json {
        let doc = serde_json::json!({
            "adapters": adapters,
            "selected": chosen.as_ref().ok(),
            "selection_error": chosen.as_ref().err().map(|e| e.to_string()),
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    if adapters.is_empty() {
        outln!(
            "no GPU adapter found; `braidworm run` uses the CPU backend. For a software \
             adapter install Mesa's lavapipe: apt-get install mesa-vulkan-drivers"
        );
    }
    for (i, a) in adapters.iter().enumerate() {
        print_adapter(i, a);
    }
    match chosen {
        Ok(name) => outln!("--backend gpu uses: {name}"),
        Err(e) => outln!("--backend gpu: {e}"),
    }
    Ok(())
}
