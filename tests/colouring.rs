//! Constraints of one colour run in parallel on the GPU, so no two of
//! them may share a node: every shipped scenario's model is conflict-free
//! (in every constraint set, hoops sectored or not), a model with two hoops
//! on one ring (or two stretch chains, springs or bend triples of one
//! colour on one node, or two even chambers on one ring) is refused before
//! it reaches the device, and a scenario whose robot would break the rule
//! is refused at build time naming the key that placed the constraints.

mod support;

use braidworm::gpu::buffers::PackedBatch;
use braidworm::model::{ColourConflict, Model};
use braidworm::scenario::{Scenario, EMBEDDED};
use support::scenarios::{model_of, prototype, scenario};

/// The nodes of one colour, each with the constraint that moves it.
type Colour = Vec<(usize, u32)>;

/// Every node of every colour of every set of `model`, claimed by a
/// constraint index, checked directly (no stamps): the rule itself, as a
/// second reading of `Model::check_colouring`.
fn colours_share_no_node(name: &str, model: &Model) {
    for (r, robot) in model.robots.iter().enumerate() {
        let mut sets: Vec<(&str, Vec<Colour>)> = Vec::new();
        let chains = robot
            .chain_colours
            .iter()
            .map(|c| {
                (c.start as usize..c.end as usize)
                    .flat_map(|i| {
                        let chain = &model.chains[i];
                        model.stretch[chain.start as usize..chain.end as usize]
                            .iter()
                            .flat_map(move |s| [(i, s.a), (i, s.b)])
                    })
                    .collect()
            })
            .collect();
        sets.push(("stretch", chains));
        let pairs = |colours: &[std::ops::Range<u32>], nodes: &dyn Fn(usize) -> Vec<u32>| {
            colours
                .iter()
                .map(|c| {
                    (c.start as usize..c.end as usize)
                        .flat_map(|i| nodes(i).into_iter().map(move |n| (i, n)))
                        .collect()
                })
                .collect::<Vec<Colour>>()
        };
        sets.push((
            "springs",
            pairs(&robot.spring_colours, &|i| {
                vec![model.springs[i].a, model.springs[i].b]
            }),
        ));
        sets.push((
            "bend",
            pairs(&robot.bend_colours, &|i| {
                let b = &model.bend[i];
                vec![b.a, b.b, b.c]
            }),
        ));
        let colours = Model::hoop_colours(robot);
        let hoops = (0..colours)
            .map(|c| {
                (robot.hoops.start as usize + c..robot.hoops.end as usize)
                    .step_by(colours)
                    .flat_map(|k| {
                        let h = &model.hoops[k];
                        model.hoop_nodes
                            [h.path_start as usize..(h.path_start + h.path_len) as usize]
                            .iter()
                            .map(move |&n| (k, n))
                    })
                    .collect()
            })
            .collect();
        sets.push(("hoops", hoops));
        let chambers = (0..2)
            .map(|parity| {
                (robot.chambers.start as usize + parity..robot.chambers.end as usize)
                    .step_by(2)
                    .flat_map(|k| {
                        let c = &model.chambers[k];
                        robot.rings[c.first_ring as usize..=c.last_ring as usize]
                            .iter()
                            .flatten()
                            .map(move |&n| (k, n))
                    })
                    .collect()
            })
            .collect();
        sets.push(("volume", chambers));
        for (set, colours) in sets {
            for (k, colour) in colours.iter().enumerate() {
                let mut owner = std::collections::HashMap::new();
                for &(item, node) in colour {
                    let first = *owner.entry(node).or_insert(item);
                    assert_eq!(
                        first, item,
                        "{name}: robot {r}: {set} colour {k}: constraints {first} and {item} \
                         share node {node}"
                    );
                }
            }
        }
    }
}

/// Every embedded scenario (robots and pipe routes), and the prototype's
/// sectored hoops (two colours) and a chambered continuous mesh.
fn shipped() -> Vec<(String, Scenario)> {
    let mut all: Vec<(String, Scenario)> = EMBEDDED
        .iter()
        .map(|(name, text)| (name.to_string(), scenario(text, &[])))
        .collect();
    for sectors in ["2", "4"] {
        all.push((
            format!("prototype, control.sectors = {sectors}"),
            prototype(&[("control.sectors", sectors)]),
        ));
    }
    all.push((
        "sma_1cm, volume.chambers = 4".into(),
        scenario(
            braidworm::scenario::SMA_1CM_TOML,
            &[("volume.chambers", "4")],
        ),
    ));
    all
}

#[test]
fn no_colour_of_any_constraint_set_of_a_shipped_scenario_shares_a_node() {
    for (name, s) in shipped() {
        let model = model_of(&s);
        colours_share_no_node(&name, &model);
        assert_eq!(model.check_colouring(), Ok(()), "{name}");
    }
}

/// The sets of the shipped scenarios are not empty: the check above
/// reads something in each.
#[test]
fn the_shipped_scenarios_hold_every_constraint_set() {
    let models: Vec<Model> = shipped().iter().map(|(_, s)| model_of(s)).collect();
    assert!(models.iter().any(|m| !m.chains.is_empty()));
    assert!(models.iter().any(|m| !m.springs.is_empty()));
    assert!(models.iter().any(|m| !m.bend.is_empty()));
    assert!(models.iter().any(|m| !m.chambers.is_empty()));
    assert!(models
        .iter()
        .any(|m| m.robots.iter().any(|r| Model::hoop_colours(r) == 2)));
}

