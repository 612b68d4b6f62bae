//! Shader checks that need no GPU: every WGSL module parses and validates
//! with naga (all validation flags), and the Rust Pod twins in
//! `braidworm::gpu::layout` have the sizes and field offsets naga lays out.

use braidworm::gpu::layout;
use braidworm::gpu::shaders::{assemble, file_names};
use braidworm::stages::{Pass, SUBSTEP_STAGES};
use std::mem::{offset_of, size_of};

fn parse(name: &str) -> naga::Module {
    let source = match assemble(name) {
        Ok(s) => s,
        Err(e) => panic!("{name}.wgsl: {e}"),
    };
    match naga::front::wgsl::parse_str(&source) {
        Ok(module) => module,
        Err(e) => panic!(
            "{name}.wgsl does not parse:\n{}",
            e.emit_to_string_with_path(&source, &format!("{name}.wgsl (assembled)"))
        ),
    }
}

#[test]
fn every_shader_parses_and_validates() {
    for name in file_names() {
        let module = parse(name);
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        );
        if let Err(e) = validator.validate(&module) {
            let source = assemble(name).unwrap_or_default();
            panic!(
                "{name}.wgsl does not validate:\n{}",
                e.emit_to_string_with_path(&source, &format!("{name}.wgsl (assembled)"))
            );
        }
    }
}

#[test]
fn every_stage_has_its_entry_point_and_the_frame_kernel_all() {
    let frame = parse("step");
    let names: Vec<&str> = frame.entry_points.iter().map(|e| e.name.as_str()).collect();
    for stage in SUBSTEP_STAGES {
        assert!(
            names.contains(&stage.entry_point().as_str()),
            "the frame module lacks {}; has {names:?}",
            stage.entry_point()
        );
    }
    assert!(names.contains(&"metrics_stage"));
    assert!(names.contains(&"step_frame"));
    for e in &frame.entry_points {
        assert_eq!(
            e.workgroup_size,
            [layout::WORKGROUP_SIZE, 1, 1],
            "{}",
            e.name
        );
    }
}

/// Every stage file defines the function its pass calls, with the
/// signature the generated substep calls it with (src/stages.rs).
#[test]
fn every_stage_file_defines_its_stage_function() {
    for stage in SUBSTEP_STAGES {
        let module = parse(stage.name);
        let name = stage.wgsl_function();
        let Some((_, f)) = module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(name.as_str()))
        else {
            panic!("{}.wgsl does not define {name}", stage.name);
        };
        let types: Vec<String> = f
            .arguments
            .iter()
            .map(|a| {
                module.types[a.ty]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("{:?}", module.types[a.ty].inner))
            })
            .collect();
        let returns_u32 = f.result.as_ref().is_some_and(|r| {
            matches!(
                module.types[r.ty].inner,
                naga::TypeInner::Scalar(naga::Scalar {
                    kind: naga::ScalarKind::Uint,
                    width: 4
                })
            )
        });
        match stage.pass {
            Pass::Colours => {
                assert_eq!(
                    f.arguments.len(),
                    4,
                    "{name}(robot, lid, step, h): {types:?}"
                );
                assert!(f.result.is_none(), "{name} returns nothing");
            }
            Pass::Nodes => {
                assert_eq!(f.arguments.len(), 3, "{name}(robot, n, h): {types:?}");
                assert!(returns_u32, "{name} returns its contacts as u32");
            }
        }
        assert_eq!(types[0], "RobotTable", "{name}: first argument");
    }
}

/// The callees of every `Call` statement of `function`, in order.
fn calls(module: &naga::Module, function: &str) -> Vec<String> {
    fn walk(module: &naga::Module, block: &naga::Block, out: &mut Vec<String>) {
        for statement in block.iter() {
            match statement {
                naga::Statement::Call { function, .. } => {
                    out.push(module.functions[*function].name.clone().unwrap_or_default())
                }
                naga::Statement::Block(b) => walk(module, b, out),
                naga::Statement::If { accept, reject, .. } => {
                    walk(module, accept, out);
                    walk(module, reject, out);
                }
                naga::Statement::Loop {
                    body, continuing, ..
                } => {
                    walk(module, body, out);
                    walk(module, continuing, out);
                }
                _ => {}
            }
        }
    }
    let body = module
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some(function))
        .map(|(_, f)| &f.body)
        .or_else(|| {
            module
                .entry_points
                .iter()
                .find(|e| e.name == function)
                .map(|e| &e.function.body)
        });
    let mut out = Vec::new();
    if let Some(body) = body {
        walk(module, body, &mut out);
    }
    out
}

