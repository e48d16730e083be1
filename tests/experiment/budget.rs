//! The step budget: a cap on a run's plant steps over all its trials. The run ends, without
//! success, once its trials have taken that many steps; a trial succeeds only when it lasts
//! the run's `steps`; a budget the run does not reach leaves it as it was, to the bit.

use edhdp::experiment::config::{Config, MAX_STEP_BUDGET};
use edhdp::experiment::runner::{run, RunOutcome, Silent};
use edhdp::plants::{by_name, Plant};

/// The run of `c` seeded `seed` on `plant`.
fn outcome(c: &Config, plant: &mut dyn Plant, seed: u64) -> RunOutcome {
    run(c, plant, seed, None, &mut Silent).unwrap()
}

/// The paper's agent on the cart-pole, which does not balance it: every trial falls.
fn falling_cartpole(max_trials: usize) -> (Box<dyn Plant>, Config) {
    let plant = by_name("cartpole").unwrap();
    let mut c = Config::for_plant(plant.as_ref());
    c.agent = edhdp::algorithm::agent::AgentConfig::default();
    c.agent.input_scale = None;
    c.max_trials = max_trials;
    c.steps = 3000;
    (plant, c)
}

#[test]
fn a_step_budget_smaller_than_a_trial_ends_the_run_without_success() {
    // The linear plant cannot fail: one trial of `steps` steps, cut at the budget.
    let mut plant = by_name("linear").unwrap();
    let mut c = Config::for_plant(plant.as_ref());
    c.steps = 500;
    c.step_budget = Some(200);
    let o = outcome(&c, plant.as_mut(), 3);
    assert_eq!((o.metrics.steps, o.metrics.trials), (200, 1));
    assert_eq!(o.metrics.last_trial_steps, 200);
    assert!(!o.metrics.success && !o.metrics.diverged);
    // The same 200 steps as the first 200 of the run without a budget: a run of 200 steps
    // (which succeeds, having lasted its `steps`) has the same measurements but success.
    c.step_budget = None;
    c.steps = 200;
    let short = outcome(&c, plant.as_mut(), 3);
    assert!(short.metrics.success);
    let mut cut = o.clone();
    cut.metrics.success = true;
    assert_eq!(cut, short);
}

#[test]
fn a_step_budget_the_run_does_not_reach_changes_no_bit() {
    // Seed 0 of the physics protocol balances the pendulum: its steps to success are the
    // least budget that leaves the run as it is; one step fewer ends it without success.
    let mut plant = by_name("pendulum").unwrap();
    let mut c = Config::for_plant(plant.as_ref());
    let free = outcome(&c, plant.as_mut(), 0);
    assert!(free.metrics.success, "{:?}", free.metrics);
    let needed = free.metrics.steps;
    for budget in [needed, needed + 1, 10 * needed, MAX_STEP_BUDGET] {
        c.step_budget = Some(budget);
        assert_eq!(outcome(&c, plant.as_mut(), 0), free, "budget {budget}");
    }
    c.step_budget = Some(needed - 1);
    let short = outcome(&c, plant.as_mut(), 0);
    assert_eq!(short.metrics.steps, needed - 1);
    assert_eq!(short.metrics.trials, free.metrics.trials);
    assert_eq!(short.metrics.last_trial_steps, c.steps - 1);
    assert!(!short.metrics.success && !short.metrics.diverged);
}

#[test]
fn a_step_budget_counts_the_steps_of_every_trial() {
    // Three failed trials take `spent` steps. A budget of `spent` ends the run at the third
    // failure, as a limit of three trials does (the same outcome, to the bit); ten steps more
    // start a fourth trial and stop it after ten steps.
    let (mut plant, c) = falling_cartpole(3);
    let three = outcome(&c, plant.as_mut(), 2);
    assert_eq!(three.metrics.trials, 3);
    assert!(!three.metrics.success && !three.metrics.diverged);
    let spent = three.metrics.steps;
    assert!(
        spent > three.metrics.last_trial_steps,
        "several trials' steps"
    );

    let (mut plant, mut c) = falling_cartpole(7);
    c.step_budget = Some(spent);
    assert_eq!(outcome(&c, plant.as_mut(), 2), three);

    let (mut plant, four) = falling_cartpole(4);
    let four = outcome(&four, plant.as_mut(), 2);
    assert!(four.metrics.last_trial_steps > 10, "{:?}", four.metrics);
    c.step_budget = Some(spent + 10);
    let o = outcome(&c, plant.as_mut(), 2);
    assert_eq!((o.metrics.steps, o.metrics.trials), (spent + 10, 4));
    assert_eq!(o.metrics.last_trial_steps, 10);
    assert!(!o.metrics.success && !o.metrics.diverged);
    // Its last trial did not fail: one update fewer than events (docs/results-format.md,
    // counts), where the run that ended at a failure has as many.
    assert_eq!(o.metrics.updates, o.metrics.events - 1);
    assert_eq!(three.metrics.updates, three.metrics.events);
}

#[test]
fn a_step_budget_is_checked_and_recorded_only_when_set() {
    let plant = by_name("linear").unwrap();
    let mut c = Config::for_plant(plant.as_ref());
    let json = serde_json::to_value(&c).unwrap();
    assert!(json.get("step_budget").is_none(), "{json}");
    c.step_budget = Some(1234);
    let json = serde_json::to_value(&c).unwrap();
    assert_eq!(json["step_budget"], 1234);
    assert_eq!(serde_json::from_value::<Config>(json).unwrap(), c);
    c.check(plant.as_ref()).unwrap();
    for bad in [0, MAX_STEP_BUDGET + 1] {
        c.step_budget = Some(bad);
        let e = c.check(plant.as_ref()).unwrap_err();
        assert_eq!(e.field(), Some("step_budget"), "{e}");
        assert!(e.to_string().starts_with("step_budget must be"), "{e}");
        assert!(!e.to_string().contains('\n'), "{e}");
    }
}
