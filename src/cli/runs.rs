//! The program's default outputs: numbered files under `runs/`, so that a run without `--out`
//! never clashes with an earlier run's file and never touches the committed baselines.

use edhdp::error::Error;
use edhdp::results::files::{kind, Kind, Output};
use std::path::{Path, PathBuf};

/// The folder where runs write when no output is named: ignored by git, so user runs never
/// touch the committed baselines under `results/`.
pub const RUNS_DIR: &str = "runs";

/// Most numbered names [`fresh`] tries.
const MAX_NUMBERED: usize = 100_000;

/// The `i`-th numbered name for `stem.ext` in `dir`: `stem.ext`, then `stem-2.ext`, …
fn numbered(dir: &Path, stem: &str, ext: &str, i: usize) -> PathBuf {
    if i <= 1 {
        dir.join(format!("{stem}.{ext}"))
    } else {
        dir.join(format!("{stem}-{i}.{ext}"))
    }
}

/// A new output `dir/stem.ext`, or `dir/stem-2.ext`, `-3`, … the first that does not exist and
/// that no other run is writing, locked: the default output of a run.
pub fn fresh(dir: &Path, stem: &str, ext: &str) -> Result<Output, Error> {
    for i in 1..=MAX_NUMBERED {
        let path = numbered(dir, stem, ext, i);
        if kind(&path) != Kind::Absent {
            continue;
        }
        if let Some(out) = Output::claim(&path)? {
            return Ok(out);
        }
    }
    Err(Error::input(
        &numbered(dir, stem, ext, MAX_NUMBERED),
        "too many numbered outputs: remove some, or pass --out",
    ))
}

/// The newest of the numbered outputs `dir/stem.ext`, `dir/stem-2.ext`, … that exists (the
/// highest number), or `dir/stem.ext` if none does: what `--resume` continues by default.
pub fn newest(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    let mut found = numbered(dir, stem, ext, 1);
    let mut misses = 0;
    for i in 2..=MAX_NUMBERED {
        let path = numbered(dir, stem, ext, i);
        if kind(&path) == Kind::Absent {
            // Numbers are taken in order; a few gaps are removed files.
            misses += 1;
            if misses > 100 {
                break;
            }
        } else {
            misses = 0;
            found = path;
        }
    }
    found
}
