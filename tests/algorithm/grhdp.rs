//! GrHDP (`src/algorithm/learner/grhdp/`) against its equations: every gradient against
//! central finite differences, the learner against the independent numpy reference's trace
//! (`tests/data/grhdp/`), and a run on the cart-pole.

use super::{check_gradient, close, init_refused, learner_on, run_twice, Arrays, Reference};
use edhdp::algorithm::agent::AgentConfig;
use edhdp::algorithm::learner::grhdp::{Grhdp, GrhdpConfig, GrhdpDims, GrhdpWeights, Pass};
use edhdp::algorithm::learner::Learner;
use edhdp::algorithm::trigger::TriggerSpec;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use serde::Deserialize;

const D: GrhdpDims = GrhdpDims {
    m: 3,
    n: 2,
    critic_hidden: 5,
    goal_hidden: 4,
    action_hidden: 3,
};

/// `J` at the scaled state `x` under the action network's control (scaled by `inv_u`).
fn value_of_action(w: &GrhdpWeights, x: &[f64], inv_u: &[f64], bipolar: bool) -> f64 {
    let mut p = Pass::new(D);
    p.input[..D.m].copy_from_slice(x);
    p.act(w, bipolar);
    for (l, iu) in inv_u.iter().enumerate() {
        p.input[D.m + l] = p.u[l] * iu;
    }
    p.value(w);
    p.j
}

/// `J` at the scaled `[x; u]`, the goal network's `s` included.
fn value_at(w: &GrhdpWeights, xu: &[f64]) -> f64 {
    let mut p = Pass::new(D);
    p.input[..D.m + D.n].copy_from_slice(xu);
    p.value(w);
    p.j
}

/// The arrays of [`GrhdpWeights::arrays`], numbered as there.
impl Arrays for GrhdpWeights {
    fn array(&self, a: usize) -> &[f64] {
        self.arrays()[a]
    }

    fn entry(&mut self, a: usize, i: usize) -> &mut f64 {
        let array = self.arrays_mut().into_iter().nth(a).unwrap();
        &mut array[i]
    }
}

#[test]
fn every_gradient_matches_finite_differences() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(27);
    let inv_u = [0.5, 2.0];
    for trial in 0..20 {
        let w = GrhdpWeights::random(&mut rng, D, 0.9);
        let x: Vec<f64> = (0..D.m).map(|_| rng.random_range(-1.5..1.5)).collect();
        let bipolar = trial % 2 == 1;
        // The action's control and the values there.
        let mut p = Pass::new(D);
        p.input[..D.m].copy_from_slice(&x);
        p.act(&w, bipolar);
        for (l, iu) in inv_u.iter().enumerate() {
            p.input[D.m + l] = p.u[l] * iu;
        }
        p.value(&w);
        let xu = p.input[..D.m + D.n].to_vec();
        let mut g = GrhdpWeights::zeros(D);

        // The critic: ∂J/∂w_c (eqs. 21, 23), s held (it does not depend on w_c).
        p.critic_gradient(&w, &mut g);
        check_gradient(&w, &[0, 1], &g, &|w| value_at(w, &xu), "dJ/dw_c");

        // The goal network: ∂J/∂s ∂s/∂w_f (eqs. 14, 16).
        let js = p.value_slope_s(&w);
        p.goal_gradient(&w, js, &mut g);
        check_gradient(&w, &[2, 3], &g, &|w| value_at(w, &xu), "dJ/dw_f");

        // ∂J/∂s alone, through the critic's last input.
        let h = 1e-6;
        let mut q = p.clone();
        q.input[D.m + D.n] = p.s + h;
        q.critic_value(&w);
        let jp = q.j;
        q.input[D.m + D.n] = p.s - h;
        q.critic_value(&w);
        let fd = (jp - q.j) / (2.0 * h);
        assert!(
            (fd - js).abs() < 1e-7 * (1.0 + js.abs()),
            "dJ/ds {js} vs {fd}"
        );

        // The total dJ/du (plant units), through the critic and through s = g(x, u).
        let mut dj_du = vec![0.0; D.n];
        p.value_slope_u(&w, &inv_u, &mut dj_du);
        for l in 0..D.n {
            let mut a = xu.clone();
            a[D.m + l] += h * inv_u[l];
            let mut b = xu.clone();
            b[D.m + l] -= h * inv_u[l];
            let fd = (value_at(&w, &a) - value_at(&w, &b)) / (2.0 * h);
            assert!(
                (fd - dj_du[l]).abs() < 1e-7 * (1.0 + fd.abs()),
                "dJ/du_{l}: {} vs {fd}",
                dj_du[l]
            );
        }

        // The action network: dJ/dw_a through u into the critic and the goal network (eq. 6).
        p.action_gradient(&w, &dj_du, bipolar, &mut g);
        check_gradient(
            &w,
            &[4, 5],
            &g,
            &|w| value_of_action(w, &x, &inv_u, bipolar),
            "dJ/dw_a",
        );
    }
}

