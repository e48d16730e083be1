//! [`evaluate`]: a learner from outside the registry (a Python object through the bindings,
//! `edhdp.evaluate`) under the suite's own protocol: the same seeded starts, failure rules,
//! trial limits, success definition, noise and metrics as a bench, into the same results
//! schema, so that `compare`, `plot` and the frontier read it beside a Rust run.

use crate::algorithm::learner::{self, Learner};
use crate::error::Error;
use crate::experiment::clock::{CpuClock, Stopwatch};
use crate::experiment::config::Config;
use crate::experiment::jobs::{jobs, lqr_cost, CellSpec, Shard};
use crate::experiment::record::{RunRecord, Timing};
use crate::experiment::runner::{run_learner, Silent};
use crate::results::meta::Meta;
use crate::results::{Cell, PlantRecord, ResultsFile};

/// A learner from outside the registry: a [`Learner`] that can start a run afresh from a seed,
/// and may have failed in a way its steps could not say (an exception in Python).
pub trait External: Learner {
    /// Starts the run seeded `seed` (every run of a cell calls it first).
    fn reset(&mut self, seed: u64) -> Result<(), Error>;

    /// The error of the last run, if one of its steps failed (taken: the next run starts
    /// clean). A step that fails should leave the control non-finite, so that the run stops
    /// as diverged.
    fn take_error(&mut self) -> Option<Error>;
}

/// Runs `learner` under `config` (checked; its `learner` is `python:<qualified name>` or
/// `sb3:<algorithm>`) over the configuration's seeds, one after the other on this thread,
/// each run with the same plant starts and noise as a bench's run of that seed, and its LQR
/// yardstick beside it. Returns a results file of kind `bench` (one cell), its learner
/// recorded in the configuration. With `shard` `I/N` only every `N`-th seed runs, from the
/// `I`-th, as a sweep's shard (`experiment::jobs::jobs`), and the file records the shard, so
/// that `results::merge` joins the shards' files into the whole bench and refuses a missing
/// one.
pub fn evaluate<L: External>(
    config: &Config,
    learner: &mut L,
    shard: Option<Shard>,
) -> Result<ResultsFile, Error> {
    if !learner::is_external(&config.learner) {
        return Err(Error::bad(
            "learner",
            format!(
                "evaluate runs a learner from outside the registry (python:<name>, \
                 sb3:<name>), not {}",
                config.learner
            ),
        ));
    }
    let mut plant = config.build_plant()?;
    config.check(plant.as_ref())?;
    let record = PlantRecord::of(plant.as_ref());
    let spec = CellSpec {
        config: config.clone(),
        init: None,
    };
    let seeds = jobs(std::slice::from_ref(&spec), shard);
    let mut runs = Vec::with_capacity(seeds.len());
    let mut timing = Timing::default();
    for job in seeds {
        let seed = config.seed + job.seed_index as u64;
        learner.reset(seed)?;
        // The process's CPU clock: the learner may compute on threads of its own (torch).
        let watch = Stopwatch::start(CpuClock::Process);
        let outcome = run_learner(config, plant.as_mut(), seed, learner, &mut Silent);
        let took = watch.stop();
        if let Some(e) = learner.take_error() {
            return Err(e);
        }
        let outcome = outcome?;
        timing = timing.plus(&Timing::of_run(&took, outcome.metrics.steps));
        let mut run: RunRecord = outcome.into();
        run.timing = Some(took);
        run.lqr_cost = lqr_cost(config, plant.as_mut(), seed);
        runs.push(run);
    }
    Ok(ResultsFile::new(
        "bench",
        Meta::now(1),
        shard,
        vec![Cell::new(record, config.clone(), runs, timing)],
    ))
}
