//! [`bench()`]: one configuration over several seeds into one results file, with the per-step
//! trace of its first run when asked for.

use crate::algorithm::networks::Weights;
use crate::error::Error;
use crate::experiment::config::Config;
use crate::experiment::jobs::CellSpec;
use crate::experiment::runner::run;
use crate::experiment::trace::Trace;
use crate::results::files::{Output, Staged};
use crate::results::ResultsFile;
use crate::study::plan::{execute, Plan, Progress};

/// A bench: one configuration (one cell) over its seeds.
#[derive(Debug)]
pub struct Bench {
    /// The configuration, checked ([`crate::experiment::settings::Settings::config`]).
    pub config: Config,
    /// Initial weights for every run, instead of weights drawn from each seed.
    pub init: Option<Weights>,
    /// Worker threads; 0 is one per core. Results do not depend on it.
    pub threads: usize,
    /// The results file; `None` writes none (the file is only returned).
    pub out: Option<Output>,
    /// Where to write the per-step CSV of the first run (k, state, u, event, V, threshold,
    /// weight norms), if anywhere.
    pub trace: Option<Output>,
}

/// Runs `bench` and writes its results file (when it has one) and its trace; returns the file.
pub fn bench(bench: Bench, progress: &dyn Progress) -> Result<ResultsFile, Error> {
    let config = &bench.config;
    if let Some(trace) = &bench.trace {
        let same = |a: &std::path::Path, b: &std::path::Path| match (
            std::path::absolute(a),
            std::path::absolute(b),
        ) {
            (Ok(a), Ok(b)) => a == b,
            _ => a == b,
        };
        if bench
            .out
            .as_ref()
            .is_some_and(|out| same(trace.path(), out.path()))
        {
            return Err(Error::invalid("trace: the same file as out"));
        }
        // The plant with the configuration's parameters (checked by `Settings::config`).
        let mut plant = config.build_plant()?;
        // The first run again, observed step by step: runs are deterministic, so it is the run
        // the results file records.
        // The rows go to the trace's temporary file as they come (bounded memory), renamed
        // over the trace at the end.
        let staged = Staged::create(trace.path())?;
        let mut observer = Trace::new(
            std::io::BufWriter::with_capacity(1 << 16, staged),
            plant.state_names(),
            plant.control_dim(),
        );
        run(
            config,
            plant.as_mut(),
            config.seed,
            bench.init.as_ref(),
            &mut observer,
        )?;
        let io = |e| Error::io(trace.path(), e);
        let staged = observer
            .finish()
            .map_err(io)?
            .into_inner()
            .map_err(|e| io(e.into_error()))?;
        staged.commit()?;
    }
    let plan = Plan {
        kind: "bench",
        cells: vec![CellSpec {
            config: bench.config,
            init: bench.init,
        }],
        shard: None,
        threads: bench.threads,
        out: bench.out,
        resume: false,
        force: false,
    };
    execute(&plan, progress)
}
