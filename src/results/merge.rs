//! Combining shard files (or any results files over the same cells) into one.

use crate::error::Error;
use crate::experiment::record::Timing;
use crate::results::meta::Meta;
use crate::results::{Cell, ResultsFile};

/// Merges `files` (each with its name, for errors): cells are matched by plant and β, their
/// configurations must agree, runs are joined by seed (a seed present twice must have the same
/// run), and aggregates are recomputed. Cells keep the order in which they first appear.
pub fn merge(files: &[(String, ResultsFile)], meta: Meta) -> Result<ResultsFile, Error> {
    merge_text(files, meta).map_err(Error::Invalid)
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
                        match into.runs.iter().find(|r| r.seed == run.seed) {
                            Some(r) if r == run => {}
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
    let cells: Vec<Cell> = cells
        .into_iter()
        .map(|mut c| {
            c.runs.sort_by_key(|r| r.seed);
            let timing = Timing::new(c.timing.seconds, c.timing.steps);
            Cell::new(c.plant, c.config, c.runs, timing)
        })
        .collect();
    let kind = if cells.len() == 1 { "bench" } else { "sweep" };
    let mut file = ResultsFile::new(kind, meta, None, cells);
    file.complete = file.cells.iter().all(Cell::is_complete);
    Ok(file)
}
