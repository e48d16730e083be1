//! The updates of eqs. 14 and 17 against finite differences of the errors they descend, and the
//! Lipschitz constant of eq. 25 against a direct computation.

use edhdp::algorithm::agent::{Agent, AgentConfig};
use edhdp::algorithm::math::Mat;
use edhdp::algorithm::networks::{Actor, Critic, Weights};
use edhdp::algorithm::trigger::actor_lipschitz;
use edhdp::plants::Cost;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

const M: usize = 3;
const N: usize = 2;

fn weights(seed: u64) -> Weights {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let bias = seed % 2 == 1;
    let dims = edhdp::algorithm::networks::Dims {
        m: M,
        n: N,
        critic_hidden: 5,
        actor_hidden: 4,
        critic_bias: bias,
    };
    Weights::random(&mut rng, dims, 0.9)
}

fn state(rng: &mut Xoshiro256PlusPlus) -> Vec<f64> {
    (0..M).map(|_| rng.random_range(-2.0..2.0)).collect()
}

/// The critic of the weights of `seed`, and a point (x, u) drawn from `rng`.
fn critic_at_a_point(seed: u64, rng: &mut Xoshiro256PlusPlus) -> (Critic, Vec<f64>, Vec<f64>) {
    let (critic, _) = weights(seed).networks().unwrap();
    let x = state(rng);
    let u = (0..N).map(|_| rng.random_range(-3.0..3.0)).collect();
    (critic, x, u)
}

fn value(critic: &Critic, x: &[f64], u: &[f64]) -> f64 {
    let mut h = vec![0.0; critic.hidden_units()];
    critic.hidden(x, u, &mut h);
    critic.value_of(&h)
}

fn control(actor: &Actor, x: &[f64]) -> Vec<f64> {
    let mut h = vec![0.0; actor.hidden_units()];
    actor.hidden(x, &mut h);
    let mut u = vec![0.0; N];
    actor.control_of(&h, &mut u);
    u
}

fn cost() -> Cost {
    Cost {
        q: vec![1.0, 0.2, 0.0, 0.2, 2.0, 0.0, 0.0, 0.0, 0.5],
        r: vec![0.3, 0.05, 0.05, 0.1],
    }
}

#[test]
fn value_gradient_in_u_matches_finite_differences() {
    // ∂V̂/∂u = ω_cᵀ C(k) with C_{l,i} = ½(1 - φ_c,l²) τ_c[l, m+i] (eq. 18), since φ' = ½(1 - φ²).
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    for seed in 0..50 {
        let (critic, x, u) = critic_at_a_point(seed, &mut rng);
        let mut h = vec![0.0; critic.hidden_units()];
        critic.hidden(&x, &u, &mut h);
        let mut grad = vec![0.0; N];
        critic.value_gradient_u(&h, M, &mut grad);
        for (i, g) in grad.iter().enumerate() {
            let fd = central_difference(|u| value(&critic, &x, u), &u, i);
            assert!(
                (fd - g).abs() < 1e-9,
                "seed {seed} u{i}: fd {fd}, analytic {g}"
            );
        }
    }
}

/// Asserts that `after - before = -rate ∂loss/∂w` entry by entry, the derivative taken by central
/// differences of `loss` at `before`, within `tol · (1 + |fd|)`; `what` names the weights.
fn assert_gradient_step(
    what: &str,
    before: &[f64],
    after: &[f64],
    rate: f64,
    tol: f64,
    loss: impl Fn(&[f64]) -> f64,
) {
    for idx in 0..before.len() {
        let fd = central_difference(&loss, before, idx);
        let step = after[idx] - before[idx];
        assert!(
            (step + rate * fd).abs() < tol * (1.0 + fd.abs()),
            "{what} {idx}: step {step}, -rate fd {}",
            -rate * fd
        );
    }
}

