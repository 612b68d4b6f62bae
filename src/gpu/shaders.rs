//! The WGSL sources in `shaders/`, embedded with `include_str!`, and the
//! tiny `#import NAME` step that assembles a module from them (vello's
//! `shader/shared/` convention): each `#import` line is replaced by the
//! named file, every file is included once, dependencies first.
//!
//! Files: `layout` (generated from src/layout.rs: the shared structs and
//! constants), `common` (bindings, helpers), `control` (hoop targets,
//! mirroring `src/control.rs` and `src/cam.rs`), one per solver stage of
//! the stage table ([`crate::stages::SUBSTEP_STAGES`], named as in
//! `src/cpu/`), `stages` (generated from the table: the substep's stage
//! sequence and every stage's test entry point `<stage>_stage`), `metrics`
//! (end-of-frame re-centring and reductions) and `step` (the frame kernel).

use super::GpuError;
use crate::stages::{wgsl_stage_module, SUBSTEP_STAGES};
use std::borrow::Cow;

/// `(name, source)` of the shader files that are not solver stages.
pub const FIXED_FILES: &[(&str, &str)] = &[
    ("common", include_str!("../../shaders/common.wgsl")),
    ("control", include_str!("../../shaders/control.wgsl")),
    ("metrics", include_str!("../../shaders/metrics.wgsl")),
    ("sensors", include_str!("../../shaders/sensors.wgsl")),
    ("step", include_str!("../../shaders/step.wgsl")),
];

/// The generated module of the stage sequence.
pub const STAGES_MODULE: &str = "stages";

/// The generated module of the shared structs and constants (src/layout.rs).
pub const LAYOUT_MODULE: &str = "layout";

/// The shader file that holds the frame kernel and imports every stage.
pub const FRAME_MODULE: &str = "step";

/// The names of every shader file: the fixed ones, each stage's, and the
/// generated `stages`.
pub fn file_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = FIXED_FILES.iter().map(|(n, _)| *n).collect();
    names.extend(SUBSTEP_STAGES.iter().map(|s| s.name));
    names.push(STAGES_MODULE);
    names.push(LAYOUT_MODULE);
    names
}

/// The source of shader file `name`, without imports resolved.
pub fn source(name: &str) -> Option<Cow<'static, str>> {
    if name == STAGES_MODULE {
        return Some(Cow::Owned(wgsl_stage_module(SUBSTEP_STAGES)));
    }
    if name == LAYOUT_MODULE {
        return Some(Cow::Owned(crate::layout::wgsl_module()));
    }
    FIXED_FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
        .or_else(|| {
            SUBSTEP_STAGES
                .iter()
                .find(|s| s.name == name)
                .map(|s| s.wgsl)
        })
        .map(Cow::Borrowed)
}

/// The attribute that marks a storage buffer whose writes other threads of
/// the workgroup read within the dispatch (`nodes`, shaders/common.wgsl).
pub const COHERENT: &str = "@coherent ";

/// `source` for a device without coherent storage
/// ([`super::GpuContext::coherent_storage`] false): every [`COHERENT`]
/// attribute removed. The kernels then rely on the storage barriers alone,
/// as they did before the attribute (src/gpu/mod.rs, "Barriers").
pub fn without_coherent(source: &str) -> String {
    source.replace(COHERENT, "")
}

/// The declaration of `DISPLACEMENTS_IN_WORKGROUP` in shaders/common.wgsl
/// (false: the displacements live in `nodes`).
pub const DISPLACEMENTS_IN_NODES: &str = "const DISPLACEMENTS_IN_WORKGROUP: bool = false;";

/// The declaration of `WORKGROUP_DISPLACEMENT_FLOATS` in
/// shaders/common.wgsl where the workgroup array is unused.
pub const UNUSED_WORKGROUP_DISPLACEMENTS: &str = "const WORKGROUP_DISPLACEMENT_FLOATS: u32 = 3u;";

/// The assembled module `source` with the substep's displacements in
/// workgroup memory, room for robots of up to `nodes` nodes (12 bytes a
/// node): the frame kernel of a batch whose robots all fit
/// ([`super::kernels::DisplacementStore::Workgroup`]). Panics if `source`
/// lacks either declaration (shaders/common.wgsl changed).
pub fn with_workgroup_displacements(source: &str, nodes: u32) -> String {
    assert!(
        source.contains(DISPLACEMENTS_IN_NODES) && source.contains(UNUSED_WORKGROUP_DISPLACEMENTS),
        "shaders/common.wgsl declares DISPLACEMENTS_IN_WORKGROUP and WORKGROUP_DISPLACEMENT_FLOATS"
    );
    source
        .replace(
            DISPLACEMENTS_IN_NODES,
            "const DISPLACEMENTS_IN_WORKGROUP: bool = true;",
        )
        .replace(
            UNUSED_WORKGROUP_DISPLACEMENTS,
            &format!(
                "const WORKGROUP_DISPLACEMENT_FLOATS: u32 = {}u;",
                3 * nodes.max(1)
            ),
        )
}

/// The module rooted at shader file `name` with every `#import` resolved.
pub fn assemble(name: &str) -> Result<String, GpuError> {
    let mut out = String::new();
    let mut done: Vec<String> = Vec::new();
    let mut stack: Vec<String> = Vec::new();
    include(name, &mut out, &mut done, &mut stack)?;
    Ok(out)
}

fn include(
    name: &str,
    out: &mut String,
    done: &mut Vec<String>,
    stack: &mut Vec<String>,
) -> Result<(), GpuError> {
    if done.iter().any(|d| d == name) {
        return Ok(());
    }
    if stack.iter().any(|d| d == name) {
        return Err(GpuError::Shader(format!(
            "#import cycle: {} -> {name}",
            stack.join(" -> ")
        )));
    }
    let text = source(name)
        .ok_or_else(|| GpuError::Shader(format!("#import {name}: no shader file of that name")))?;
    stack.push(name.to_string());
    let mut body = String::new();
    for line in text.lines() {
        if let Some(dep) = line.trim().strip_prefix("#import ") {
            let dep = dep.trim();
            if source(dep).is_none() {
                return Err(GpuError::Shader(format!(
                    "{name}.wgsl: #import {dep}: no such shader file"
                )));
            }
            include(dep, out, done, stack)?;
        } else {
            body.push_str(line);
            body.push('\n');
        }
    }
    stack.pop();
    out.push_str(&format!("// ---- {name}.wgsl ----\n"));
    out.push_str(&body);
    done.push(name.to_string());
    Ok(())
}
