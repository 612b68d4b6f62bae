//! The WGSL sources in `shaders/`, embedded with `include_str!`, and the
//! tiny `#import NAME` step that assembles a module from them (vello's
//! `shader/shared/` convention): each `#import` line is replaced by the
//! named file, every file is included once, dependencies first.
//!
//! Files: `common` (structs, bindings, helpers), one per solver stage with
//! the names of `src/cpu/` (`predict`, `stretch`, `bend`, `springs`,
//! `hoops`, `volume`, `contact`, `pipe`, `finalize`), `control` (hoop targets, mirroring
//! `src/control.rs` and `src/cam.rs`), `metrics` (end-of-frame re-centring
//! and reductions) and `step` (the frame kernel that runs them all). Every
//! stage file also holds a one-stage entry point (`<stage>_stage`) used by
//! the parity tests.

use super::GpuError;

/// `(name, source)` of every shader file, in dependency order.
pub const SHADER_FILES: &[(&str, &str)] = &[
    ("common", include_str!("../../shaders/common.wgsl")),
    ("control", include_str!("../../shaders/control.wgsl")),
    ("predict", include_str!("../../shaders/predict.wgsl")),
    ("stretch", include_str!("../../shaders/stretch.wgsl")),
    ("bend", include_str!("../../shaders/bend.wgsl")),
    ("springs", include_str!("../../shaders/springs.wgsl")),
    ("hoops", include_str!("../../shaders/hoops.wgsl")),
    ("volume", include_str!("../../shaders/volume.wgsl")),
    ("contact", include_str!("../../shaders/contact.wgsl")),
    ("pipe", include_str!("../../shaders/pipe.wgsl")),
    ("finalize", include_str!("../../shaders/finalize.wgsl")),
    ("metrics", include_str!("../../shaders/metrics.wgsl")),
    ("step", include_str!("../../shaders/step.wgsl")),
];

/// The shader file that holds the frame kernel and imports every stage.
pub const FRAME_MODULE: &str = "step";

/// The source of shader file `name`, without imports resolved.
pub fn source(name: &str) -> Option<&'static str> {
    SHADER_FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
}

/// The module rooted at shader file `name` with every `#import` resolved.
pub fn assemble(name: &str) -> Result<String, GpuError> {
    let mut out = String::new();
    let mut done: Vec<&str> = Vec::new();
    let mut stack: Vec<&str> = Vec::new();
    include(name, &mut out, &mut done, &mut stack)?;
    Ok(out)
}

fn include<'a>(
    name: &'a str,
    out: &mut String,
    done: &mut Vec<&'a str>,
    stack: &mut Vec<&'a str>,
) -> Result<(), GpuError> {
    if done.contains(&name) {
        return Ok(());
    }
    if stack.contains(&name) {
        return Err(GpuError::Shader(format!(
            "#import cycle: {} -> {name}",
            stack.join(" -> ")
        )));
    }
    let (file, text) = SHADER_FILES
        .iter()
        .find(|(n, _)| *n == name)
        .copied()
        .ok_or_else(|| GpuError::Shader(format!("#import {name}: no shader file of that name")))?;
    stack.push(file);
    let mut body = String::new();
    for line in text.lines() {
        if let Some(dep) = line.trim().strip_prefix("#import ") {
            let dep = dep.trim();
            let dep_name = SHADER_FILES
                .iter()
                .find(|(n, _)| *n == dep)
                .map(|(n, _)| *n)
                .ok_or_else(|| {
                    GpuError::Shader(format!("{file}.wgsl: #import {dep}: no such shader file"))
                })?;
            include(dep_name, out, done, stack)?;
        } else {
            body.push_str(line);
            body.push('\n');
        }
    }
    stack.pop();
    out.push_str(&format!("// ---- {file}.wgsl ----\n"));
    out.push_str(&body);
    done.push(file);
    Ok(())
}
