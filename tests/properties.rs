//! Property tests over random weights, states, β and noise: no panic, thresholds ≥ 0, η
//! non-decreasing, finite metrics, `compare` of a file with itself silent, and the results
//! reader total on damaged files.

use edhdp::algorithm::agent::{Agent, AgentConfig};
use edhdp::algorithm::networks::{Dims, Weights};
use edhdp::experiment::config::Config;
use edhdp::experiment::record::{RunRecord, Timing};
use edhdp::experiment::runner::{run, Silent};
use edhdp::plants::{by_name, Cost};
use edhdp::results::meta::Meta;
use edhdp::results::{Cell, PlantRecord, ResultsFile};
use proptest::prelude::*;
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;

fn weights(seed: u64, range: f64, m: usize) -> Weights {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let dims = Dims {
        m,
        n: 1,
        critic_hidden: 6,
        actor_hidden: 6,
        critic_bias: seed.is_multiple_of(2),
    };
    Weights::random(&mut rng, dims, range)
}

proptest! {
    // A fixed seed: the same cases on every run, so that CI is reproducible (a failure found
    // by a random seed once is kept in tests/properties.proptest-regressions and rerun first).
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_213),
        ..ProptestConfig::default()
    })]

    #[test]
    fn agent_steps_never_panic_thresholds_are_nonnegative_and_eta_grows(
        seed in 0u64..1000,
        range in 0.0f64..3.0,
        beta in prop_oneof![Just(0.0), 0.0f64..10.0, 1e-9f64..1e-3],
        states in proptest::collection::vec(proptest::collection::vec(-1e3f64..1e3, 3), 1..60),
    ) {
        let w = weights(seed, range, 3);
        let config = AgentConfig { trigger: edhdp::algorithm::trigger::TriggerSpec::paper(beta), critic_bias: seed.is_multiple_of(2), ..AgentConfig::default() };
        let cost = Cost::diagonal(&[1.0, 0.5, 2.0], &[0.1]);
        let mut agent = Agent::new(&config, &cost, &w, 3, 1).unwrap();
        let mut eta = 0.0;
        for x in &states {
            let info = agent.step(x);
            prop_assert!(!info.threshold.is_nan() && info.threshold >= 0.0, "{:?}", info);
            let now = agent.eta();
            if now.is_finite() {
                prop_assert!(now >= eta, "eta fell from {} to {}", eta, now);
                eta = now;
            }
        }
    }

    #[test]
    fn runs_with_random_noise_never_panic_and_report_finite_metrics(
        plant in prop_oneof![Just("linear"), Just("pendulum-analytic"), Just("cartpole-analytic")],
        seed in 0u64..1000,
        beta in 0.0f64..1.0,
        std in 0.0f64..5.0,
        mean in -1.0f64..1.0,
        start in 0usize..50,
        rate in 0.0f64..2.0,
    ) {
        let mut p = by_name(plant).unwrap();
        let mut c = Config::for_plant(p.as_ref());
        c.agent.trigger = edhdp::algorithm::trigger::TriggerSpec::paper(beta);
        c.agent.l_c = rate;
        c.agent.l_a = rate;
        c.steps = 200;
        c.max_trials = 5;
        c.noise = vec![
            format!("process:gauss:{mean},{std}@{start}..").parse().unwrap(),
            format!("sensor:uniform:{},{}", -std, std).parse().unwrap(),
            format!("actuator:gauss:{mean},{std}").parse().unwrap(),
        ];
        let o = run(&c, p.as_mut(), seed, None, &mut Silent).unwrap();
        let m = &o.metrics;
        for v in [m.cost, m.eta, m.event_ratio, m.final_state_norm, m.max_state_norm] {
            prop_assert!(v.is_finite() && v >= 0.0, "{:?}", m);
        }
        prop_assert!(o.final_state.iter().all(|v| v.is_finite()));
        prop_assert!(m.events as usize <= m.steps + m.trials);
    }

    #[test]
    fn compare_of_a_file_with_itself_reports_no_change(seed in 0u64..500, beta in 0.0f64..0.1) {
        let mut p = by_name("linear").unwrap();
        let mut c = Config::for_plant(p.as_ref());
        c.agent.trigger = edhdp::algorithm::trigger::TriggerSpec::paper(beta);
        c.steps = 100;
        c.seeds = 2;
        c.seed = seed;
        let runs: Vec<RunRecord> = (0..2)
            .map(|i| run(&c, p.as_mut(), seed + i, None, &mut Silent).unwrap().into())
            .collect();
        let cell = Cell::new(PlantRecord::of(p.as_ref()), c, runs, Timing::new(0.1, Some(0.1), 200));
        let file = ResultsFile::new("bench", Meta::now(1), None, vec![cell]);
        let cmp = edhdp::results::compare::compare(&file, &file, 0.0);
        prop_assert!(!cmp.regressed() && cmp.changes.is_empty() && cmp.common == 1);
    }

    #[test]
    fn the_results_reader_is_total_on_damaged_files(
        cut in 0usize..9000,
        flips in proptest::collection::vec((0usize..9000, any::<u8>()), 0..8),
    ) {
        let good = include_bytes!("../fuzz/seeds/results_reader/bench.json");
        let mut bytes = good[..cut.min(good.len())].to_vec();
        for (at, b) in flips {
            if at < bytes.len() {
                bytes[at] = b;
            }
        }
        let path = std::path::Path::new("damaged.json");
        if let Err(e) = edhdp::results::parse(path, &bytes) {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("damaged.json: "), "{}", msg);
            prop_assert!(!msg.contains('\n'));
        }
    }
}

#[test]
fn events_fall_with_beta_on_the_linear_plant_for_these_seeds() {
    // Eq. 25's threshold grows with β, but the trajectory and the weights depend on the events,
    // so fewer events for a larger β is not a theorem in closed loop. It holds on the paper's
    // plant for seeds 0-19 over this grid; `counter_example` below records where it fails.
    let betas = [0.0, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1];
    for seed in 0..20 {
        let mut last = u64::MAX;
        for beta in betas {
            let mut p = by_name("linear").unwrap();
            let mut c = Config::for_plant(p.as_ref());
            c.agent.trigger = edhdp::algorithm::trigger::TriggerSpec::paper(beta);
            let o = run(&c, p.as_mut(), seed, None, &mut Silent).unwrap();
            if o.metrics.diverged {
                continue;
            }
            assert!(
                o.metrics.events <= last,
                "seed {seed}, beta {beta}: {} after {last}",
                o.metrics.events
            );
            last = o.metrics.events;
        }
    }
}

#[test]
fn counter_example_to_monotone_events() {
    // A documented counter-example: on the pendulum with the physics protocol, seed 1 has more
    // events at β = 0.003 than at β = 0.001 (a run that learns later also runs longer, and the
    // event count is a total over all its trials). Event counts per run are not monotone in β.
    let count = |beta: f64| {
        let mut p = by_name("pendulum").unwrap();
        let mut c = Config::for_plant(p.as_ref());
        c.agent.trigger = edhdp::algorithm::trigger::TriggerSpec::paper(beta);
        run(&c, p.as_mut(), 1, None, &mut Silent)
            .unwrap()
            .metrics
            .events
    };
    let (low, high) = (count(0.001), count(0.003));
    println!("pendulum seed 1: {low} events at beta 0.001, {high} at beta 0.003");
    assert_eq!((low, high), (797, 2112));
}
