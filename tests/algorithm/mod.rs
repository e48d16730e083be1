//! The agent against its equations (`docs/algorithm.md`), the learner seam, and the LQR
//! yardstick against the Riccati equation.

mod conformance;
mod gradients;
mod grhdp;
mod idhp;
mod learners;
mod lqr;
mod triggers;

use edhdp::algorithm::agent::{AgentConfig, RateSchedule};
use edhdp::algorithm::trigger::TriggerSpec;
use edhdp::experiment::config::Config;
use edhdp::experiment::runner::{run, RunError, RunOutcome, Silent};
use edhdp::plants::{by_name, Cost, Plant};
use serde::Deserialize;

/// A learner's weights as numbered arrays (its `arrays()`), for [`check_gradient`].
trait Arrays: Clone {
    /// The array numbered `a`.
    fn array(&self, a: usize) -> &[f64];
    /// Entry `i` of the array numbered `a`.
    fn entry(&mut self, a: usize, i: usize) -> &mut f64;
}

/// Asserts that central differences (step 1e-6) of `f` in every weight of the arrays `which`
/// of `w` match the same entries of `analytic` within 1e-7 (1 + |analytic|); `what` names the
/// gradient.
fn check_gradient<W: Arrays>(
    w: &W,
    which: &[usize],
    analytic: &W,
    f: &dyn Fn(&W) -> f64,
    what: &str,
) {
    let h = 1e-6;
    for &a in which {
        for i in 0..w.array(a).len() {
            let mut plus = w.clone();
            *plus.entry(a, i) += h;
            let mut minus = w.clone();
            *minus.entry(a, i) -= h;
            let fd = (f(&plus) - f(&minus)) / (2.0 * h);
            let an = analytic.array(a)[i];
            assert!(
                (fd - an).abs() <= 1e-7 * (1.0 + an.abs()),
                "{what}: array {a} entry {i}: analytic {an}, finite differences {fd}"
            );
        }
    }
}

/// What the numpy reference traces of `tests/data/grhdp/` and `tests/data/idhp/` share: the
/// dimensions, the agent's rates and their schedule, its input scale, and the cost.
#[derive(Deserialize)]
struct Reference {
    m: usize,
    n: usize,
    critic_hidden: usize,
    alpha: f64,
    l_c: f64,
    l_a: f64,
    decrement: f64,
    every: usize,
    floor: f64,
    input_scale: Vec<f64>,
    q: Vec<f64>,
    r: Vec<f64>,
}

impl Reference {
    /// The agent of the trace under `trigger`, its actor (action network) of `actor_hidden`
    /// units; the rest at the defaults.
    fn agent(&self, trigger: TriggerSpec, actor_hidden: usize) -> AgentConfig {
        AgentConfig {
            trigger,
            critic_hidden: self.critic_hidden,
            actor_hidden,
            l_c: self.l_c,
            l_a: self.l_a,
            alpha: self.alpha,
            rate_schedule: RateSchedule {
                decrement: self.decrement,
                every: self.every,
                floor: self.floor,
            },
            input_scale: Some(self.input_scale.clone()),
            ..AgentConfig::default()
        }
    }

    /// The cost of the trace.
    fn cost(&self) -> Cost {
        Cost {
            q: self.q.clone(),
            r: self.r.clone(),
        }
    }
}

/// Whether `a` is `b` to 1e-12 (1 + |b|): the reference traces' agreement.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

/// The plant `name` and its configuration for `learner`, which must pass the check.
fn learner_on(name: &str, learner: &str) -> (Box<dyn Plant>, Config) {
    let plant = by_name(name).unwrap();
    let mut c = Config::for_plant(plant.as_ref());
    c.learner = learner.into();
    c.check(plant.as_ref()).unwrap();
    (plant, c)
}

/// Runs `c` from `seed` on a fresh plant `name` twice, asserts that the two runs have the same
/// metrics, and returns the first.
fn run_twice(c: &Config, name: &str, seed: u64) -> RunOutcome {
    let mut p = by_name(name).unwrap();
    let a = run(c, p.as_mut(), seed, None, &mut Silent).unwrap();
    let mut p = by_name(name).unwrap();
    let b = run(c, p.as_mut(), seed, None, &mut Silent).unwrap();
    assert_eq!(a.metrics, b.metrics);
    a
}

/// The error of a run of `c` on the plant `name` from dHDP's initial weights (`--init`), which
/// a learner with weights of another layout refuses.
fn init_refused(c: &Config, name: &str) -> RunError {
    let w = edhdp::experiment::runner::initial_weights(c, 4, 1, 0);
    let mut p = by_name(name).unwrap();
    run(c, p.as_mut(), 0, Some(&w), &mut Silent).unwrap_err()
}

/// Runs `learner` on every plant of the registry under each rule of `rules` (at most `steps`
/// steps and 3 trials, seed 1), each configuration checked first, and hands each run to `each`
/// with the plant's name and the rule; then the rules of `refused` must fail the check.
fn on_every_plant(
    learner: &str,
    steps: usize,
    rules: &[&str],
    refused: &[&str],
    each: impl Fn(&str, &str, &RunOutcome),
) {
    for name in edhdp::plants::NAMES {
        let plant = by_name(name).unwrap();
        let mut c = Config::for_plant(plant.as_ref());
        c.learner = learner.into();
        c.steps = c.steps.min(steps);
        c.max_trials = c.max_trials.min(3);
        for rule in rules {
            c.agent.trigger = rule.parse().unwrap();
            c.check(plant.as_ref())
                .unwrap_or_else(|e| panic!("{name} {rule}: {e}"));
            let mut p = by_name(name).unwrap();
            let out = run(&c, p.as_mut(), 1, None, &mut Silent)
                .unwrap_or_else(|e| panic!("{name} {rule}: {e}"));
            assert!(out.metrics.events >= 1, "{name} {rule}");
            assert!(
                out.metrics.events <= out.metrics.steps as u64,
                "{name} {rule}"
            );
            each(name, rule, &out);
        }
        for rule in refused {
            c.agent.trigger = rule.parse().unwrap();
            let e = c
                .check(plant.as_ref())
                .expect_err(&format!("{name}: {learner} refuses {rule}"))
                .to_string();
            assert!(
                e.contains(&format!("learner {learner}")),
                "{name} {rule}: {e}"
            );
        }
    }
}