/// `∂f/∂v_idx` at `at` by central differences (step 1e-6).
fn central_difference(f: impl Fn(&[f64]) -> f64, at: &[f64], idx: usize) -> f64 {
    let eps = 1e-6;
    let (mut up, mut dn) = (at.to_vec(), at.to_vec());
    up[idx] += eps;
    dn[idx] -= eps;
    (f(&up) - f(&dn)) / (2.0 * eps)
}

/// Which weights of a network a step moves: its output weights ω or its input weights τ.
#[derive(Clone, Copy)]
enum Part {
    Output,
    Input,
}

/// `critic` with the weights of `part` replaced by `v` (row-major).
fn critic_with(critic: &Critic, part: Part, v: &[f64]) -> Critic {
    match part {
        Part::Output => Critic {
            input: critic.input.clone(),
            output: v.to_vec(),
        },
        Part::Input => Critic {
            input: with_entries(&critic.input, v),
            output: critic.output.clone(),
        },
    }
}

/// `actor` with the weights of `part` replaced by `v` (row-major).
fn actor_with(actor: &Actor, part: Part, v: &[f64]) -> Actor {
    match part {
        Part::Output => Actor {
            input: actor.input.clone(),
            output: with_entries(&actor.output, v),
        },
        Part::Input => Actor {
            input: with_entries(&actor.input, v),
            output: actor.output.clone(),
        },
    }
}

/// Asserts that the critic's weights of `part` moved from `case`'s to `after`'s by a gradient
/// step of eq. 14 (l_c = 0.05) on E_c = ½ (V̂(x(k), u(k)) + r(k-1) - V(k-1))², V(k-1) the
/// value of `case`'s critic at (x(k-1), u(k-1)) held fixed (α = 1), the controls being the
/// case's actor's (its [`output`], bipolar with `bipolar`) at x(k-1) and x(k).
fn assert_critic_step(case: &Case, part: Part, after: &Weights, bipolar: bool) {
    let (critic, x0, x1) = (&case.critic, &case.x0[..], &case.x1[..]);
    let (u0, u1) = (
        output(&case.actor, x0, bipolar),
        output(&case.actor, x1, bipolar),
    );
    let v0 = value(critic, x0, &u0);
    let c = cost();
    let r0 =
        edhdp::algorithm::math::quad_form(&c.q, x0) + edhdp::algorithm::math::quad_form(&c.r, &u0);
    let e_c = |v: &[f64]| 0.5 * (value(&critic_with(critic, part, v), x1, &u1) + r0 - v0).powi(2);
    let (before, moved, name) = match part {
        Part::Output => (
            critic.output.clone(),
            after.critic_output.clone(),
            "omega_c",
        ),
        Part::Input => (
            critic.input.as_slice().to_vec(),
            Mat::from_rows(&after.critic_input)
                .unwrap()
                .as_slice()
                .to_vec(),
            "tau_c",
        ),
    };
    let what = format!("seed {} {name}", case.seed);
    assert_gradient_step(&what, &before, &moved, 0.05, 1e-8, e_c);
}

/// Asserts that the actor's weights of `part` moved from `case`'s to `after`'s by a gradient
/// step of eq. 17 (l_a = 0.07) on E_a = ½ V̂(x, û(x))² at x = x(k), V̂ being `critic`'s; with
/// `bipolar`, û = φ(ω_aᵀ φ_a).
fn assert_actor_step(case: &Case, part: Part, critic: &Critic, after: &Weights, bipolar: bool) {
    let (actor, x) = (&case.actor, &case.x1[..]);
    let e_a = |v: &[f64]| {
        0.5 * value(critic, x, &output(&actor_with(actor, part, v), x, bipolar)).powi(2)
    };
    let (before, moved, name) = match part {
        Part::Output => (&actor.output, &after.actor_output, "omega_a"),
        Part::Input => (&actor.input, &after.actor_input, "tau_a"),
    };
    let moved = Mat::from_rows(moved).unwrap();
    let what = format!("seed {} {name}", case.seed);
    assert_gradient_step(&what, before.as_slice(), moved.as_slice(), 0.07, 1e-9, e_a);
}

