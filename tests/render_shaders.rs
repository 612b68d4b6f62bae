//! Render shader checks that need no GPU: every WGSL module of
//! `shaders/render/` parses and validates with naga (all validation flags),
//! and the Rust Pod twins (`ViewUniform`, `TubeInstance`, `Style`) have the
//! sizes and field offsets naga lays out.

use braidworm::render::pipeline::{assemble, ViewUniform, SHADER_FILES};
use braidworm::render::scene::{Style, TubeInstance};
use std::mem::{offset_of, size_of};

fn parse(name: &str) -> naga::Module {
    let source = match assemble(name) {
        Ok(s) => s,
        Err(e) => panic!("render/{name}.wgsl: {e}"),
    };
    match naga::front::wgsl::parse_str(&source) {
        Ok(module) => module,
        Err(e) => panic!(
            "render/{name}.wgsl does not parse:\n{}",
            e.emit_to_string_with_path(&source, &format!("render/{name}.wgsl (assembled)"))
        ),
    }
}

#[test]
fn every_render_shader_parses_and_validates() {
    for (name, _) in SHADER_FILES {
        if *name == "common" {
            continue; // prepended to the others
        }
        let module = parse(name);
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        );
        if let Err(e) = validator.validate(&module) {
            let source = assemble(name).unwrap_or_default();
            panic!(
                "render/{name}.wgsl does not validate:\n{}",
                e.emit_to_string_with_path(&source, &format!("render/{name}.wgsl (assembled)"))
            );
        }
    }
}

#[test]
fn every_pipeline_finds_its_entry_points() {
    let expect = [
        ("tubes", vec!["vs_main", "fs_main", "vs_shadow"]),
        ("ground", vec!["vs_main", "fs_main"]),
        ("pipe", vec!["vs_main", "fs_inside", "fs_outside"]),
        ("composite", vec!["vs_main", "fs_main"]),
    ];
    for (name, entries) in expect {
        let module = parse(name);
        let names: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        for e in entries {
            assert!(
                names.contains(&e),
                "render/{name}.wgsl lacks {e}; has {names:?}"
            );
        }
    }
}

type RustLayout = (
    &'static str,
    &'static str,
    usize,
    Vec<(&'static str, usize)>,
);

#[test]
fn pod_mirrors_match_naga_layout() {
    macro_rules! fields {
        ($t:ty, $($f:ident),*) => {
            vec![$((stringify!($f), offset_of!($t, $f))),*]
        };
    }
    let layouts: Vec<RustLayout> = vec![
        (
            "tubes",
            "View",
            size_of::<ViewUniform>(),
            fields!(
                ViewUniform,
                view_proj,
                light_view_proj,
                eye,
                light_dir,
                robot_offset,
                background,
                fog,
                pipe_point,
                pipe_axis,
                ground,
                shadow
            ),
        ),
        (
            "tubes",
            "Tube",
            size_of::<TubeInstance>(),
            fields!(TubeInstance, a, b, style, kind),
        ),
        (
            "tubes",
            "Style",
            size_of::<Style>(),
            fields!(Style, colour, radius),
        ),
    ];
    for (file, name, rust_size, rust_fields) in layouts {
        let module = parse(file);
        let mut layouter = naga::proc::Layouter::default();
        if let Err(e) = layouter.update(module.to_ctx()) {
            panic!("naga layouter: {e}");
        }
        let Some((handle, ty)) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
        else {
            panic!("render/{file}.wgsl has no struct {name}");
        };
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is not a struct");
        };
        assert_eq!(
            *span as usize, rust_size,
            "{name}: WGSL size {span}, Rust {rust_size}"
        );
        let stride = layouter[handle].to_stride() as usize;
        assert_eq!(stride, rust_size, "{name}: WGSL array stride {stride}");
        let wgsl: Vec<(&str, usize)> = members
            .iter()
            .map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize))
            .collect();
        // Rust names may carry a leading underscore (padding)
        let rust: Vec<(&str, usize)> = rust_fields
            .iter()
            .map(|(n, o)| (n.trim_start_matches('_'), *o))
            .collect();
        assert_eq!(wgsl, rust, "{name}: WGSL {wgsl:?} vs Rust {rust:?}");
    }
}

#[test]
fn the_unit_index_split_matches_the_host() {
    let module = parse("tubes");
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some("UNIT_INDEX_SHIFT"))
        .expect("tubes.wgsl is assembled with UNIT_INDEX_SHIFT");
    match module.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => {
            assert_eq!(v, braidworm::render::mesh::UNIT_INDEX_SHIFT)
        }
        ref other => panic!("UNIT_INDEX_SHIFT: not a u32 literal: {other:?}"),
    }
}