#[derive(Deserialize)]
struct Trace {
    #[serde(flatten)]
    reference: Reference,
    goal_hidden: usize,
    action_hidden: usize,
    l_g: f64,
    critic_cycles: usize,
    actor_cycles: usize,
    goal_cycles: usize,
    critic_tolerance: f64,
    actor_tolerance: f64,
    goal_tolerance: f64,
    bipolar_output: bool,
    initial: Snapshot,
    steps: Vec<Op>,
}

#[derive(Deserialize)]
struct Snapshot {
    weights: GrhdpWeights,
}

#[derive(Deserialize)]
struct Op {
    op: String,
    #[serde(default)]
    x: Vec<f64>,
    #[serde(default)]
    u: Vec<f64>,
    #[serde(default)]
    penalty: f64,
    value: f64,
    weights: GrhdpWeights,
}

#[test]
fn grhdp_reproduces_the_numpy_reference_trace() {
    let text = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/grhdp/trace.json"
    ));
    let t: Trace = serde_json::from_str(text).unwrap();
    let agent = AgentConfig {
        critic_cycles: t.critic_cycles,
        actor_cycles: t.actor_cycles,
        critic_tolerance: t.critic_tolerance,
        actor_tolerance: t.actor_tolerance,
        bipolar_output: t.bipolar_output,
        ..t.reference.agent(TriggerSpec::paper(0.0), t.action_hidden)
    };
    let goal = GrhdpConfig {
        goal_hidden: Some(t.goal_hidden),
        l_g: t.l_g,
        goal_cycles: t.goal_cycles,
        goal_tolerance: t.goal_tolerance,
    };
    let (cost, (m, n)) = (t.reference.cost(), (t.reference.m, t.reference.n));
    let mut g = Grhdp::new(&agent, &goal, &cost, t.initial.weights, m, n).unwrap();
    let mut updates = 0;
    for (i, op) in t.steps.iter().enumerate() {
        let value = if op.op == "fail" {
            let info = g.fail(op.penalty, &[0.0; 4]);
            g.new_trial();
            info.value.unwrap()
        } else {
            let info = g.step(&op.x);
            assert!(info.event);
            updates += info.updated as u64;
            for (a, b) in g.control().iter().zip(&op.u) {
                assert!(close(*a, *b), "step {i}: u {a} vs {b}");
            }
            info.value.unwrap()
        };
        assert!(
            close(value, op.value),
            "step {i}: J {value} vs {}",
            op.value
        );
        for (a, (got, want)) in g
            .grhdp_weights()
            .arrays()
            .iter()
            .zip(op.weights.arrays())
            .enumerate()
        {
            for (j, (x, y)) in got.iter().zip(want).enumerate() {
                assert!(close(*x, *y), "step {i}: array {a} entry {j}: {x} vs {y}");
            }
        }
    }
    // Every step but each trial's first updated, and the failure too.
    assert_eq!(g.counters().updates, updates + 1);
    assert_eq!(updates as usize, t.steps.len() - 1 - 2);
    assert!(g.counters().critic_cycles > 0 && g.counters().actor_cycles > 0);
    assert!(g.goal_cycles() > 0);
}

#[test]
fn a_bad_goal_configuration_is_an_error_naming_its_field() {
    let (plant, mut c) = learner_on("cartpole-analytic", "grhdp");
    for (goal, field) in [
        (
            GrhdpConfig {
                l_g: f64::NAN,
                ..GrhdpConfig::default()
            },
            "grhdp.l_g",
        ),
        (
            GrhdpConfig {
                goal_cycles: 0,
                ..GrhdpConfig::default()
            },
            "grhdp.goal_cycles",
        ),
        (
            GrhdpConfig {
                goal_hidden: Some(0),
                ..GrhdpConfig::default()
            },
            "grhdp.goal_hidden",
        ),
    ] {
        c.grhdp = Some(goal);
        let e = c.check(plant.as_ref()).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    c.grhdp = None;
    c.agent.critic_first = true;
    assert!(c
        .check(plant.as_ref())
        .unwrap_err()
        .to_string()
        .contains("critic_first"));
}

/// Under the physics protocol on the analytic cart-pole, with the paper's goal-network
/// settings, GrHDP balances on some seeds (measured: seed 6 of 0-9, in 5 trials;
/// `docs/algorithm.md`, GrHDP), and its runs are deterministic bits.
#[test]
fn grhdp_learns_the_cartpole_on_some_seeds_and_repeats_its_bits() {
    let (_, c) = learner_on("cartpole-analytic", "grhdp");
    let a = run_twice(&c, "cartpole-analytic", 6);
    assert!(a.metrics.success, "{:?}", a.metrics);
    assert!(a.metrics.trials <= 10, "{}", a.metrics.trials);
    assert!(!a.metrics.diverged);
    assert!(a.initial_weights.is_none() && a.final_weights.is_none());
    // A learner with weights outside dHDP's layout refuses --init.
    init_refused(&c, "cartpole-analytic");
}

#[test]
fn grhdp_runs_under_every_rule_it_answers_on_every_plant() {
    // Eq. 25 needs ω_a and L_a, which grhdp does not have.
    let rules = [
        "paper:0",
        "periodic:3",
        "relative:0.1",
        "absolute:0.01",
        "value:0.1",
    ];
    super::on_every_plant("grhdp", 200, &rules, &["paper:0.5"], |_, _, _| {});
}
