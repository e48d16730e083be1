//! IDHP (`src/algorithm/learner/idhp/`) against its equations: every gradient against central
//! finite differences (the networks', and the update's directions through the identified
//! model), the learner against the independent numpy reference's trace (`tests/data/idhp/`),
//! the recursive least squares against the linear plant's `A`, `B`, and runs on every plant
//! under every rule it answers.

use super::{check_gradient, close, init_refused, learner_on, run_twice, Arrays, Reference};
use edhdp::algorithm::agent::AgentConfig;
use edhdp::algorithm::learner::idhp::{Idhp, IdhpConfig, IdhpDims, IdhpWeights, Pass, Rls};
use edhdp::algorithm::learner::Learner;
use edhdp::algorithm::trigger::TriggerSpec;
use edhdp::experiment::config::Config;
use edhdp::plants::{by_name, linearise, Cost};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use serde::Deserialize;

const D: IdhpDims = IdhpDims {
    m: 3,
    n: 2,
    critic_hidden: 5,
    actor_hidden: 4,
};

const INV_X: [f64; 3] = [0.5, 2.0, 0.8];

fn pass_at(w: &IdhpWeights, x: &[f64], bipolar: bool) -> Pass {
    let mut p = Pass::new(D);
    p.load(x, &INV_X);
    p.critic(w);
    p.actor(w, bipolar);
    p
}

/// The arrays of [`IdhpWeights::arrays`], numbered as there.
impl Arrays for IdhpWeights {
    fn array(&self, a: usize) -> &[f64] {
        self.arrays()[a]
    }

    fn entry(&mut self, a: usize, i: usize) -> &mut f64 {
        let array = self.arrays_mut().into_iter().nth(a).unwrap();
        &mut array[i]
    }
}

fn random_vec(rng: &mut Xoshiro256PlusPlus, n: usize, r: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-r..r)).collect()
}

#[test]
fn every_network_gradient_matches_finite_differences() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(37);
    for trial in 0..20 {
        let bipolar = trial % 2 == 1;
        let w = IdhpWeights::random(&mut rng, D, 0.9);
        let x = random_vec(&mut rng, D.m, 1.5);
        let target = random_vec(&mut rng, D.m, 2.0);
        let a = random_vec(&mut rng, D.n, 2.0);
        let p = pass_at(&w, &x, bipolar);
        let mut g = IdhpWeights::zeros(D);

        // The critic: ∂/∂W_c of ½‖λ̂(x) − target‖².
        let e: Vec<f64> = p.lambda.iter().zip(&target).map(|(l, t)| l - t).collect();
        p.critic_gradient(&w, &e, &mut g);
        let loss = |w: &IdhpWeights| {
            let q = pass_at(w, &x, bipolar);
            0.5 * q
                .lambda
                .iter()
                .zip(&target)
                .map(|(l, t)| (l - t) * (l - t))
                .sum::<f64>()
        };
        check_gradient(&w, &[0, 1], &g, &loss, "dE_c/dW_c");

        // The actor: ∂/∂W_a of aᵀ π(x).
        p.actor_gradient(&w, &a, bipolar, &mut g);
        let along = |w: &IdhpWeights| {
            let q = pass_at(w, &x, bipolar);
            q.u.iter().zip(&a).map(|(u, a)| u * a).sum::<f64>()
        };
        check_gradient(&w, &[2, 3], &g, &along, "d(a'u)/dW_a");

        // ∂π/∂x in the plant's units.
        let mut jac = vec![0.0; D.n * D.m];
        p.actor_jacobian(&w, &INV_X, bipolar, &mut jac);
        let h = 1e-6;
        for q in 0..D.m {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[q] += h;
            xm[q] -= h;
            let (up, um) = (pass_at(&w, &xp, bipolar).u, pass_at(&w, &xm, bipolar).u);
            for l in 0..D.n {
                let fd = (up[l] - um[l]) / (2.0 * h);
                let an = jac[l * D.m + q];
                assert!(
                    (fd - an).abs() <= 1e-7 * (1.0 + an.abs()),
                    "du_{l}/dx_{q}: {an} vs {fd}"
                );
            }
        }
    }
}

