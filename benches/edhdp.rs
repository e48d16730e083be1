//! Criterion benches, one binary with topic groups: the plant step alone, φ over a hidden layer
//! (one call per unit against the vector lanes), the agent alone (an event step and a non-event
//! step), the non-event step of every trigger rule, closed loops of every plant across β, with
//! each episode's step and update counts printed next to its timing, a converging run, and a
//! cell's statistics against its runs. Inputs are seeded.
//!
//! `cargo bench` measures; `cargo bench -- --test` runs every bench once, unmeasured.

use criterion::measurement::WallTime;
use criterion::{criterion_group, BatchSize, BenchmarkGroup, BenchmarkId, Criterion, Throughput};
use edhdp::algorithm::agent::{Agent, AgentConfig};
use edhdp::algorithm::learner::{Learner, StepInfo};
use edhdp::experiment::config::Config;
use edhdp::experiment::metrics::{Aggregate, RunMetrics};
use edhdp::experiment::runner::{initial_weights, run, Episode, Observer, Silent};
use edhdp::plants::{by_name, Plant};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use std::hint::black_box;
use std::time::Duration;

/// Every registered plant, twins included.
const PLANTS: &[&str] = edhdp::plants::NAMES;

/// The primary plants (no twins), in registry order.
fn primary() -> Vec<&'static str> {
    edhdp::plants::primary().map(|r| r.name).collect()
}
const BETAS: &[f64] = &[0.0, 0.001, 0.01, 0.1, 0.5];
/// The seed of every closed-loop episode (seed 0 diverges at β = 0 on the linear plant).
const SEED: u64 = 1;

/// Seeded controls in ±2, the range a learning controller starts in.
fn controls(n: usize) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    (0..n).map(|_| rng.random_range(-2.0..2.0)).collect()
}

/// States the plant visits under seeded controls, restarting at x0 when it fails.
fn states(name: &str, n: usize) -> Vec<Vec<f64>> {
    let mut p = by_name(name).unwrap();
    let x0 = p.default_x0();
    p.reset(&x0).unwrap();
    let mut out = Vec::with_capacity(n);
    for u in controls(n) {
        out.push(p.state().to_vec());
        p.step(&[0.1 * u]);
        if p.failed() {
            p.reset(&x0).unwrap();
        }
    }
    out
}

fn plant_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("plant_step");
    let us = controls(1024);
    for name in PLANTS {
        let mut p = by_name(name).unwrap();
        let x0 = p.default_x0();
        p.reset(&x0).unwrap();
        let mut i = 0;
        g.bench_function(*name, |b| {
            b.iter(|| {
                i = (i + 1) % us.len();
                if i == 0 {
                    p.reset(&x0).unwrap();
                }
                p.step(black_box(&us[i..i + 1]));
                black_box(p.state()[0])
            })
        });
    }
    g.finish();
}

/// An agent of the paper's configuration for `plant` with threshold scale `beta`.
fn agent(plant: &dyn Plant, beta: f64) -> Agent {
    agent_with(
        plant,
        AgentConfig {
            trigger: edhdp::algorithm::trigger::TriggerSpec::paper(beta),
            ..AgentConfig::default()
        },
    )
}

/// An agent of configuration `agent` for `plant`, with the plant's cost and seeded weights.
fn agent_with(plant: &dyn Plant, agent: AgentConfig) -> Agent {
    let mut config = Config::for_plant(plant);
    config.agent = agent;
    let (m, n) = (plant.state_dim(), plant.control_dim());
    let w = initial_weights(&config, m, n, SEED);
    Agent::new(&config.agent, &config.cost(), &w, m, n).unwrap()
}

/// Benches `a.step` at the states `xs` in turn, after a first step at `xs[0]`: every step an
/// event when `events`, else none (checked in debug builds).
fn bench_steps(
    g: &mut BenchmarkGroup<'_, WallTime>,
    id: BenchmarkId,
    a: &mut Agent,
    xs: &[Vec<f64>],
    events: bool,
) {
    a.step(&xs[0]);
    let mut i = 0;
    g.bench_function(id, |b| {
        b.iter(|| {
            i = (i + 1) % xs.len();
            let info = a.step(black_box(&xs[i]));
            debug_assert_eq!(info.event, events);
            black_box(a.control()[0])
        })
    });
}

