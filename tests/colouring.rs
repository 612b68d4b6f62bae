//! Constraints of one colour run in parallel on the GPU, so no two of
//! them may share a node: every shipped scenario's model is conflict-free,
//! and a model with two hoops on one ring (or two stretch constraints of
//! one colour on one node) is refused before it reaches the device.

mod support;

use braidworm::gpu::buffers::PackedBatch;
use braidworm::model::Model;
use support::scenarios::{model_of, prototype, scenario};

const SHIPPED: [&str; 6] = [
    "prototype",
    "continuous",
    "segmented_2d",
    "water_main",
    "sma_1cm",
    "hydraulic",
];

#[test]
fn every_shipped_scenario_is_conflict_free() {
    for name in SHIPPED {
        let path = format!(
            "{}/assets/scenarios/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(&path).unwrap();
        let model = model_of(&scenario(&text, &[]));
        assert_eq!(model.check_colouring(), Ok(()), "{name}");
    }
}

fn with_second_hoop_on_the_first_ring(mut model: Model) -> Model {
    let copy = model.hoops[0];
    model.hoops.insert(1, copy);
    model.robots[0].hoops.end += 1;
    model
}

#[test]
fn two_hoops_on_one_ring_are_refused() {
    let model = with_second_hoop_on_the_first_ring(model_of(&prototype(&[])));
    let conflict = model.check_colouring().unwrap_err();
    assert_eq!(conflict.set, "hoops");
    assert_eq!(conflict.robot, 0);
    let first = model.hoop_nodes[model.hoops[0].path_start as usize];
    assert_eq!(conflict.node, first);
    let message = PackedBatch::pack(&model, 1e-4, 1, 1)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("share node") && message.contains("hoops"),
        "{message}"
    );
}

#[test]
fn two_strand_chains_of_one_colour_sharing_a_node_are_refused() {
    let mut model = model_of(&prototype(&[]));
    let colour = model.robots[0].chain_colours[0].clone();
    let (first, second) = (
        model.chains[colour.start as usize].clone(),
        model.chains[colour.start as usize + 1].clone(),
    );
    // the second chain of colour 0 now starts where the first chain starts
    let shared = model.stretch[first.start as usize].a;
    model.stretch[second.start as usize].a = shared;
    let conflict = model.check_colouring().unwrap_err();
    assert_eq!((conflict.set, conflict.colour), ("stretch", 0));
    assert_eq!(conflict.node, shared);
}