/// `m` with its entries replaced by `v` (row-major).
fn with_entries(m: &Mat, v: &[f64]) -> Mat {
    let mut out = m.clone();
    out.as_mut_slice().copy_from_slice(v);
    out
}

/// Runs two steps of an agent from `w` at `x0`, then `x1`, its configuration (l_c = 0.05,
/// l_a = 0.07) changed by `change`, and returns the agent.
fn two_steps(w: &Weights, x0: &[f64], x1: &[f64], change: impl Fn(&mut AgentConfig)) -> Agent {
    let mut config = AgentConfig {
        critic_hidden: 5,
        actor_hidden: 4,
        critic_bias: w.critic_input[0].len() == M + N + 1,
        l_c: 0.05,
        l_a: 0.07,
        ..AgentConfig::default()
    };
    change(&mut config);
    let mut agent = Agent::new(&config, &cost(), w, M, N).unwrap();
    agent.step(x0);
    let info = agent.step(x1);
    assert!(info.updated);
    agent
}

/// One case of the update tests: the weights of `seed`, their networks, and the states x(k-1)
/// and x(k) an agent steps through.
struct Case {
    seed: u64,
    w: Weights,
    critic: Critic,
    actor: Actor,
    x0: Vec<f64>,
    x1: Vec<f64>,
}

impl Case {
    /// The agent after its two steps from the case's weights, its configuration changed by
    /// `change` ([`two_steps`]).
    fn two_steps(&self, change: impl Fn(&mut AgentConfig)) -> Agent {
        two_steps(&self.w, &self.x0, &self.x1, change)
    }
}

/// Hands `check` the case of each seed of `seeds`, the states drawn in turn from one stream
/// seeded with `stream`.
fn each_case(stream: u64, seeds: impl IntoIterator<Item = u64>, check: impl Fn(&Case)) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(stream);
    for seed in seeds {
        let w = weights(seed);
        let (critic, actor) = w.networks().unwrap();
        let (x0, x1) = (state(&mut rng), state(&mut rng));
        check(&Case {
            seed,
            w,
            critic,
            actor,
            x0,
            x1,
        });
    }
}

#[test]
fn critic_update_descends_the_td_error() {
    // Eq. 14 is a gradient step on E_c = ½ e_c², e_c = V̂(x(k), u(k)) + r(k-1) - V(k-1), with
    // V(k-1) held fixed (α = 1): Δω_c = -l_c ∂E_c/∂ω_c.
    each_case(2, 0..30, |c| {
        let after = c.two_steps(|_| {}).weights();
        assert_critic_step(c, Part::Output, &after, false);
    });
}

#[test]
fn actor_update_descends_half_the_squared_value() {
    // Eq. 17 is a gradient step on E_a = ½ V̂(x(k), û(x(k)))² through û = ω_aᵀ φ_a, with the
    // critic held at ω_c(k): Δω_a = -l_a ∂E_a/∂ω_a.
    each_case(3, 0..30, |c| {
        let after = c.two_steps(|_| {}).weights();
        assert_actor_step(c, Part::Output, &c.critic, &after, false);
    });
}