fn agent_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("agent_step");
    for name in primary() {
        let p = by_name(name).unwrap();
        let xs = states(name, 1024);
        // β = 0: every step is an event (actor, critic, both updates).
        let mut a = agent(p.as_ref(), 0.0);
        bench_steps(&mut g, BenchmarkId::new("event", name), &mut a, &xs, true);
        // β huge: after k = 0 no step is an event; only the trigger runs.
        let mut a = agent(p.as_ref(), 1e12);
        bench_steps(
            &mut g,
            BenchmarkId::new("non_event", name),
            &mut a,
            &xs,
            false,
        );
    }
    g.finish();
}

/// The fixed episode of a closed-loop bench: the plant's default configuration, one seed,
/// at most 2000 steps a trial and 10 trials.
fn episode(name: &str, beta: f64) -> Config {
    let p = by_name(name).unwrap();
    let mut c = Config::for_plant(p.as_ref());
    c.agent.trigger = edhdp::algorithm::trigger::TriggerSpec::paper(beta);
    c.steps = 2000;
    c.max_trials = 10;
    c
}

/// One iteration is the whole run of `config` on a fresh `plant` with seed [`SEED`]; the
/// set-up (plant, weights, agent) is not timed.
fn whole_run(b: &mut criterion::Bencher<'_>, plant: &str, config: &Config) {
    b.iter_batched(
        || {
            let p = by_name(plant).unwrap();
            let e = Episode::new(config, p.as_ref(), SEED, None).unwrap();
            (p, e)
        },
        |(mut p, e)| e.run(p.as_mut(), &mut Silent).unwrap(),
        BatchSize::LargeInput,
    )
}

fn closed_loop(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10).measurement_time(Duration::from_secs(2));
    for name in primary() {
        for &beta in BETAS {
            let config = episode(name, beta);
            let mut p = by_name(name).unwrap();
            let o = run(&config, p.as_mut(), SEED, None, &mut Silent).unwrap();
            let (steps, updates) = (o.metrics.steps as u64, o.metrics.updates);
            // The counts are deterministic: they are part of the benchmark's name, so that a
            // reader sees them next to the time (and throughput, in steps per second).
            let id = format!("{name}/beta={beta}/steps={steps}/updates={updates}");
            println!("closed_loop {id}");
            g.throughput(Throughput::Elements(steps.max(1)));
            g.bench_function(id, |b| whole_run(b, name, &config));
        }
    }
    g.finish();
}

/// Steps of one timed batch of the overhead group.
const BATCH: usize = 200;

/// `BATCH` closed-loop steps from x0 with a fresh copy of `proto`: the agent sees the
/// plant's state, the plant takes the agent's control; a failed trial restarts at x0. Fresh
/// copies keep every batch in the healthy regime (a learner left running on the linear plant
/// at β = 0 can diverge, and NaN arithmetic would be timed instead).
fn batch(p: &mut dyn Plant, a: &mut Agent, x: &mut [f64], x0: &[f64]) {
    p.reset(x0).unwrap();
    for _ in 0..BATCH {
        x.copy_from_slice(p.state());
        a.step(x);
        p.step(a.control());
        if p.failed() {
            p.reset(x0).unwrap();
            a.new_trial();
        }
    }
}

/// The actor's and the critic's training cycles a step over one `overhead/protocol/P` batch
/// (deterministic: the same agent from the same state).
fn protocol_cycles(name: &str) -> (f64, f64) {
    let mut p = by_name(name).unwrap();
    let x0 = p.default_x0();
    let mut a = agent_with(p.as_ref(), Config::for_plant(p.as_ref()).agent);
    let mut x = x0.clone();
    batch(p.as_mut(), &mut a, &mut x, &x0);
    let c = a.counters();
    let per_step = |n: u64| n as f64 / BATCH as f64;
    (per_step(c.actor_cycles), per_step(c.critic_cycles))
}

