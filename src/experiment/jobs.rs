//! Many runs at once: the (cell, seed) jobs of a sweep, optionally one shard of them, run in
//! parallel with results that do not depend on the number of threads.

use crate::algorithm::networks::Weights;
use crate::error::Error;
use crate::experiment::clock::{CpuClock, Stopwatch};
use crate::experiment::config::Config;
use crate::experiment::record::{RunRecord, Timing};
use crate::experiment::runner::{run, RunError, Silent};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A slice of a sweep: shard `index` (1-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1 to `count`.
    pub index: usize,
    /// How many shards the sweep is cut into.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        let bad = || {
            Error::invalid(
                "shard",
                format!("shard '{s}' is not I/N with 1 <= I <= N (e.g. 2/4)"),
            )
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// What a cell runs: a configuration and, optionally, initial weights for every seed.
#[derive(Clone, Debug)]
pub struct CellSpec {
    /// The configuration (plant, β, seeds, …).
    pub config: Config,
    /// Initial weights for every run, instead of weights drawn from each seed.
    pub init: Option<Weights>,
}

/// One run of a sweep: seed number `seed_index` of cell `cell`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// Index of the cell.
    pub cell: usize,
    /// Index of the seed within the cell (the seed is `config.seed + seed_index`).
    pub seed_index: usize,
}

/// Every job of `cells`, cell by cell and seed by seed; with a shard, every `count`-th job
/// starting at `index - 1`, so that the shards of a sweep partition its jobs.
pub fn jobs(cells: &[CellSpec], shard: Option<Shard>) -> Vec<Job> {
    let all = cells.iter().enumerate().flat_map(|(cell, spec)| {
        (0..spec.config.seeds).map(move |seed_index| Job { cell, seed_index })
    });
    match shard {
        None => all.collect(),
        Some(s) => all
            .enumerate()
            .filter(|(j, _)| j % s.count == s.index - 1)
            .map(|(_, job)| job)
            .collect(),
    }
}

/// A finished job.
#[derive(Clone, Debug)]
pub struct Finished {
    /// Which (cell, seed) job finished.
    pub job: Job,
    /// What the run left for the results file.
    pub run: RunRecord,
    /// Its wall-clock and CPU time (also in the run's record).
    pub timing: Timing,
}

/// The suite's one parallel engine: `f` of every item on `threads` worker threads (0: one per
/// core), results in item order; the first error wins. Sweeps and figures both run on it.
pub fn parallel<J: Sync, T: Send>(
    items: &[J],
    threads: usize,
    f: &(dyn Fn(&J) -> Result<T, RunError> + Sync),
) -> Result<Vec<T>, RunError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Threads(e.to_string()))?;
    pool.install(|| items.par_iter().map(f).collect())
}

/// Runs `jobs` on `threads` worker threads (0: one per core), calling `on_done` as each
/// finishes (from the worker, in any order), and returns them in job order.
pub fn run_jobs(
    cells: &[CellSpec],
    jobs: &[Job],
    threads: usize,
    on_done: &(dyn Fn(&Finished) + Sync),
) -> Result<Vec<Finished>, RunError> {
    // Cells that differ only in their learner or trigger (a sweep's) share each seed's
    // yardstick: it runs once per seed, not once per cell.
    let yardsticks = Yardsticks::default();
    parallel(jobs, threads, &|job: &Job| {
        let spec = &cells[job.cell];
        let config = &spec.config;
        let mut plant = config
            .build_plant()
            .expect("cell plants are checked before a sweep starts");
        let seed = config.seed + job.seed_index as u64;
        // The run stays on this worker thread from start to end: the thread's CPU clock is
        // the run's.
        let watch = Stopwatch::start(CpuClock::Thread);
        let outcome = run(
            config,
            plant.as_mut(),
            seed,
            spec.init.as_ref(),
            &mut Silent,
        )?;
        let took = watch.stop();
        let timing = Timing::of_run(&took, outcome.metrics.steps);
        let mut run: RunRecord = outcome.into();
        run.timing = Some(took);
        run.lqr_cost = yardsticks.cost(config, plant.as_mut(), seed);
        let done = Finished {
            job: *job,
            run,
            timing,
        };
        on_done(&done);
        Ok(done)
    })
}

/// The yardstick of a run of `config` with the seed `seed`: the cost `J` of the `lqr` learner,
/// time-driven (the plain regulator `u = −K x` at every step), on `plant` with the same
/// configuration otherwise (the same `x(0)`, trials, seeded restarts and noise). `None` for a
/// run of `lqr` itself, where the plant has no linear model or the DARE no solution, and where
/// the regulator's run diverged. Not timed: a cell's timing is its own learner's.
pub fn lqr_cost(config: &Config, plant: &mut dyn edhdp_plants::Plant, seed: u64) -> Option<f64> {
    reference(config).and_then(|r| reference_cost(&r, plant, seed))
}