/// The frame kernel runs the stages in the table's order: `step_frame`
/// calls the generated substep functions and no stage directly, and they
/// call the stage functions in the table's order (node stages that open a
/// substep run fused at the end of the previous one).
#[test]
fn the_frame_kernel_follows_the_stage_table() {
    let frame = parse("step");
    let stage_fns: Vec<String> = SUBSTEP_STAGES.iter().map(|s| s.wgsl_function()).collect();
    let kernel = calls(&frame, "step_frame");
    for f in &kernel {
        assert!(
            !stage_fns.contains(f),
            "step_frame calls the stage function {f} itself"
        );
    }
    for f in ["substep_open", "substep_body", "substep_close"] {
        assert!(
            kernel.iter().any(|k| k == f),
            "step_frame does not call {f}: {kernel:?}"
        );
    }
    let only_stages = |v: Vec<String>| -> Vec<String> {
        v.into_iter().filter(|f| stage_fns.contains(f)).collect()
    };
    let open = only_stages(calls(&frame, "substep_open"));
    let body = only_stages(calls(&frame, "substep_body"));
    let close = only_stages(calls(&frame, "substep_close"));
    // one substep, as the kernel runs it: open, body, then close without
    // the next substep's opening stages
    let mut sequence = open.clone();
    sequence.extend(body);
    sequence.extend(close[..close.len() - open.len()].iter().cloned());
    assert_eq!(
        sequence, stage_fns,
        "the kernel's substep against the table"
    );
    assert_eq!(
        close[close.len() - open.len()..],
        open[..],
        "the next substep opens as the first"
    );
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
    let mut layouter = naga::proc::Layouter::default();
    if let Err(e) = layouter.update(module.to_ctx()) {
        panic!("naga layouter: {e}");
    }
    for (name, rust_size, rust_fields) in rust_layouts() {
        let (handle, ty) = match module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
        {
            Some(found) => found,
            None => panic!("common.wgsl has no struct {name}"),
        };
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is not a struct in common.wgsl");
        };
        assert_eq!(
            *span as usize, rust_size,
            "{name}: WGSL size {span}, Rust size {rust_size}"
        );
        // As an array element the stride is the size rounded to the alignment.
        let stride = layouter[handle].to_stride() as usize;
        assert_eq!(stride, rust_size, "{name}: WGSL array stride {stride}");
        let wgsl: Vec<(&str, usize)> = members
            .iter()
            .map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize))
            .collect();
        assert_eq!(
            wgsl.len(),
            rust_fields.len(),
            "{name}: WGSL fields {wgsl:?}, Rust fields {rust_fields:?}"
        );
        for ((wn, wo), (rn, ro)) in wgsl.iter().zip(&rust_fields) {
            assert_eq!(wn, rn, "{name}: field order differs");
            assert_eq!(wo, ro, "{name}.{wn}: WGSL offset {wo}, Rust offset {ro}");
        }
    }
}

#[test]
fn shared_constants_match() {
    let module = parse("common");
    let constant = |name: &str| -> u32 {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("common.wgsl has no const {name}"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref other => panic!("{name}: not a u32 literal: {other:?}"),
        }
    };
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
    for name in file_names() {
        let marker = format!("// ---- {name}.wgsl ----");
        assert_eq!(step.matches(&marker).count(), 1, "{name} included once");
    }
    let at = |n: &str| step.find(&format!("// ---- {n}.wgsl ----")).unwrap_or(0);
    assert!(at("common") < at("control"));
    assert!(at("stretch") < at("springs"));
    assert!(at("stretch") < at("stages"));
    assert!(at("metrics") < at("step"));
    assert!(!step.contains("#import"));
    assert!(assemble("no_such_shader").is_err());
}
