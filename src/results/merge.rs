//! Combining shard files (or any results files over the same cells) into one.

use crate::error::Error;
use crate::experiment::record::Timing;
use crate::results::meta::Meta;
use crate::results::{Cell, ResultsFile};

/// Merges `files` (each with its name, for errors): cells are matched by plant and β, their
/// configurations must agree, runs are joined by seed (a seed present twice must have the same
/// run), and aggregates are recomputed. Cells keep the order in which they first appear.
/// Shard files (`--shard I/N`) must add up to the whole sweep: a run missing from the merge is
/// refused, naming its shard ("shard 2/4 is missing", or incomplete when its file is a
/// checkpoint of a run that did not finish).
pub fn merge(files: &[(String, ResultsFile)], meta: Meta) -> Result<ResultsFile, Error> {
    merge_text(files, meta).map_err(|e| Error::invalid("files", e))
}

/// [`merge`], its error in words.
fn merge_text(files: &[(String, ResultsFile)], meta: Meta) -> Result<ResultsFile, String> {
    let mut cells: Vec<Cell> = Vec::new();
    let mut origin: Vec<String> = Vec::new();
    for (name, file) in files {
        for cell in &file.cells {
            let key = cell.key();
            match cells.iter().position(|c| c.key() == key) {
                None => {
                    cells.push(cell.clone());
                    origin.push(name.clone());
                }
                Some(i) => {
                    let into = &mut cells[i];
                    if into.config != cell.config {
                        return Err(format!(
                            "{name}: cell {key} was run with another configuration than in {}",
                            origin[i]
                        ));
                    }
                    for run in &cell.runs {
                        match into.runs.iter_mut().find(|r| r.seed == run.seed) {
                            // The same run; the record with its training cycles (then its
                            // timing) is kept.
                            Some(r) if r.same_measurements(run) => {
                                let cycles = run.metrics.critic_cycles.is_some();
                                if r.metrics.critic_cycles.is_none()
                                    || (cycles && r.timing.is_none())
                                {
                                    *r = run.clone();
                                }
                            }
                            Some(_) => {
                                return Err(format!(
                                    "{name}: cell {key} seed {} differs from {}",
                                    run.seed, origin[i]
                                ))
                            }
                            None => into.runs.push(run.clone()),
                        }
                    }
                    into.timing = into.timing.plus(&cell.timing);
                }
            }
        }
    }
    check_shards(files, &cells)?;
    let cells: Vec<Cell> = cells
        .into_iter()
        .map(|mut c| {
            c.runs.sort_by_key(|r| r.seed);
            let timing = Timing::new(c.timing.seconds, c.timing.cpu_seconds, c.timing.steps);
            Cell::new(c.plant, c.config, c.runs, timing)
        })
        .collect();
    let kind = if cells.len() == 1 { "bench" } else { "sweep" };
    let mut file = ResultsFile::new(kind, meta, None, cells);
    file.complete = file.cells.iter().all(Cell::is_complete);
    Ok(file)
}

/// When `files` are shards, that the merged `cells` hold every job of the sweep; otherwise the
/// shard a missing job belongs to, by name. The jobs are numbered as `experiment::jobs::jobs`
/// numbers them: cell by cell (in the order of the file holding the most cells, a finished
/// shard holds them all) and seed by seed.
fn check_shards(files: &[(String, ResultsFile)], cells: &[Cell]) -> Result<(), String> {
    let Some(count) = files.iter().find_map(|(_, f)| f.shard).map(|s| s.count) else {
        return Ok(());
    };
    let order = files
        .iter()
        .max_by_key(|(_, f)| f.cells.len())
        .map(|(_, f)| f.cells.iter().map(Cell::key).collect::<Vec<_>>())
        .unwrap_or_default();
    let mut job = 0usize;
    for key in &order {
        let Some(cell) = cells.iter().find(|c| &c.key() == key) else {
            continue;
        };
        for seed_index in 0..cell.config.seeds {
            let seed = cell.config.seed + seed_index as u64;
            if !cell.runs.iter().any(|r| r.seed == seed) {
                let index = job % count + 1;
                let holder = files.iter().find(|(_, f)| {
                    f.shard
                        .is_some_and(|s| s.index == index && s.count == count)
                });
                return Err(match holder {
                    None => format!(
                        "shard {index}/{count} is missing (cell {key} lacks seed {seed}); \
                         give every shard's file"
                    ),
                    Some((name, _)) => format!(
                        "{name}: shard {index}/{count} is incomplete (cell {key} lacks seed \
                         {seed}): a checkpoint of a shard that did not finish? rerun it"
                    ),
                });
            }
            job += 1;
        }
    }
    Ok(())
}
