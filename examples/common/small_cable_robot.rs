//! The small fast robot that steers on its longitudinal cables (docs/control.md
//! "Steering with cables"): 10 cm across, 25 cm long, 8 strands per family,
//! one segment per bar, its wave at 0.3 m/s, told by the heading controller
//! to turn to 90 deg on a cable along each side. Keys on the prototype,
//! shared by `tests/steering.rs`, `examples/heading_cables.rs` and
//! `examples/cable_roll.rs` (each includes this file with `#[path]`).
#![allow(dead_code)]

/// Its body.
pub const BODY: &[(&str, &str)] = &[
    ("geometry.rest_radius", "0.05"),
    ("geometry.length", "0.25"),
    ("geometry.strands_per_family", "8"),
    ("geometry.segments_per_bar", "1"),
    ("actuation.actuators", "6"),
    ("actuation.wave_speed", "0.3"),
];

/// The heading controller on cables (also the prototype's in
/// `examples/heading_cables.rs`).
pub const HEADING: &[(&str, &str)] = &[
    ("control.controller", "\"heading\""),
    ("control.goal_heading_deg", "90"),
    ("control.heading_gain", "3"),
    ("control.max_turn", "1"),
    ("control.min_stroke_time", "0.3"),
    ("control.cable_stroke", "0.9"),
    ("control.cable_slack", "0.5"),
];

/// Its last ring (the cables run from ring 0 to it).
pub const LAST_RING: usize = 22;

/// `control.cables`: a cable along each side of a body of `last + 1`
/// rings, from the tail ring to the head ring.
pub fn sides(last: usize) -> String {
    format!(
        "[{{ from_ring = 0, to_ring = {last}, side = \"left\" }}, \
         {{ from_ring = 0, to_ring = {last}, side = \"right\" }}]"
    )
}

/// Every key of the robot: body, controller and cables.
pub fn keys() -> Vec<(String, String)> {
    BODY.iter()
        .chain(HEADING)
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .chain([("control.cables".to_string(), sides(LAST_RING))])
        .collect()
}
