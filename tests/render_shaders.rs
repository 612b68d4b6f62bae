//! Render shader checks that need no GPU: every WGSL module of
//! `shaders/render/` parses and validates with naga (all validation flags),
//! and the Rust Pod twins (`ViewUniform`, `TubeInstance`, `Style`) have the
//! sizes and field offsets naga lays out.

mod support;

use braidworm::render::pipeline::{assemble, ViewUniform, SHADER_FILES};
use braidworm::render::scene::{Style, TubeInstance};
use std::mem::{offset_of, size_of};
use support::wgsl;

/// The assembled source of `shaders/render/NAME.wgsl`.
fn source(name: &str) -> String {
    match assemble(name) {
        Ok(s) => s,
        Err(e) => panic!("render/{name}.wgsl: {e}"),
    }
}

fn parse(name: &str) -> naga::Module {
    wgsl::parse(&format!("render/{name}.wgsl"), &source(name))
}

#[test]
fn every_render_shader_parses_and_validates() {
    for (name, _) in SHADER_FILES {
        if *name == "common" {
            continue; // prepended to the others
        }
        let source = source(name);
        let label = format!("render/{name}.wgsl");
        let module = wgsl::parse(&label, &source);
        wgsl::validate(&label, &source, &module);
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
        let names = wgsl::entry_points(&module);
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
                shadow,
                route_offset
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
        // Rust names may carry a leading underscore (padding)
        let rust: Vec<(&str, usize)> = rust_fields
            .iter()
            .map(|(n, o)| (n.trim_start_matches('_'), *o))
            .collect();
        wgsl::assert_struct_layout(
            &format!("render/{file}.wgsl"),
            &module,
            name,
            rust_size,
            &rust,
        );
    }
}

#[test]
fn the_unit_index_split_matches_the_host() {
    let module = parse("tubes");
    assert_eq!(
        wgsl::u32_constant("render/tubes.wgsl", &module, "UNIT_INDEX_SHIFT"),
        braidworm::render::mesh::UNIT_INDEX_SHIFT
    );
}