#[test]
fn actor_lipschitz_constant_is_half_the_spectral_norm() {
    // L_a = ½ σ_max(τ_a): σ_max² is the top eigenvalue of τ_aᵀ τ_a, found here by power
    // iteration; and no pair of states stretches φ(τ_a x) by more than L_a.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    for seed in 0..20 {
        let (_, actor) = weights(seed).networks().unwrap();
        let tau = &actor.input;
        let mut v = vec![1.0; M];
        let mut lambda = 0.0;
        for _ in 0..2000 {
            let tv: Vec<f64> = (0..tau.rows())
                .map(|l| edhdp::algorithm::math::dot(tau.row(l), &v))
                .collect();
            let mut w = vec![0.0; M];
            for (l, t) in tv.iter().enumerate() {
                for (j, wj) in w.iter_mut().enumerate() {
                    *wj += tau.get(l, j) * t;
                }
            }
            lambda = edhdp::algorithm::math::norm_sq(&w).sqrt();
            v = w.iter().map(|x| x / lambda).collect();
        }
        let la = actor_lipschitz(tau);
        assert!((la - 0.5 * lambda.sqrt()).abs() < 1e-10, "seed {seed}");
        for _ in 0..200 {
            let (a, b) = (state(&mut rng), state(&mut rng));
            let (mut ha, mut hb) = (vec![0.0; 4], vec![0.0; 4]);
            actor.hidden(&a, &mut ha);
            actor.hidden(&b, &mut hb);
            let stretch = edhdp::algorithm::math::dist_sq(&ha, &hb).sqrt()
                / edhdp::algorithm::math::dist_sq(&a, &b).sqrt();
            assert!(stretch <= la * (1.0 + 1e-12));
        }
    }
}

#[test]
fn critic_from_its_state_part_is_bit_identical() {
    // The actor's cycles evaluate the critic from a precomputed τ_c x: the same bits.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for seed in 0..20 {
        let (critic, x, u) = critic_at_a_point(seed, &mut rng);
        let (mut a, mut b, mut base) = (vec![0.0; 5], vec![0.0; 5], vec![0.0; 5]);
        critic.hidden(&x, &u, &mut a);
        critic.state_part(&x, &mut base);
        critic.hidden_from(&base, M, &u, &mut b);
        assert_eq!(a, b, "seed {seed}");
    }
}

#[test]
fn learned_critic_input_weights_descend_the_td_error() {
    // §8.1: τ_c learns by the same gradient as ω_c: Δτ_c = -l_c ∂E_c/∂τ_c with
    // E_c = ½ e_c², V(k-1) held fixed (α = 1) and z = [x(k); u(k)] (and the bias input).
    each_case(6, 0..20, |c| {
        let after = c.two_steps(|a| a.learn_input_weights = true).weights();
        assert_critic_step(c, Part::Input, &after, false);
    });
}

#[test]
fn learned_actor_input_weights_descend_half_the_squared_value() {
    // §8.1: τ_a learns by the same gradient as ω_a: Δτ_a = -l_a ∂E_a/∂τ_a with
    // E_a = ½ V̂(x(k), û(x(k)))², the critic held at its weights before the step's update.
    each_case(7, 0..20, |c| {
        let after = c.two_steps(|a| a.learn_input_weights = true).weights();
        assert_actor_step(c, Part::Input, &c.critic, &after, false);
    });
}

#[test]
fn learned_output_weights_take_the_same_steps_as_fixed_ones() {
    // With one cycle, ω_c and ω_a move by gradients taken before any weight changes, so
    // learning τ as well leaves their step bit for bit as without (§8.1).
    each_case(8, 0..10, |c| {
        let fixed = c.two_steps(|a| a.learn_input_weights = false).weights();
        let learned = c.two_steps(|a| a.learn_input_weights = true).weights();
        let seed = c.seed;
        assert_eq!(fixed.critic_output, learned.critic_output, "seed {seed}");
        assert_eq!(fixed.actor_output, learned.actor_output, "seed {seed}");
        assert_ne!(fixed.actor_input, learned.actor_input, "seed {seed}");
    });
}