/// A learner on 3 states and 2 controls with a model identified from a few random
/// transitions, under the cost `Q`, `R`.
fn identified_learner(rng: &mut Xoshiro256PlusPlus, q: Vec<f64>, r: Vec<f64>) -> Idhp {
    let agent = AgentConfig {
        trigger: TriggerSpec::paper(0.0),
        critic_hidden: D.critic_hidden,
        actor_hidden: D.actor_hidden,
        alpha: 0.9,
        input_scale: Some(vec![2.0, 0.5, 1.25, 1.0, 1.0]),
        ..AgentConfig::default()
    };
    let w = IdhpWeights::random(rng, D, 0.8);
    let mut l = Idhp::new(&agent, &IdhpConfig::default(), &Cost { q, r }, w, D.m, D.n).unwrap();
    // Steps at random states: the model identifies whatever map they follow.
    for _ in 0..12 {
        let x = random_vec(rng, D.m, 1.0);
        l.step(&x);
    }
    l
}

#[test]
fn the_update_directions_are_the_gradients_through_the_identified_model() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(38);
    let costs = [
        (
            vec![1.0, 0.2, 0.0, 0.2, 0.5, 0.0, 0.0, 0.0, 2.0],
            vec![0.1, 0.02, 0.02, 0.3],
        ),
        (
            vec![0.3, 0.0, -0.1, 0.0, 1.5, 0.0, -0.1, 0.0, 0.7],
            vec![0.5, 0.0, 0.0, 0.05],
        ),
    ];
    for (q, r) in costs {
        for _ in 0..5 {
            let mut l = identified_learner(&mut rng, q.clone(), r.clone());
            let (f, g) = l.model().matrices();
            let x_t = random_vec(&mut rng, D.m, 1.0);
            let x_next = random_vec(&mut rng, D.m, 1.0);
            let (a, target) = l.directions(&x_t, &x_next);
            let lam_next = l.evaluate(&x_next).0;
            let gamma = 0.9;
            let quad = |m: &[f64], v: &[f64]| {
                let k = v.len();
                (0..k)
                    .map(|i| (0..k).map(|j| v[i] * m[i * k + j] * v[j]).sum::<f64>())
                    .sum::<f64>()
            };
            // The model's prediction of x_{t+1}'s change, linear in x and u.
            let model = |x: &[f64], u: &[f64]| -> f64 {
                (0..D.m)
                    .map(|i| {
                        let fx: f64 = (0..D.m).map(|j| f[i * D.m + j] * x[j]).sum();
                        let gu: f64 = (0..D.n).map(|k| g[i * D.n + k] * u[k]).sum();
                        lam_next[i] * (fx + gu)
                    })
                    .sum()
            };
            let h = 1e-6;
            // The actor's direction: ∂/∂u [uᵀRu + γ λ̂_{t+1}ᵀ G u] at u = π(x_t).
            let pi = l.evaluate(&x_t).1;
            let zero = [0.0; 3];
            for k in 0..D.n {
                let (mut up, mut um) = (pi.clone(), pi.clone());
                up[k] += h;
                um[k] -= h;
                let f_of = |u: &[f64]| quad(&r, u) + gamma * model(&zero, u);
                let fd = (f_of(&up) - f_of(&um)) / (2.0 * h);
                assert!(
                    (fd - a[k]).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "actor direction {k}: {} vs {fd}",
                    a[k]
                );
            }
            // The critic's target: d/dx [xᵀQx + π(x)ᵀRπ(x) + γ λ̂_{t+1}ᵀ (F x + G π(x))].
            for p in 0..D.m {
                let (mut xp, mut xm) = (x_t.clone(), x_t.clone());
                xp[p] += h;
                xm[p] -= h;
                let f_of = |x: &[f64]| {
                    let u = l.evaluate(x).1;
                    quad(&q, x) + quad(&r, &u) + gamma * model(x, &u)
                };
                let fd = (f_of(&xp) - f_of(&xm)) / (2.0 * h);
                assert!(
                    (fd - target[p]).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "critic target {p}: {} vs {fd}",
                    target[p]
                );
            }
        }
    }
}

#[derive(Deserialize)]
struct Trace {
    #[serde(flatten)]
    reference: Reference,
    actor_hidden: usize,
    forgetting: f64,
    covariance: f64,
    periodic: usize,
    initial: Snapshot,
    ops: Vec<Op>,
}