/// What learning costs on top of the plant: per batch of `BATCH` steps, the plant alone, the
/// plant with the paper's agent (one update cycle; β = 0, every step an event, and β huge, no
/// event after the first) and, on the physics plants, with the default protocol's agent
/// (α = 0.95, up to 50 + 100 cycles per update).
fn overhead(c: &mut Criterion) {
    let mut g = c.benchmark_group("overhead");
    g.throughput(Throughput::Elements(BATCH as u64));
    for name in primary() {
        let mut p = by_name(name).unwrap();
        let x0 = p.default_x0();
        let us = controls(BATCH);
        g.bench_function(BenchmarkId::new("plant", name), |b| {
            b.iter(|| {
                p.reset(&x0).unwrap();
                for u in &us {
                    p.step(black_box(std::slice::from_ref(u)));
                    if p.failed() {
                        p.reset(&x0).unwrap();
                    }
                }
            })
        });
        let mut agents = vec![
            ("event", agent(p.as_ref(), 0.0)),
            ("non_event", agent(p.as_ref(), 1e12)),
        ];
        if name != "linear" {
            let protocol = Config::for_plant(p.as_ref()).agent;
            agents.push(("protocol", agent_with(p.as_ref(), protocol)));
        }
        for (what, proto) in agents {
            let mut x = x0.clone();
            g.bench_function(BenchmarkId::new(what, name), |b| {
                b.iter_batched_ref(
                    || proto.clone(),
                    |a| batch(p.as_mut(), a, &mut x, &x0),
                    BatchSize::SmallInput,
                )
            });
        }
    }
    g.finish();
}

/// The seeds of the whole runs of [`whole_runs`].
const RUN_SEEDS: [u64; 2] = [1, 2];

/// Every step's state and the input the plant took, in order, over a whole run.
#[derive(Default)]
struct Recorder {
    states: Vec<f64>,
    inputs: Vec<f64>,
}

impl Observer for Recorder {
    fn observe(&mut self, _: usize, x_seen: &[f64], agent: &dyn Learner, _: &StepInfo) {
        self.states.extend_from_slice(x_seen);
        let start = self.inputs.len();
        self.inputs.extend_from_slice(agent.control());
        agent.actuate(&mut self.inputs[start..]);
    }
}

/// The plant's own work in a recorded run: from each recorded state the recorded input,
/// resetting the plant where the run started a trial (its state is then not the recorded one).
/// Returns the number of resets.
fn replay(p: &mut dyn Plant, r: &Recorder) -> usize {
    let (m, n) = (p.state_dim(), p.control_dim());
    let mut resets = 0;
    for (x, u) in r.states.chunks_exact(m).zip(r.inputs.chunks_exact(n)) {
        if p.state() != x {
            p.reset(x).unwrap();
            resets += 1;
        }
        p.step(u);
        black_box(p.failed());
    }
    resets
}

/// What learning costs over whole runs of the default protocol (seeds [`RUN_SEEDS`], every
/// trial until success or the trial limit), against the plant alone replaying those runs'
/// inputs from their trials' starts: the agent's share as a run spends it, early cycles that
/// run to their limit and late ones that stop at once alike. (`overhead/protocol` above is the
/// first 200 steps of a fresh agent only.)
fn whole_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("overhead");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for name in primary().into_iter().filter(|n| *n != "linear") {
        let p = by_name(name).unwrap();
        let config = Config::for_plant(p.as_ref());
        let mut records = Vec::new();
        let (mut steps, mut trials, mut replay_resets) = (0, 0, 0);
        for seed in RUN_SEEDS {
            let mut p = by_name(name).unwrap();
            let mut r = Recorder::default();
            let o = run(&config, p.as_mut(), seed, None, &mut r).unwrap();
            // The replay does the run's plant work: it resets at least where each trial began.
            // (A rapier plant reset from a state it reported can differ from the run's in the
            // last bit of its internal rotation, so the pendulum replay resets a few more times.)
            let resets = replay(by_name(name).unwrap().as_mut(), &r);
            assert!(
                resets >= o.metrics.trials,
                "{name}: the replay left the run"
            );
            steps += o.metrics.steps;
            trials += o.metrics.trials;
            replay_resets += resets;
            records.push(r);
        }
        println!(
            "overhead {name}: whole runs of seeds {RUN_SEEDS:?}: {steps} steps, {trials} trials; \
             the replay resets {replay_resets} times"
        );
        g.throughput(Throughput::Elements(steps as u64));
        g.bench_function(BenchmarkId::new("runs", name), |b| {
            b.iter_batched(
                || {
                    RUN_SEEDS.map(|seed| {
                        let p = by_name(name).unwrap();
                        let e = Episode::new(&config, p.as_ref(), seed, None).unwrap();
                        (p, e)
                    })
                },
                |runs| {
                    for (mut p, e) in runs {
                        black_box(e.run(p.as_mut(), &mut Silent).unwrap());
                    }
                },
                BatchSize::LargeInput,
            )
        });
        let mut plants: Vec<_> = RUN_SEEDS.iter().map(|_| by_name(name).unwrap()).collect();
        g.bench_function(BenchmarkId::new("replay", name), |b| {
            b.iter(|| {
                for (p, r) in plants.iter_mut().zip(&records) {
                    black_box(replay(p.as_mut(), r));
                }
            })
        });
    }
    g.finish();
}

