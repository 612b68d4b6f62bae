//! WGSL checks with naga, no GPU needed: parsing and validating an
//! assembled module, the layout of its structs, its `u32` constants.

/// `source` (the assembled module `label`, e.g. "render/tubes.wgsl")
/// parsed; panics with naga's report otherwise.
#[track_caller]
pub fn parse(label: &str, source: &str) -> naga::Module {
    match naga::front::wgsl::parse_str(source) {
        Ok(module) => module,
        Err(e) => panic!(
            "{label} does not parse:\n{}",
            e.emit_to_string_with_path(source, &format!("{label} (assembled)"))
        ),
    }
}

/// Validates `module` (parsed from `source`) with every validation flag;
/// panics with naga's report otherwise.
#[track_caller]
pub fn validate(label: &str, source: &str, module: &naga::Module) {
    let mut validator = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default()
            | naga::valid::Capabilities::MEMORY_DECORATION_COHERENT,
    );
    if let Err(e) = validator.validate(module) {
        panic!(
            "{label} does not validate:\n{}",
            e.emit_to_string_with_path(source, &format!("{label} (assembled)"))
        );
    }
}

/// Names of the entry points of `module`.
pub fn entry_points(module: &naga::Module) -> Vec<&str> {
    module
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect()
}

/// Checks that struct `name` of `module` has the size, array stride, field
/// names, field order and field offsets (bytes) of its Rust twin.
#[track_caller]
pub fn assert_struct_layout(
    label: &str,
    module: &naga::Module,
    name: &str,
    rust_size: usize,
    rust_fields: &[(&str, usize)],
) {
    let mut layouter = naga::proc::Layouter::default();
    if let Err(e) = layouter.update(module.to_ctx()) {
        panic!("naga layouter: {e}");
    }
    let Some((handle, ty)) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
    else {
        panic!("{label} has no struct {name}");
    };
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is not a struct in {label}");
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
    for ((wn, wo), (rn, ro)) in wgsl.iter().zip(rust_fields) {
        assert_eq!(
            wn, rn,
            "{name}: field order differs: WGSL {wgsl:?}, Rust {rust_fields:?}"
        );
        assert_eq!(wo, ro, "{name}.{wn}: WGSL offset {wo}, Rust offset {ro}");
    }
}

/// The value of `const NAME: u32` of `module`; panics when it is missing
/// or not a `u32` literal.
#[track_caller]
pub fn u32_constant(label: &str, module: &naga::Module, name: &str) -> u32 {
    let Some((_, c)) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
    else {
        panic!("{label} has no const {name}");
    };
    match module.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        ref other => panic!("{name}: not a u32 literal: {other:?}"),
    }
}
