//! The integration tests: one binary, one module per subject (ripgrep's layout; Cargo.toml
//! sets `autotests = false` and declares this file). One binary links once, and its tests run
//! in parallel with each other, not binary after binary.
//!
//! - `architecture`: the layers of docs/ARCHITECTURE.md against the imports of `src/`;
//! - `algorithm`: the agent against its equations (conformance traces, finite-difference
//!   gradients, the trigger rules), and the LQR yardstick against the Riccati equation;
//! - `experiment`: closed-loop runs, and a step loop that does not allocate;
//! - `figures` and `results`: the figures' drawing and the results reader, as a library;
//! - `properties`: property tests over the library (proptest; the cases it found are kept in
//!   `tests/properties.proptest-regressions`: with no `lib.rs` or `main.rs` above `tests/`,
//!   proptest looks for them beside the module's file, so the two move together);
//! - `program`: the `edhdp` binary run end to end, by subject (arguments, outputs, resume,
//!   compare, ...).
//!
//! What modules of different subjects share stands here: the sweep files of schemas 2 and 3
//! and the walk over a folder's source files.

mod algorithm;
mod architecture;
mod experiment;
mod figures;
mod program;
mod properties;
mod results;

use std::path::{Path, PathBuf};

/// The sweep file of `tests/data/` that schema 2 wrote (`sweep --plant cartpole --triggers
/// "paper:0 periodic:2" --seeds 4 --steps 300`), which the reader, compare and plot still take.
const SWEEP_V2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/sweep-v2.json");

/// The same sweep as [`SWEEP_V2`], as schema 3 wrote it (no runs' timing, no
/// `steps_to_success`).
const SWEEP_V3: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/sweep-v3.json");

/// The `.rs` files under `dir`, at any depth.
fn source_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(source_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out
}