/// Criterion's point estimate of the mean time of `group/id` in this run, in ns.
/// When this bench process started: estimates written before it are another run's.
static STARTED: std::sync::OnceLock<std::time::SystemTime> = std::sync::OnceLock::new();

/// The estimate criterion prints on its `time:` line (the slope when it has one, else the
/// mean) of `group/id`, if that bench was measured by this invocation.
fn estimate(group: &str, id: &str) -> Option<f64> {
    let path = format!("target/criterion/{group}/{id}/new/estimates.json");
    let written = std::fs::metadata(&path).ok()?.modified().ok()?;
    if written < *STARTED.get()? {
        return None;
    }
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["slope"]["point_estimate"]
        .as_f64()
        .or_else(|| v["mean"]["point_estimate"].as_f64())
}

/// The ratios `docs/performance.md` quotes, from this invocation's estimates only (a ratio
/// whose benches were not both measured now is left out).
fn ratios() {
    let r = |a: &str, b: &str| Some(estimate("overhead", a)? / estimate("overhead", b)?);
    let mut lines = Vec::new();
    if let Some(q) = r("non_event/linear", "event/linear") {
        lines.push(format!(
            "linear: a non-event step costs {q:.3} of an event step (plant included)"
        ));
    }
    for name in primary().into_iter().filter(|n| *n != "linear") {
        for what in ["event", "non_event", "protocol"] {
            if let Some(q) = r(&format!("{what}/{name}"), &format!("plant/{name}")) {
                lines.push(format!(
                    "{name}: learning ({what}) adds {:+.1} % to the plant's own step",
                    100.0 * (q - 1.0)
                ));
            }
        }
    }
    for name in primary().into_iter().filter(|n| *n != "linear") {
        let (Some(protocol), Some(plant)) = (
            estimate("overhead", &format!("protocol/{name}")),
            estimate("overhead", &format!("plant/{name}")),
        ) else {
            continue;
        };
        let (actor, critic) = protocol_cycles(name);
        lines.push(format!(
            "{name}: the protocol's agent takes {:.0} ns per actor cycle, all its other work included ({actor:.1} actor and {critic:.1} critic cycles a step)",
            (protocol - plant) / (BATCH as f64 * actor)
        ));
    }
    for name in primary().into_iter().filter(|n| *n != "linear") {
        if let Some(q) = r(&format!("runs/{name}"), &format!("replay/{name}")) {
            lines.push(format!(
                "{name}: over whole default runs (seeds {RUN_SEEDS:?}) learning adds {:+.1} % to the plant's own steps",
                100.0 * (q - 1.0)
            ));
        }
    }
    let per_step = |steps: f64, id: &str| Some(estimate("convergence", id)? / steps);
    if let (Some(all), Some(first)) = (
        per_step(2e6, "linear_beta0_seed1/2000000"),
        per_step(1.4e5, "linear_beta0_seed1/140000"),
    ) {
        lines.push(format!(
            "linear, converging: a step over 2,000,000 steps costs {:.2}× one over the first 140,000",
            all / first
        ));
    }
    if let (Some(stats), Some(runs)) = (
        estimate("statistics", "aggregate"),
        estimate("statistics", "runs"),
    ) {
        lines.push(format!(
            "linear, 1000 one-step runs: their statistics take {:.2}× the time of the runs",
            stats / runs
        ));
    }
    if !lines.is_empty() {
        println!("\nratios of this run:");
        for l in lines {
            println!("  {l}");
        }
    }
}

