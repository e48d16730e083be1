//! The agent's own tests: its fast paths give the bits of the general code, every registered
//! plant's default shape takes a fast path, and its bookkeeping matches its weights.

use super::*;
use crate::algorithm::networks::Dims;
use crate::algorithm::trigger::TriggerSpec;
use crate::experiment::config::Config;
use crate::experiment::protocol::Protocol;
use crate::experiment::runner::{initial_weights, StateArm};
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;

/// Every weight, the control and the counters of `a` as bits, for comparisons to the bit.
fn bits(a: &Agent) -> Vec<u64> {
    let w = a.weights();
    let mut v: Vec<u64> = a.control().iter().map(|u| u.to_bits()).collect();
    for m in [&w.critic_input, &w.actor_input, &w.actor_output] {
        v.extend(m.iter().flatten().map(|x| x.to_bits()));
    }
    v.extend(w.critic_output.iter().map(|x| x.to_bits()));
    let c = a.counters();
    v.extend([c.events, c.updates, c.lr_violations]);
    v.extend([c.critic_cycles, c.actor_cycles]);
    v.push(c.weight_variation.to_bits());
    v
}

/// [`bits`] and what the step reported.
fn step_bits(a: &Agent, i: &StepInfo) -> Vec<u64> {
    let mut v = bits(a);
    v.extend([i.threshold.to_bits(), i.value.map_or(1, f64::to_bits)]);
    v.extend([u64::from(i.event), u64::from(i.updated)]);
    v
}

/// Case `case` (of 0..16) of the options that reach the actor, on `nhc` critic and `nha`
/// actor hidden units under `input_scale`: bit 0 learns the input weights, bit 1 makes the
/// output bipolar, bit 2 trains the critic first, and bit 3 runs up to 50 critic and 100 actor
/// cycles (tolerances 0.05 and 0.005); l_c = 0.05, l_a = 0.3, α = 0.95.
fn option_case(case: u32, nhc: usize, nha: usize, input_scale: Vec<f64>) -> AgentConfig {
    let bit = |i: u32| case & (1 << i) != 0;
    AgentConfig {
        critic_hidden: nhc,
        actor_hidden: nha,
        learn_input_weights: bit(0),
        bipolar_output: bit(1),
        critic_first: bit(2),
        critic_cycles: if bit(3) { 50 } else { 1 },
        actor_cycles: if bit(3) { 100 } else { 1 },
        critic_tolerance: 0.05,
        actor_tolerance: 0.005,
        input_scale: Some(input_scale),
        l_c: 0.05,
        l_a: 0.3,
        alpha: 0.95,
        ..AgentConfig::default()
    }
}

/// Weights drawn from `rng` within `range` for the networks of `config` on `m` states and `n`
/// controls.
fn random_weights(
    rng: &mut Xoshiro256PlusPlus,
    config: &AgentConfig,
    (m, n): (usize, usize),
    range: f64,
) -> Weights {
    let dims = Dims {
        m,
        n,
        critic_hidden: config.critic_hidden,
        actor_hidden: config.actor_hidden,
        critic_bias: config.critic_bias,
    };
    Weights::random(rng, dims, range)
}

/// The shape of the agent that `protocol` builds for the registered plant `row`, with the
/// plant's state dimension.
fn registered_shape(row: &edhdp_plants::PlantRow, protocol: Protocol) -> (Agent, usize) {
    let plant = (row.build)();
    let config = Config::with_protocol(plant.as_ref(), protocol);
    config.check(plant.as_ref()).unwrap();
    let (m, n) = (plant.state_dim(), plant.control_dim());
    let w = initial_weights(&config, m, n, 0);
    let agent = Agent::new(&config.agent, &config.cost(), &w, m, n).unwrap();
    (agent, m)
}

/// The protocols a plant runs by default: its own default and `physics` (which falls back to
/// `paper` on a plant without physics defaults).
fn default_protocols(name: &str) -> Vec<Protocol> {
    let mut v = vec![Protocol::default_for(name)];
    if !v.contains(&Protocol::Physics) {
        v.push(Protocol::Physics);
    }
    v
}