#[test]
fn allocation_free_spectral_norm_matches_the_svd() {
    // L_a follows τ_a in the step loop through Jacobi rotations on τ_aᵀτ_a; it must agree
    // with nalgebra's SVD (used at set-up) to rounding.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    for rows in 1..8 {
        for cols in 1..6 {
            let data: Vec<Vec<f64>> = (0..rows)
                .map(|_| (0..cols).map(|_| rng.random_range(-3.0..3.0)).collect())
                .collect();
            let m = Mat::from_rows(&data).unwrap();
            let mut gram = vec![0.0; cols * cols];
            let ones = vec![1.0; cols];
            let fast =
                edhdp::algorithm::math::spectral_norm_in(m.as_slice(), cols, &ones, &mut gram);
            let svd = m.spectral_norm();
            assert!(
                (fast - svd).abs() <= 1e-13 * svd,
                "{rows}x{cols}: {fast} vs {svd}"
            );
        }
    }
}

#[test]
fn input_scale_equals_input_weights_divided_by_the_scale() {
    // With fixed τ, networks that see [x; u] / s are the networks whose input weights are
    // τ / s (column by column): the same updates of ω_c and ω_a, to rounding, and ∂V/∂u in the
    // plant's units through the chain rule.
    let scale = [2.0, 0.5, 4.0, 10.0, 0.25];
    each_case(10, (0..20).step_by(2), |c| {
        let (seed, w, x0, x1) = (c.seed, &c.w, &c.x0, &c.x1);
        let mut divided = w.clone();
        for row in &mut divided.critic_input {
            for (t, s) in row.iter_mut().zip(&scale) {
                *t /= s;
            }
        }
        for row in &mut divided.actor_input {
            for (t, s) in row.iter_mut().zip(&scale) {
                *t /= s;
            }
        }
        let config = |input_scale: Option<Vec<f64>>| AgentConfig {
            critic_hidden: 5,
            actor_hidden: 4,
            l_c: 0.05,
            l_a: 0.07,
            input_scale,
            ..AgentConfig::default()
        };
        let mut a = Agent::new(&config(Some(scale.to_vec())), &cost(), w, M, N).unwrap();
        let mut b = Agent::new(&config(None), &cost(), &divided, M, N).unwrap();
        for x in [x0, x1, x0] {
            a.step(x);
            b.step(x);
        }
        let (wa, wb) = (a.weights(), b.weights());
        let pairs = wa.critic_output.iter().zip(&wb.critic_output).chain(
            wa.actor_output
                .iter()
                .flatten()
                .zip(wb.actor_output.iter().flatten()),
        );
        for (p, q) in pairs {
            assert!(
                (p - q).abs() < 1e-12 * (1.0 + q.abs()),
                "seed {seed}: {p} vs {q}"
            );
        }
    });
}

#[test]
fn lipschitz_constant_is_taken_in_the_plants_units() {
    // With an input scale the actor is x ↦ φ(τ_a (x ⊘ s)): its Lipschitz constant in the
    // plant's units is ½σ_max(τ_a S⁻¹), the constant of eq. 25's threshold.
    let scale = [2.0, 0.5, 4.0];
    let inv: Vec<f64> = scale.iter().map(|s| 1.0 / s).collect();
    let w = weights(4);
    let (_, actor) = w.networks().unwrap();
    let divided: Vec<Vec<f64>> = w
        .actor_input
        .iter()
        .map(|r| r.iter().zip(&scale).map(|(t, s)| t / s).collect())
        .collect();
    let direct = Mat::from_rows(&divided).unwrap().spectral_norm();
    let mut gram = vec![0.0; M * M];
    let fast = edhdp::algorithm::math::spectral_norm_in(actor.input.as_slice(), M, &inv, &mut gram);
    assert!(
        (fast - direct).abs() <= 1e-13 * direct,
        "{fast} vs {direct}"
    );
    let config = AgentConfig {
        critic_hidden: 5,
        actor_hidden: 4,
        trigger: edhdp::algorithm::trigger::TriggerSpec::paper(0.5),
        input_scale: Some(vec![2.0, 0.5, 4.0, 1.0, 1.0]),
        ..AgentConfig::default()
    };
    let threshold = |a: &Agent| {
        a.trigger()
            .test(&edhdp::algorithm::trigger::Situation::new(
                1,
                &[1.0, 0.0, 0.0],
                &[0.0; 3],
                1.0,
                (0.0, 0.0),
            ))
            .threshold
    };
    let agent = Agent::new(&config, &cost(), &w, M, N).unwrap();
    let t = threshold(&agent);
    let expected_ratio = (actor_lipschitz(&actor.input) / (0.5 * direct)).powi(2);
    let unscaled = threshold(
        &Agent::new(
            &AgentConfig {
                input_scale: None,
                ..config.clone()
            },
            &cost(),
            &w,
            M,
            N,
        )
        .unwrap(),
    );
    assert!((t / unscaled - expected_ratio).abs() < 1e-12 * expected_ratio);
}

