//! Shader checks that need no GPU: every WGSL module parses and validates
//! with naga (all validation flags), the frame kernel follows the stage
//! table, and the shared structs of `braidworm::layout` have the sizes and
//! field offsets naga lays out.

mod support;

use braidworm::gpu::layout;
use braidworm::gpu::shaders::{assemble, file_names};
use braidworm::stages::{Pass, SUBSTEP_STAGES};

fn parse(name: &str) -> naga::Module {
    let source = match assemble(name) {
        Ok(s) => s,
        Err(e) => panic!("{name}.wgsl: {e}"),
    };
    support::wgsl::parse(&format!("{name}.wgsl"), &source)
}

#[test]
fn every_shader_parses_and_validates() {
    for name in file_names() {
        let module = parse(name);
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default()
                | naga::valid::Capabilities::MEMORY_DECORATION_COHERENT,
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

/// The node array, through which threads hand displacements to each other
/// at every colour, is the one coherent storage buffer of the frame kernel
/// (issue 18: without the decoration, a write need not be visible to
/// another invocation of the dispatch); on a device without coherent
/// storage the attribute is dropped and the module validates without the
/// capability, which the marked module needs.
#[test]
fn the_node_array_is_coherent_storage_where_the_device_allows() {
    let module = parse("step");
    let coherent: Vec<&str> = module
        .global_variables
        .iter()
        .filter(|(_, v)| {
            v.memory_decorations
                .contains(naga::MemoryDecorations::COHERENT)
        })
        .filter_map(|(_, v)| v.name.as_deref())
        .collect();
    assert_eq!(coherent, ["nodes"]);
    let plain = || {
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
    };
    assert!(
        plain().validate(&module).is_err(),
        "@coherent validated without the capability"
    );
    let source = braidworm::gpu::shaders::without_coherent(&assemble("step").unwrap());
    let stripped = support::wgsl::parse("step.wgsl without @coherent", &source);
    assert!(stripped
        .global_variables
        .iter()
        .all(|(_, v)| v.memory_decorations.is_empty()));
    if let Err(e) = plain().validate(&stripped) {
        panic!("step.wgsl without @coherent does not validate: {e}");
    }
}

/// The top-level functions of an assembled module, `(name, body)`: each
/// `fn NAME(` at the start of a line, its body from the first `{` to the
/// `}` that closes it at the start of a line (the layout of every file in
/// shaders/).
fn functions(source: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = source;
    while let Some(at) = rest.find("\nfn ") {
        let text = &rest[at + 4..];
        let name = text[..text.find('(').unwrap()].trim().to_string();
        let end = text.find("\n}\n").unwrap_or(text.len());
        let open = text.find('{').unwrap_or(end).min(end);
        out.push((name, text[open..end].to_string()));
        rest = &text[end..];
    }
    out
}

/// Every compute entry point that adds to a workgroup atomic (itself or
/// through the functions it calls) first clears every workgroup atomic it
/// uses, with one of the reset functions, before any other atomic access
/// (issue 18: explicitly, not by the zero-initialisation of workgroup
/// memory).
#[test]
fn every_entry_point_clears_its_workgroup_atomics_first() {
    let source = assemble("step").unwrap();
    let module = parse("step");
    let atomics: Vec<String> = module
        .global_variables
        .iter()
        .filter(|(_, v)| {
            v.space == naga::AddressSpace::WorkGroup
                && matches!(module.types[v.ty].inner, naga::TypeInner::Atomic(_))
        })
        .filter_map(|(_, v)| v.name.clone())
        .collect();
    assert!(atomics.len() >= 2, "workgroup atomics: {atomics:?}");
    let fns = functions(&source);
    let direct = |body: &str| -> Vec<String> {
        atomics
            .iter()
            .filter(|a| body.contains(&format!("&{a}")))
            .cloned()
            .collect()
    };
    // the atomics each function reaches, to a fixed point over calls
    let mut reach: std::collections::HashMap<&str, Vec<String>> =
        fns.iter().map(|(n, b)| (n.as_str(), direct(b))).collect();
    loop {
        let mut changed = false;
        for (name, body) in &fns {
            for (callee, _) in &fns {
                if callee != name && body.contains(&format!("{callee}(")) {
                    let theirs = reach[callee.as_str()].clone();
                    let mine = reach.get_mut(name.as_str()).unwrap();
                    for a in theirs {
                        if !mine.contains(&a) {
                            mine.push(a);
                            changed = true;
                        }
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    let resets: Vec<&str> = fns
        .iter()
        .map(|(n, _)| n.as_str())
        .filter(|n| n.starts_with("reset_"))
        .collect();
    let mut checked = 0;
    for entry in module.entry_points.iter().map(|e| e.name.as_str()) {
        let used = &reach[entry];
        if used.is_empty() {
            continue;
        }
        let body = &fns.iter().find(|(n, _)| n == entry).unwrap().1;
        // the first call in the body of any function that touches atomics
        let first = fns
            .iter()
            .filter(|(n, _)| !reach[n.as_str()].is_empty())
            .filter_map(|(n, _)| body.find(&format!("{n}(")).map(|at| (at, n.as_str())))
            .chain(body.find("atomic").map(|at| (at, "an atomic builtin")))
            .min()
            .unwrap();
        assert!(
            resets.contains(&first.1),
            "{entry}: {} is reached before any reset of {used:?}",
            first.1
        );
        let reset_body = &fns.iter().find(|(n, _)| n == first.1).unwrap().1;
        for a in used {
            assert!(
                reset_body.contains(&format!("atomicStore(&{a}, 0u)")),
                "{entry}: {} does not clear {a}",
                first.1
            );
        }
        checked += 1;
    }
    // the frame kernel, the metrics entry point and the node stages'
    assert!(checked >= 3, "{checked} entry points use workgroup atomics");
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

/// The buffers the stage table names are bindings of the shaders.
#[test]
fn the_stage_table_names_real_buffers() {
    let frame = parse("step");
    let globals: Vec<&str> = frame
        .global_variables
        .iter()
        .filter_map(|(_, g)| g.name.as_deref())
        .collect();
    for stage in SUBSTEP_STAGES {
        for b in stage.reads.iter().chain(stage.writes) {
            assert!(
                globals.contains(&b.name()),
                "{}: no binding `{}` in the shaders ({globals:?})",
                stage.name,
                b.name()
            );
        }
    }
}

/// ARCHITECTURE.md holds the stage table as the code has it
/// (`cargo run --release --example print_stage_table` prints it).
#[test]
fn architecture_md_holds_the_stage_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/ARCHITECTURE.md");
    let doc = std::fs::read_to_string(path).unwrap_or_default();
    let table = braidworm::stages::markdown_table();
    assert!(
        doc.contains(&table),
        "ARCHITECTURE.md lacks the current stage table; paste:\n{table}"
    );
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

/// Every shared struct (src/layout.rs), found by reflection on both
/// sides: Rust's fields and offsets come from the struct's definition,
/// WGSL's from naga's layout of the assembled module.
#[test]
fn shared_structs_match_naga_layout() {
    let module = parse("common");
    let shared = layout::shared_structs();
    assert!(shared.len() >= 10, "every shared struct is listed");
    for (name, rust_size, rust_fields) in shared {
        let rust: Vec<(&str, usize)> = rust_fields.iter().map(|f| (f.name, f.offset)).collect();
        support::wgsl::assert_struct_layout("the shaders", &module, name, rust_size, &rust);
    }
}

/// Every shared constant reads back from the WGSL with Rust's exact value
/// (f32 bits included).
#[test]
fn shared_constants_match() {
    let module = parse("common");
    let constants = layout::shared_constants();
    assert!(constants.len() >= 15);
    for (name, value, _) in constants {
        let Some((_, c)) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
        else {
            panic!("the shaders have no const {name}");
        };
        match (&module.global_expressions[c.init], value) {
            (naga::Expression::Literal(naga::Literal::U32(v)), layout::ConstValue::U32(r)) => {
                assert_eq!(*v, r, "{name}")
            }
            (naga::Expression::Literal(naga::Literal::F32(v)), layout::ConstValue::F32(r)) => {
                assert_eq!(v.to_bits(), r.to_bits(), "{name}: {v} against {r}")
            }
            (other, r) => panic!("{name}: WGSL {other:?}, Rust {r:?}"),
        }
    }
    // the CPU's limits are the shared ones
    assert_eq!(
        braidworm::cpu::hoops::MAX_HOOP_PATH,
        layout::MAX_HOOP_PATH as usize
    );
    assert_eq!(
        braidworm::state::RECENTRE_QUANTUM,
        layout::RECENTRE_QUANTUM as f64
    );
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