/// The configuration of [`lqr_cost`]'s run: `config` with the time-driven `lqr` learner, or
/// `None` for a run of `lqr` itself.
fn reference(config: &Config) -> Option<Config> {
    if config.learner == "lqr" {
        return None;
    }
    let mut reference = config.clone();
    reference.learner = "lqr".into();
    reference.agent.trigger = crate::algorithm::trigger::TriggerSpec::paper(0.0);
    reference.init_file = None;
    Some(reference)
}

/// The cost of the reference run `reference` with the seed `seed` (`None` if it diverged or
/// could not run).
fn reference_cost(
    reference: &Config,
    plant: &mut dyn edhdp_plants::Plant,
    seed: u64,
) -> Option<f64> {
    let outcome = run(reference, plant, seed, None, &mut Silent).ok()?;
    (!outcome.metrics.diverged).then_some(outcome.metrics.cost)
}

/// [`lqr_cost`] once per reference configuration and seed among the jobs of one
/// [`run_jobs`]: a sweep's cells differ in their trigger, which the yardstick (time-driven)
/// does not read, so each seed's yardstick runs once instead of once per cell. The same
/// numbers as [`lqr_cost`] for every job: a plant keeps no state across a reset
/// (`plants/tests/registry.rs`), so which job's plant runs the reference does not matter.
#[derive(Debug, Default)]
struct Yardsticks {
    /// The costs found, by the reference configuration (as JSON) and the seed.
    done: std::sync::Mutex<std::collections::HashMap<(String, u64), Option<f64>>>,
}

impl Yardsticks {
    /// [`lqr_cost`] of `config` and `seed`, from the cache or run on `plant`.
    fn cost(&self, config: &Config, plant: &mut dyn edhdp_plants::Plant, seed: u64) -> Option<f64> {
        let reference = reference(config)?;
        let Ok(text) = serde_json::to_string(&reference) else {
            return reference_cost(&reference, plant, seed);
        };
        let key = (text, seed);
        let lock = || self.done.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(cost) = lock().get(&key) {
            return *cost;
        }
        // Not held while the reference runs: two threads may both run it, with one result.
        let cost = reference_cost(&reference, plant, seed);
        lock().insert(key, cost);
        cost
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use edhdp_plants::by_name;

    fn cells(seeds: &[usize]) -> Vec<CellSpec> {
        seeds
            .iter()
            .map(|&s| {
                let p = by_name("linear").unwrap();
                let mut c = Config::for_plant(p.as_ref());
                c.seeds = s;
                CellSpec {
                    config: c,
                    init: None,
                }
            })
            .collect()
    }

    #[test]
    fn shards_partition_the_jobs() {
        let cells = cells(&[3, 5, 2]);
        let all = jobs(&cells, None);
        assert_eq!(all.len(), 10);
        let mut union: Vec<Job> = (1..=4)
            .flat_map(|i| jobs(&cells, Some(Shard { index: i, count: 4 })))
            .collect();
        union.sort_by_key(|j| (j.cell, j.seed_index));
        assert_eq!(union, all);
    }

    #[test]
    fn a_seed_s_yardstick_runs_once_for_cells_that_differ_in_their_trigger() {
        use crate::algorithm::trigger::TriggerSpec;
        let yardsticks = Yardsticks::default();
        for name in ["linear", "cartpole-analytic"] {
            let p = by_name(name).unwrap();
            let mut c = Config::for_plant(p.as_ref());
            c.steps = 300;
            c.max_trials = 3;
            for trigger in ["paper:0", "paper:0.1", "periodic:3"] {
                c.agent.trigger = trigger.parse::<TriggerSpec>().unwrap();
                for seed in [1, 2] {
                    let mut plant = c.build_plant().unwrap();
                    let cached = yardsticks.cost(&c, plant.as_mut(), seed);
                    let direct = lqr_cost(&c, c.build_plant().unwrap().as_mut(), seed);
                    assert!(cached.is_some(), "{name} {trigger}");
                    assert_eq!(cached.map(f64::to_bits), direct.map(f64::to_bits));
                }
            }
        }
        // Two plants, two seeds: four reference runs, not twelve.
        assert_eq!(yardsticks.done.lock().unwrap().len(), 4);
        // The lqr learner has no yardstick.
        let p = by_name("linear").unwrap();
        let mut c = Config::for_plant(p.as_ref());
        c.learner = "lqr".into();
        assert_eq!(
            yardsticks.cost(&c, c.build_plant().unwrap().as_mut(), 1),
            None
        );
    }
}