#[test]
fn every_registered_plant_takes_a_fixed_shape_and_a_fixed_runner_arm() {
    // A registered plant under its default protocol (and under `physics`) must run an event
    // with its sizes as constants and the runner's step loop with its state dimension as a
    // constant: a new plant, or new defaults, whose shape falls onto the variable-size code
    // would run correctly but slowly, and nothing else would say so.
    for row in edhdp_plants::REGISTRY {
        for protocol in default_protocols(row.name) {
            let (agent, m) = registered_shape(row, protocol);
            assert!(
                agent.fixed.is_some(),
                "{} under {protocol}: the shape {:?} is not one of the fixed shapes {:?} \
                 (add it to shape.rs's FixedShape)",
                row.name,
                agent.shape,
                FixedShape::ALL
            );
            assert_eq!(agent.fixed, agent.shape.fixed());
            assert!(
                StateArm::of(m).is_some(),
                "{} under {protocol}: the state dimension {m} has no fixed arm in \
                 runner.rs's StateArm",
                row.name
            );
        }
    }
}

#[test]
fn fixed_shapes_give_the_bits_of_variable_ones() {
    // An event of a fixed shape runs with its sizes as compile-time constants (loops
    // unrolled, bounds checks folded); it must be the same arithmetic in the same order as
    // with the sizes read at run time. For each fixed shape and every combination of the
    // options that change the event's path, 60 steps of a seeded random walk under eq. 25
    // (so events and non-events both occur) give the same controls, weights, counters and
    // thresholds to the bit.
    let variable_path = Path {
        shape: ShapePath::Variable,
        actor: ActorPath::Single,
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    for fixed_shape in FixedShape::ALL {
        let shape = fixed_shape.shape();
        let Shape { m, n, nhc, nha, .. } = shape;
        let mut q = vec![0.0; m * m];
        for i in 0..m {
            q[i * m + i] = 1.0 + i as f64;
        }
        let cost = Cost { q, r: vec![0.1] };
        for case in 0..16u32 {
            let scale = (1..=m + n).map(|i| 0.5 * i as f64).collect();
            let config = AgentConfig {
                trigger: TriggerSpec::paper(0.01),
                critic_rescale: 1.5,
                ..option_case(case, nhc, nha, scale)
            };
            let w = random_weights(&mut rng, &config, (m, n), 0.6);
            let mut fixed = Agent::new(&config, &cost, &w, m, n).unwrap();
            assert_eq!(fixed.shape, shape);
            assert_eq!(fixed.fixed, Some(fixed_shape));
            let mut variable = fixed.clone();
            let (mut events, mut updates) = (0, 0);
            // A random walk: the state drifts, so eq. 25 fires now and then.
            let mut x: Vec<f64> = (0..m).map(|_| rng.random_range(-0.3..0.3)).collect();
            for k in 0..60 {
                for v in x.iter_mut() {
                    *v += rng.random_range(-0.03..0.03);
                }
                let a = fixed.step(&x);
                let b = variable.step_on(&x, variable_path);
                events += usize::from(a.event);
                updates += usize::from(a.updated);
                assert_eq!(
                    step_bits(&fixed, &a),
                    step_bits(&variable, &b),
                    "{fixed_shape:?}, case {case:04b}, step {k}"
                );
            }
            assert!(
                events > 1 && updates > 0 && events < 60,
                "{fixed_shape:?}, case {case:04b}: {events} events"
            );
        }
    }
}

#[test]
fn single_control_actor_matches_the_general_one() {
    // Eq. 17 is written twice (actor.rs says why): the single-control writing is a rewrite of
    // the general one for n = 1 with the same operations in the same order. On every
    // registered plant's default shape (each a fixed shape, so its sizes are constants there)
    // and on other shapes (variable sizes, a critic bias input, a single hidden unit), over
    // every combination of the options that reach the actor, 40 time-driven steps of seeded
    // states give the same weights, controls and counters to the bit.
    let general_path = Path {
        shape: ShapePath::Fixed,
        actor: ActorPath::General,
    };
    // (m, N_hc, N_ha, critic bias), n = 1.
    let mut shapes: Vec<(usize, usize, usize, bool)> = Vec::new();
    for row in edhdp_plants::REGISTRY {
        for protocol in default_protocols(row.name) {
            let (agent, _) = registered_shape(row, protocol);
            let Shape { m, n, nhc, nha, .. } = agent.shape;
            assert_eq!(n, 1, "{}: the single-control writing needs n = 1", row.name);
            let entry = (m, nhc, nha, agent.config.critic_bias);
            if !shapes.contains(&entry) {
                shapes.push(entry);
            }
        }
    }
    let registered = shapes.len();
    shapes.extend([
        (4, 7, 5, false),
        (4, 7, 5, true),
        (3, 1, 9, true),
        (1, 2, 1, false),
    ]);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    for (i, &(m, nhc, nha, critic_bias)) in shapes.iter().enumerate() {
        let cost = Cost::diagonal(
            &(1..=m).map(|i| 0.25 * i as f64).collect::<Vec<_>>(),
            &[0.001],
        );
        let mut cycles = 0;
        for case in 0..16u32 {
            let scale = (1..=m + 1).map(|i| 0.4 * i as f64).collect();
            let config = AgentConfig {
                critic_bias,
                ..option_case(case, nhc, nha, scale)
            };
            let w = random_weights(&mut rng, &config, (m, 1), 0.6);
            let mut single = Agent::new(&config, &cost, &w, m, 1).unwrap();
            assert_eq!(
                single.fixed.is_some(),
                i < registered,
                "{:?}: registered shapes are fixed, the others not",
                single.shape
            );
            let mut general = single.clone();
            for k in 0..40 {
                let x: Vec<f64> = (0..m).map(|_| rng.random_range(-0.3..0.3)).collect();
                let a = single.step(&x);
                let b = general.step_on(&x, general_path);
                assert_eq!(
                    step_bits(&single, &a),
                    step_bits(&general, &b),
                    "{:?}, case {case:04b}, step {k}",
                    single.shape
                );
            }
            cycles += single.counters().actor_cycles;
        }
        assert!(cycles > 100, "{m}, {nhc}, {nha}: {cycles} actor cycles");
    }
}

#[test]
fn cycles_are_counted_as_they_run() {
    // An update runs up to N_c critic and N_a actor cycles and stops early once the error
    // falls below its tolerance: with tolerances of 0 every cycle runs (½e² < 0 never
    // holds), with huge ones none does; for one control and for two (the general actor).
    for n in [1, 2] {
        for (tolerance, per_update) in [(0.0, (3, 5)), (1e300, (0, 0))] {
            let config = AgentConfig {
                critic_cycles: 3,
                actor_cycles: 5,
                critic_tolerance: tolerance,
                actor_tolerance: tolerance,
                learn_input_weights: true,
                ..AgentConfig::default()
            };
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
            let w = random_weights(&mut rng, &config, (2, n), 0.4);
            let cost = Cost::diagonal(&[1.0, 1.0], &vec![0.1; n]);
            let mut a = Agent::new(&config, &cost, &w, 2, n).unwrap();
            for k in 0..10 {
                a.step(&[0.3 * (k as f64).sin(), -0.2]);
            }
            let c = a.counters();
            assert_eq!(c.updates, 9, "n = {n}");
            assert_eq!(
                (c.critic_cycles, c.actor_cycles),
                (9 * per_update.0, 9 * per_update.1),
                "n = {n}, tolerance {tolerance:e}"
            );
        }
    }
}

#[test]
fn the_norms_it_holds_are_those_of_its_weights() {
    // The agent keeps ‖ω_c‖² and ‖ω_a‖_F² instead of recomputing them for the runner's
    // weight check after every update: through updates with the guard's rescaling,
    // failures (which move ω_c alone), new weights and re-draws, the kept numbers are the
    // norms of the weights as they are, to the bit, for a fixed shape and a variable one.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
    for (m, nh) in [(4, 12), (3, 5)] {
        let config = AgentConfig {
            critic_hidden: nh,
            actor_hidden: nh,
            learn_input_weights: true,
            critic_cycles: 20,
            actor_cycles: 20,
            critic_rescale: 1.5,
            l_c: 0.3,
            l_a: 0.3,
            ..AgentConfig::default()
        };
        let cost = Cost::diagonal(&vec![1.0; m], &[0.1]);
        let w = random_weights(&mut rng, &config, (m, 1), 0.6);
        let mut a = Agent::new(&config, &cost, &w, m, 1).unwrap();
        let held = |a: &Agent, when: &str| {
            let want = (
                norm_sq(&a.critic().output),
                norm_sq(a.actor().output.as_slice()),
            );
            let got = a.output_norms_sq();
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (want.0.to_bits(), want.1.to_bits()),
                "m = {m}: {when}"
            );
            let tau = norm_sq(a.critic().input.as_slice()).max(norm_sq(a.actor().input.as_slice()));
            assert_eq!(a.learned_norm_sq(), want.0.max(want.1).max(tau), "{when}");
        };
        held(&a, "new");
        for trial in 0..4 {
            for k in 0..30 {
                let x: Vec<f64> = (0..m).map(|_| rng.random_range(-2.0..2.0)).collect();
                a.step(&x);
                held(&a, &format!("trial {trial}, step {k}"));
            }
            a.fail(1.0);
            held(&a, &format!("trial {trial}, failure"));
            a.new_trial();
        }
        a.set_weights(&random_weights(&mut rng, &config, (m, 1), 0.6))
            .unwrap();
        held(&a, "set_weights");
        a.redraw_weights(&mut rng, 0.6);
        held(&a, "redraw_weights");
    }
}