fn with_second_hoop_on_the_first_ring(mut model: Model) -> Model {
    let copy = model.hoops[0];
    model.hoops.insert(1, copy);
    model.robots[0].hoops.end += 1;
    model
}

/// The error a scenario gives for a conflict in its robot's model: one line.
fn refusal(s: &Scenario, model: &Model, conflict: &ColourConflict) -> String {
    s.colour_conflict(model, conflict).to_string()
}

#[test]
fn two_hoops_on_one_ring_are_refused_naming_the_key() {
    let s = prototype(&[]);
    let model = with_second_hoop_on_the_first_ring(model_of(&s));
    let conflict = model.check_colouring().unwrap_err();
    assert_eq!(
        (conflict.set, conflict.robot, conflict.colour),
        ("hoops", 0, 0)
    );
    assert_eq!(conflict.constraints, [0, 1]);
    let first = model.hoop_nodes[model.hoops[0].path_start as usize];
    assert_eq!(conflict.node, first);
    let message = PackedBatch::pack(&model, 1e-4, 1, 1)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("share node") && message.contains("hoops"),
        "{message}"
    );
    // the prototype spreads 10 actuators: the key is actuation.actuators
    let line = refusal(&s, &model, &conflict);
    assert!(
        line.contains("actuation.actuators = 10")
            && line.contains("hoops 0 and 1 share node")
            && line.contains("on ring")
            && line.contains("must not overlap"),
        "{line}"
    );
    // with explicit rings, that list is the key
    let s = prototype(&[("actuation.actuator_rings", "[3, 5]")]);
    let model = with_second_hoop_on_the_first_ring(model_of(&s));
    let conflict = model.check_colouring().unwrap_err();
    let line = refusal(&s, &model, &conflict);
    assert!(
        line.contains("actuation.actuator_rings = [3, 5]") && line.contains("on ring 3"),
        "{line}"
    );
}

#[test]
fn sectored_hoops_run_in_two_colours_on_both_backends() {
    let s = prototype(&[("control.sectors", "2")]);
    let model = model_of(&s);
    assert_eq!(Model::hoop_colours(&model.robots[0]), 2);
    assert_eq!(model.check_colouring(), Ok(()));
    // neighbouring sectors share their end crossings: in one colour they
    // would conflict
    let mut one_colour = model.clone();
    one_colour.robots[0].params.control.sectors = 1;
    let conflict = one_colour.check_colouring().unwrap_err();
    assert_eq!(conflict.set, "hoops");
    // the GPU packs them (shaders/hoops.wgsl: even sectors, then odd) and
    // refuses the one-colour model
    assert!(PackedBatch::pack(&model, 1e-4, 1, 1).is_ok());
    assert!(PackedBatch::pack(&one_colour, 1e-4, 1, 1).is_err());
    // a conflict between two sectors of one colour names control.sectors
    let mut doubled = model.clone();
    let copy = doubled.hoops[0];
    doubled.hoops.insert(2, copy);
    doubled.robots[0].hoops.end += 1;
    let conflict = doubled.check_colouring().unwrap_err();
    assert_eq!((conflict.set, conflict.colour), ("hoops", 0));
    let line = refusal(&s, &doubled, &conflict);
    assert!(
        line.contains("control.sectors = 2") && line.contains("hoops 0 and 2"),
        "{line}"
    );
}

#[test]
fn two_strand_chains_of_one_colour_sharing_a_node_are_refused() {
    let s = prototype(&[]);
    let mut model = model_of(&s);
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
    let c = colour.start as usize;
    assert_eq!(conflict.constraints, [c, c + 1]);
    let line = refusal(&s, &model, &conflict);
    assert!(
        line.contains("geometry.kind = braided_cylinder")
            && line.contains("stretch constraints")
            && line.contains("src/model.rs"),
        "{line}"
    );
}

#[test]
fn two_springs_or_bend_triples_of_one_colour_sharing_a_node_are_refused() {
    let s = prototype(&[]);
    let mut model = model_of(&s);
    let colour = model.robots[0].spring_colours[0].clone();
    let (i, j) = (colour.start as usize, colour.start as usize + 1);
    model.springs[j].a = model.springs[i].b;
    let conflict = model.check_colouring().unwrap_err();
    assert_eq!((conflict.set, conflict.constraints), ("springs", [i, j]));
    assert_eq!(conflict.node, model.springs[i].b);

    let mut model = model_of(&s);
    let colour = model.robots[0].bend_colours[1].clone();
    let (i, j) = (colour.start as usize, colour.end as usize - 1);
    model.bend[j].c = model.bend[i].a;
    let conflict = model.check_colouring().unwrap_err();
    assert_eq!(
        (conflict.set, conflict.colour, conflict.constraints),
        ("bend", 1, [i, j])
    );
    let line = refusal(&s, &model, &conflict);
    assert!(line.contains("bend constraints"), "{line}");
}

#[test]
fn two_even_chambers_on_one_ring_are_refused_naming_volume_chambers() {
    let s = scenario(
        braidworm::scenario::SMA_1CM_TOML,
        &[("volume.chambers", "4")],
    );
    let mut model = model_of(&s);
    assert_eq!(model.check_colouring(), Ok(()));
    // chamber 2 now begins at chamber 0's last ring
    model.chambers[2].first_ring = model.chambers[0].last_ring;
    let conflict = model.check_colouring().unwrap_err();
    assert_eq!(
        (conflict.set, conflict.colour, conflict.constraints),
        ("volume", 0, [0, 2])
    );
    let line = refusal(&s, &model, &conflict);
    assert!(
        line.contains("volume.chambers = 4") && line.contains("chambers 0 and 2"),
        "{line}"
    );
}