#[derive(Deserialize)]
struct Snapshot {
    u: Vec<f64>,
    weights: IdhpWeights,
    theta: Vec<f64>,
    cov: Vec<f64>,
}

#[derive(Deserialize)]
struct Op {
    op: String,
    x: Vec<f64>,
    event: bool,
    #[serde(flatten)]
    after: Snapshot,
}

fn same(what: &str, i: usize, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "op {i}: {what} length");
    for (j, (x, y)) in got.iter().zip(want).enumerate() {
        assert!(close(*x, *y), "op {i}: {what}[{j}]: {x} vs {y}");
    }
}

#[test]
fn idhp_reproduces_the_numpy_reference_trace() {
    let text = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/idhp/trace.json"
    ));
    let t: Trace = serde_json::from_str(text).unwrap();
    let periodic = TriggerSpec {
        rule: "periodic",
        parameter: t.periodic as f64,
    };
    let agent = t.reference.agent(periodic, t.actor_hidden);
    let model = IdhpConfig {
        forgetting: t.forgetting,
        covariance: t.covariance,
    };
    let (cost, (m, n)) = (t.reference.cost(), (t.reference.m, t.reference.n));
    let mut l = Idhp::new(&agent, &model, &cost, t.initial.weights, m, n).unwrap();
    same("u", 0, l.control(), &t.initial.u);
    let (theta, cov) = l.model().parameters();
    same("theta", 0, theta, &t.initial.theta);
    same("cov", 0, cov, &t.initial.cov);
    let (mut events, mut fails) = (0, 0);
    for (i, op) in t.ops.iter().enumerate() {
        if op.op == "fail" {
            let info = l.fail(0.0, &op.x);
            assert!(info.updated);
            l.new_trial();
            fails += 1;
        } else {
            let info = l.step(&op.x);
            assert_eq!(info.event, op.event, "op {i}: event");
            events += usize::from(info.event);
        }
        same("u", i, l.control(), &op.after.u);
        let w = l.idhp_weights();
        for (name, got, want) in [
            (
                "critic_input",
                &w.critic_input,
                &op.after.weights.critic_input,
            ),
            (
                "critic_output",
                &w.critic_output,
                &op.after.weights.critic_output,
            ),
            ("actor_input", &w.actor_input, &op.after.weights.actor_input),
            (
                "actor_output",
                &w.actor_output,
                &op.after.weights.actor_output,
            ),
        ] {
            same(name, i, got, want);
        }
        let (theta, cov) = l.model().parameters();
        same("theta", i, theta, &op.after.theta);
        same("cov", i, cov, &op.after.cov);
    }
    // Two trials of 25 steps under periodic:2: 13 events each, 12 updates each, and the
    // failures; the model learns at every step from a trial's third on.
    assert_eq!((events, fails), (26, 2));
    assert_eq!(l.counters().events, 26);
    assert_eq!(l.counters().updates, 24 + 2);
    assert_eq!(l.model().updates(), 2 * 24);
}

/// The linear plant's one-step map is `x(k+1) = A x(k) + B u(k)`, so its incremental model is
/// exact: from a persistently exciting input (seeded, uniform in [−1, 1]), recursive least
/// squares with the defaults (`γ_RLS = 1`, `Cov(0) = 1e8 I`) recovers every entry of `A` to
/// 1e-6 and of `B` to 1e-8 in 200 steps (measured: 1.9e-7 and 6.4e-10); and the learner's own
/// model, in closed loop on the plant under the paper protocol (1000 steps, seed 0), to 1e-5
/// and 1e-7 (measured: 9.8e-7 and 3.1e-8).
const STEPS_PE: usize = 200;

