//! Shader checks that need no GPU: every WGSL module parses and validates
//! with naga (all validation flags), and the Rust Pod twins in
//! `braidworm::gpu::layout` have the sizes and field offsets naga lays out.

mod support;

use braidworm::gpu::layout;
use braidworm::gpu::shaders::{assemble, SHADER_FILES};
use std::mem::{offset_of, size_of};
use support::wgsl;

/// The assembled source of `shaders/NAME.wgsl`.
fn source(name: &str) -> String {
    match assemble(name) {
        Ok(s) => s,
        Err(e) => panic!("{name}.wgsl: {e}"),
    }
}

fn parse(name: &str) -> naga::Module {
    wgsl::parse(&format!("{name}.wgsl"), &source(name))
}

#[test]
fn every_shader_parses_and_validates() {
    for (name, _) in SHADER_FILES {
        let source = source(name);
        let label = format!("{name}.wgsl");
        let module = wgsl::parse(&label, &source);
        wgsl::validate(&label, &source, &module);
    }
}

#[test]
fn every_stage_has_its_entry_point_and_the_frame_kernel_all() {
    let frame = parse("step");
    let names = wgsl::entry_points(&frame);
    for stage in braidworm::gpu::Stage::ALL {
        assert!(
            names.contains(&stage.entry_point()),
            "step.wgsl lacks {}; has {names:?}",
            stage.entry_point()
        );
        let module = parse(stage.name());
        assert!(
            module
                .entry_points
                .iter()
                .any(|e| e.name == stage.entry_point()),
            "{}.wgsl lacks its entry point {}",
            stage.name(),
            stage.entry_point()
        );
        for e in &module.entry_points {
            assert_eq!(
                e.workgroup_size,
                [layout::WORKGROUP_SIZE, 1, 1],
                "{}",
                e.name
            );
        }
    }
    assert!(names.contains(&"step_frame"));
}

/// A struct's name, Rust size and Rust field offsets by name.
type RustLayout = (&'static str, usize, Vec<(&'static str, usize)>);

fn rust_layouts() -> Vec<RustLayout> {
    use layout::*;
    macro_rules! fields {
        ($t:ty, $($f:ident),*) => {
            vec![$((stringify!($f), offset_of!($t, $f))),*]
        };
    }
    vec![
        (
            "Globals",
            size_of::<Globals>(),
            fields!(
                Globals,
                total_nodes,
                robot_count,
                substeps,
                dispatch_width,
                h,
                trig_table,
                opaque_zero,
                chunk_flags
            ),
        ),
        (
            "DistanceConstraint",
            size_of::<DistanceConstraint>(),
            fields!(DistanceConstraint, a, b, rest_length, compliance),
        ),
        (
            "BendConstraint",
            size_of::<BendConstraint>(),
            fields!(BendConstraint, a, b, c, rest_sagitta, compliance),
        ),
        (
            "Hoop",
            size_of::<Hoop>(),
            fields!(
                Hoop,
                path_start,
                path_len,
                flags,
                rest_perimeter,
                max_shortening,
                compliance,
                phase_offset
            ),
        ),
        (
            "RobotTable",
            size_of::<RobotTable>(),
            fields!(
                RobotTable,
                node_start,
                node_count,
                tracked_node,
                flags,
                stretch_colours,
                stretch_colour_count,
                bend_colours,
                bend_colour_count,
                spring_colours,
                spring_colour_count,
                hoop_start,
                hoop_count,
                gravity,
                contact_radius,
                mu_static,
                mu_kinetic,
                damping,
                waveform,
                table_start,
                table_len,
                cycles_per_step,
                cam_a,
                cam_b,
                cam_d,
                cam_e,
                ramp_rate,
                response_lag,
                chamber_start,
                chamber_count,
                ring_start,
                ring_size,
                pipe_radius,
                pipe_axis,
                mu_static_backward,
                mu_static_lateral,
                mu_kinetic_backward,
                mu_kinetic_lateral,
                node_rings,
                _pad
            ),
        ),
        (
            "RobotFrame",
            size_of::<RobotFrame>(),
            fields!(
                RobotFrame,
                mass_moment,
                residual_moment,
                tracked_position,
                tracked_residual,
                tracked_velocity,
                shift,
                step,
                max_strand_strain,
                finite,
                contact_sum,
                _pad
            ),
        ),
        (
            "HoopFrame",
            size_of::<HoopFrame>(),
            fields!(
                HoopFrame,
                tension,
                shortening,
                peak_tension,
                work,
                work_compensation,
                target_length,
                activation,
                _pad
            ),
        ),
    ]
}

#[test]
fn pod_mirrors_match_naga_layout() {
    let module = parse("common");
    for (name, rust_size, rust_fields) in rust_layouts() {
        wgsl::assert_struct_layout("common.wgsl", &module, name, rust_size, &rust_fields);
    }
}

#[test]
fn shared_constants_match() {
    let module = parse("common");
    let constant = |name: &str| wgsl::u32_constant("common.wgsl", &module, name);
    assert_eq!(constant("WORKGROUP_SIZE"), layout::WORKGROUP_SIZE);
    assert_eq!(constant("MAX_HOOP_PATH"), layout::MAX_HOOP_PATH);
    assert_eq!(constant("ROBOT_GROUND"), layout::ROBOT_GROUND);
    assert_eq!(constant("ROBOT_PIPE"), layout::ROBOT_PIPE);
    assert_eq!(constant("ROBOT_SETAE"), layout::ROBOT_SETAE);
    assert_eq!(constant("ROBOT_PUSH"), layout::ROBOT_PUSH);
    assert_eq!(constant("ROBOT_LAG"), layout::ROBOT_LAG);
    assert_eq!(constant("CHAMBER_WORDS"), layout::CHAMBER_WORDS);
    assert_eq!(constant("CHUNK_FIRST"), layout::CHUNK_FIRST);
    assert_eq!(constant("CHUNK_LAST"), layout::CHUNK_LAST);
    assert_eq!(constant("NOT_ON_A_RING"), layout::NOT_ON_A_RING);
    assert_eq!(constant("MAX_VOLUME_RINGS"), layout::MAX_VOLUME_RINGS);
    assert_eq!(constant("HOOP_CLOSED"), layout::HOOP_CLOSED);
    assert_eq!(constant("HOOP_FAILED"), layout::HOOP_FAILED);
    assert_eq!(constant("WAVEFORM_CAM"), layout::WAVEFORM_CAM);
    assert_eq!(constant("WAVEFORM_SINE"), layout::WAVEFORM_SINE);
    assert_eq!(constant("WAVEFORM_TABLE"), layout::WAVEFORM_TABLE);
}

#[test]
fn imports_resolve_once_in_dependency_order() {
    let step = assemble("step").unwrap_or_default();
    for (name, _) in SHADER_FILES {
        let marker = format!("// ---- {name}.wgsl ----");
        assert_eq!(step.matches(&marker).count(), 1, "{name} included once");
    }
    let at = |n: &str| step.find(&format!("// ---- {n}.wgsl ----")).unwrap_or(0);
    assert!(at("common") < at("control"));
    assert!(at("stretch") < at("springs"));
    assert!(at("metrics") < at("step"));
    assert!(!step.contains("#import"));
    assert!(assemble("no_such_shader").is_err());
}