/// The bipolar output `φ(ω_aᵀ φ_a)` of `actor` at `x` (Si & Wang's action network).
fn bipolar_control(actor: &Actor, x: &[f64]) -> Vec<f64> {
    control(actor, x)
        .into_iter()
        .map(edhdp::algorithm::sigmoid::bipolar_sigmoid)
        .collect()
}

/// The output of `actor` at `x`: [`bipolar_control`] with `bipolar`, else [`control`].
fn output(actor: &Actor, x: &[f64], bipolar: bool) -> Vec<f64> {
    if bipolar {
        bipolar_control(actor, x)
    } else {
        control(actor, x)
    }
}

#[test]
fn bipolar_actor_output_descends_half_the_squared_value() {
    // With u = φ(ω_aᵀ φ_a) the actor's steps are still gradient steps on ½ V̂(x, u(x))²: the
    // chain rule through the output adds its slope ½(1 - u²), for ω_a and for τ_a.
    each_case(9, 0..20, |c| {
        let after = c
            .two_steps(|a| {
                a.bipolar_output = true;
                a.learn_input_weights = true;
            })
            .weights();
        for part in [Part::Output, Part::Input] {
            assert_actor_step(c, part, &c.critic, &after, true);
        }
    });
}

#[test]
fn critic_first_trains_the_actor_against_the_trained_critic() {
    // Si & Wang's order: eq. 14 first (V(k-1) is the critic's value of x(k-1) and the control
    // applied there, unchanged since no update happened in between), then eq. 17 against the
    // critic as it is after its step; the control applied is the trained actor's output.
    each_case(10, 0..20, |c| {
        let agent = c.two_steps(|a| {
            a.critic_first = true;
            a.bipolar_output = true;
        });
        let after = agent.weights();
        assert_critic_step(c, Part::Output, &after, true);
        let trained = critic_with(&c.critic, Part::Output, &after.critic_output);
        assert_actor_step(c, Part::Output, &trained, &after, true);
        let applied = bipolar_control(
            &Actor {
                input: c.actor.input.clone(),
                output: Mat::from_rows(&after.actor_output).unwrap(),
            },
            &c.x1,
        );
        assert_eq!(agent.control(), &applied[..], "seed {}", c.seed);
    });
}

#[test]
fn redrawn_weights_are_the_draw_of_weights_random() {
    // A re-draw after repeated quick failures (Si & Wang's restart) must give the learner
    // exactly the weights a fresh run with that random stream would start from, however the
    // weights had moved: the in-place draw follows `Weights::random`'s order.
    for seed in 0..4 {
        let w = weights(seed);
        let mut agent = two_steps(&w, &[0.1, -0.2, 0.3], &[0.2, 0.1, -0.1], |c| {
            c.learn_input_weights = true;
        });
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(100 + seed);
        agent.redraw_weights(&mut rng, 0.9);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(100 + seed);
        let dims = edhdp::algorithm::networks::Dims {
            m: M,
            n: N,
            critic_hidden: 5,
            actor_hidden: 4,
            critic_bias: seed % 2 == 1,
        };
        assert_eq!(agent.weights(), Weights::random(&mut rng, dims, 0.9));
    }
}