#[test]
fn rls_identifies_the_linear_plants_a_and_b() {
    let mut plant = by_name("linear").unwrap();
    let lin = linearise(plant.as_ref()).unwrap();
    let (m, n) = (lin.m, lin.n);
    let d = IdhpConfig::default();
    let mut rls = Rls::new(m, n, d.forgetting, d.covariance);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    plant.reset(&[-1.0, 1.0]).unwrap();
    let mut xs = vec![plant.state().to_vec()];
    let mut us = Vec::new();
    for _ in 0..STEPS_PE {
        let u = vec![rng.random_range(-1.0..1.0)];
        plant.step(&u);
        xs.push(plant.state().to_vec());
        us.push(u);
    }
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>();
    for t in 1..us.len() {
        rls.update(
            &diff(&xs[t], &xs[t - 1]),
            &diff(&us[t], &us[t - 1]),
            &diff(&xs[t + 1], &xs[t]),
        );
    }
    let (f, g) = rls.matrices();
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |w, (x, y)| w.max((x - y).abs()))
    };
    assert!(worst(&f, &lin.a) < 1e-6, "F {f:?} against A {:?}", lin.a);
    assert!(worst(&g, &lin.b) < 1e-8, "G {g:?} against B {:?}", lin.b);

    // The learner's own model in closed loop: driven by its own (changing) actor.
    let plant = by_name("linear").unwrap();
    let c = Config::for_plant(plant.as_ref());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
    let w = IdhpWeights::random(
        &mut rng,
        IdhpConfig::dims(&c.agent, m, n),
        c.agent.init_range,
    );
    let mut l = Idhp::new(&c.agent, &d, &c.cost(), w, m, n).unwrap();
    let mut plant = by_name("linear").unwrap();
    plant.reset(&c.x0).unwrap();
    for _ in 0..c.steps {
        let x = plant.state().to_vec();
        l.step(&x);
        plant.step(l.control());
    }
    let (f, g) = l.model().matrices();
    assert!(worst(&f, &lin.a) < 1e-5, "F {f:?} against A {:?}", lin.a);
    assert!(worst(&g, &lin.b) < 1e-7, "G {g:?} against B {:?}", lin.b);
}

#[test]
fn a_bad_model_configuration_is_an_error_naming_its_field() {
    let (plant, mut c) = learner_on("cartpole-analytic", "idhp");
    for (model, field) in [
        (
            IdhpConfig {
                forgetting: 0.0,
                ..IdhpConfig::default()
            },
            "idhp.forgetting",
        ),
        (
            IdhpConfig {
                forgetting: 1.5,
                ..IdhpConfig::default()
            },
            "idhp.forgetting",
        ),
        (
            IdhpConfig {
                covariance: f64::NAN,
                ..IdhpConfig::default()
            },
            "idhp.covariance",
        ),
    ] {
        c.idhp = Some(model);
        let e = c.check(plant.as_ref()).unwrap_err().to_string();
        assert!(e.contains(field) && !e.contains('\n'), "{e}");
    }
}

/// On the cart-pole under the physics protocol IDHP balances (measured: seed 8 in 5 trials;
/// docs/algorithm.md, IDHP), and its runs are deterministic bits; it refuses --init.
#[test]
fn idhp_learns_the_cartpole_and_repeats_its_bits() {
    let (_, c) = learner_on("cartpole", "idhp");
    let a = run_twice(&c, "cartpole", 8);
    assert!(a.metrics.success && !a.metrics.diverged, "{:?}", a.metrics);
    assert!(a.metrics.trials <= 10, "{}", a.metrics.trials);
    assert!(a.initial_weights.is_none() && a.final_weights.is_none());
    let e = init_refused(&c, "cartpole");
    assert!(e.to_string().starts_with("init: learner idhp"), "{e}");
}

#[test]
fn idhp_runs_under_etdhp_and_every_state_rule_on_every_plant() {
    let rules = [
        "paper:0",
        "periodic:3",
        "relative:0.1",
        "absolute:0.01",
        "etdhp:0.1",
        "etdhp:0.3",
    ];
    let refused = ["paper:0.5", "value:0.1"];
    super::on_every_plant("idhp", 300, &rules, &refused, |name, rule, out| {
        let m = &out.metrics;
        assert!(
            m.cost.is_finite() && m.eta.is_finite(),
            "{name} {rule}: {m:?}"
        );
        assert!(
            out.final_state.iter().all(|v| v.is_finite()),
            "{name} {rule}"
        );
        if rule != "paper:0" && rule != "periodic:3" {
            // A state rule holds the control on some steps.
            assert!(
                m.events < m.steps as u64 || m.trials > 1,
                "{name} {rule}: {m:?}"
            );
        }
    });
}