/// The non-event step of every trigger rule on the linear plant: the rule's test alone (each
/// parameter is far past its range, so after k = 0 no step is an event; `etdhp`, whose ρ stays
/// below ½, is held by a dead band far past the states instead; `value` evaluates the critic
/// twice a step to decide).
fn trigger_rules(c: &mut Criterion) {
    let mut g = c.benchmark_group("trigger_non_event");
    let p = by_name("linear").unwrap();
    let xs = states("linear", 1024);
    for rule in edhdp::algorithm::trigger::RULES {
        let (parameter, dead_band) = match rule.name {
            "periodic" => (1e9, 0.0),
            "etdhp" => (0.49, 1e12),
            _ => (1e12, 0.0),
        };
        let trigger = format!("{}:{parameter}", rule.name).parse().unwrap();
        let mut a = agent_with(
            p.as_ref(),
            AgentConfig {
                trigger,
                dead_band,
                ..AgentConfig::default()
            },
        );
        bench_steps(
            &mut g,
            BenchmarkId::from_parameter(rule.name),
            &mut a,
            &xs,
            false,
        );
    }
    g.finish();
}

/// A run that converges: the linear plant at β = 0, seed 1, learns a controller that drives
/// its state to the origin. Without the runner's flush of state components below
/// `runner::TINY` it reached subnormal states at step 140,786 and stayed there, each step then
/// costing about 8× (docs/performance.md); with it the state becomes exactly 0. One iteration
/// is the whole run; throughput is per step, so the two ids compare the cost of a step over
/// the first 140,000 steps and over all 2,000,000.
fn convergence(c: &mut Criterion) {
    let mut g = c.benchmark_group("convergence");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for steps in [140_000usize, 2_000_000] {
        let p = by_name("linear").unwrap();
        let mut config = Config::for_plant(p.as_ref());
        config.steps = steps;
        g.throughput(Throughput::Elements(steps as u64));
        g.bench_function(BenchmarkId::new("linear_beta0_seed1", steps), |b| {
            whole_run(b, "linear", &config)
        });
    }
    g.finish();
}

/// A cell's statistics against its runs, for the cell where statistics weigh most:
/// `bench --plant linear --seeds 1000 --steps 1`. `runs` is its 1000 one-step runs (set-up
/// included, as the CLI does them); `aggregate` is the summaries of their metrics (the
/// bootstrap resamples the runs once for the metrics that vary: here the cost and both state
/// norms).
fn statistics(c: &mut Criterion) {
    let mut g = c.benchmark_group("statistics");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    let p = by_name("linear").unwrap();
    let mut config = Config::for_plant(p.as_ref());
    config.steps = 1;
    let one_step_runs = |config: &Config| {
        let mut p = by_name("linear").unwrap();
        (0..1000u64)
            .map(|seed| {
                run(config, p.as_mut(), seed, None, &mut Silent)
                    .unwrap()
                    .metrics
            })
            .collect::<Vec<_>>()
    };
    g.bench_function("runs", |b| b.iter(|| one_step_runs(&config)));
    let metrics = one_step_runs(&config);
    let refs: Vec<&RunMetrics> = metrics.iter().collect();
    g.bench_function("aggregate", |b| b.iter(|| Aggregate::of(black_box(&refs))));
    g.finish();
}

/// `φ` over a hidden layer of N units (seeded arguments in ±8, the range of the networks' inputs):
/// one `bipolar_sigmoid` per unit against `bipolar_sigmoid_in_place` over the layer (same bits).
fn sigmoid(c: &mut Criterion) {
    let mut g = c.benchmark_group("sigmoid");
    for n in [6usize, 12, 128, 512] {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(n as u64);
        let s: Vec<f64> = (0..n).map(|_| rng.random_range(-8.0..8.0)).collect();
        let mut v = s.clone();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(BenchmarkId::new("scalar", n), |b| {
            b.iter(|| {
                v.copy_from_slice(black_box(&s));
                for x in v.iter_mut() {
                    *x = edhdp::algorithm::sigmoid::bipolar_sigmoid(*x);
                }
                black_box(&v);
            })
        });
        g.bench_function(BenchmarkId::new("lanes", n), |b| {
            b.iter(|| {
                v.copy_from_slice(black_box(&s));
                edhdp::algorithm::sigmoid::bipolar_sigmoid_in_place(&mut v);
                black_box(&v);
            })
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    plant_step,
    sigmoid,
    agent_step,
    trigger_rules,
    overhead,
    whole_runs,
    closed_loop,
    convergence,
    statistics
);

fn main() {
    let _ = STARTED.set(std::time::SystemTime::now());
    benches();
    Criterion::default().configure_from_args().final_summary();
    if !std::env::args().any(|a| a == "--test" || a == "--list") {
        ratios();
    }
}
