//! The `edhdp` binary run end to end, one module per subject, and the helpers they share.

mod arguments;
mod compare;
mod determinism;
mod export;
mod fields;
mod figures;
mod learners;
mod outputs;
mod report;
mod results_files;
mod resume;
mod simulate;
mod terminal;
mod traces;
mod triggers;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// Runs the program with `args`, without a backtrace on stderr.
fn edhdp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the binary runs")
}

/// Runs the program with the whitespace-separated words of `line`, then `tail` (the paths):
/// `edhdp_line("bench --seeds 3", &["--out", s(&out)])`.
fn edhdp_line(line: &str, tail: &[&str]) -> Output {
    let mut args: Vec<&str> = line.split_whitespace().collect();
    args.extend_from_slice(tail);
    edhdp(&args)
}

/// [`edhdp_line`], and asserts that it succeeds.
fn edhdp_ok(line: &str, tail: &[&str]) -> Output {
    let o = edhdp_line(line, tail);
    assert!(
        o.status.success(),
        "{line} {tail:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs the program with `args`, `stdin` and `stdout` given; stderr is captured.
fn edhdp_with(args: &[&str], stdin: Stdio, stdout: Stdio) -> Output {
    Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .stdin(stdin)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .expect("the binary runs")
}

/// Runs the program in the folder `dir`, and asserts that it succeeds.
fn edhdp_in(dir: &Path, args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// A path in this test process's own temporary folder. Every module of the test binary shares
/// the folder, so the names are distinct across modules.
fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("edhdp-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A path as an argument.
fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A JSON file, parsed.
fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The first (a bench's only) cell of a results file.
fn cell(path: &Path) -> serde_json::Value {
    json(path)["cells"][0].clone()
}

/// The cells without their timings (the cells' and the runs'): every deterministic field of a
/// results file.
fn cells(path: &Path) -> serde_json::Value {
    let mut v = json(path)["cells"].clone();
    for c in v.as_array_mut().unwrap() {
        c.as_object_mut().unwrap().remove("timing");
        c["runs"] = untimed(&c["runs"]);
    }
    v
}

/// A cell's `runs` without their timings, which are the machine's.
fn untimed(runs: &serde_json::Value) -> serde_json::Value {
    let mut runs = runs.clone();
    for r in runs.as_array_mut().unwrap() {
        r.as_object_mut().unwrap().remove("timing");
    }
    runs
}

/// Asserts an exit status, and that stderr names `needle` without a panic; returns stderr.
fn status(o: &std::process::Output, code: i32, needle: &str) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert!(err.contains(needle), "{err:?} does not mention {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// Asserts that `args` fail with exit 2 and one line (a few for clap's parsing errors) that
/// names `needle`, without a panic.
fn fails(args: &[&str], needle: &str) {
    let o = edhdp(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    // One line; clap's parsing errors keep their usage line and tip (at most a few lines).
    let lines = err.trim_end().lines().count();
    let clap = err.contains("\nUsage: ") || err.contains("For more information");
    assert!(
        lines == 1 || (clap && lines <= 6),
        "{args:?}: not one line: {err}"
    );
    assert!(
        err.contains(needle),
        "{args:?}: {err:?} does not mention {needle:?}"
    );
    assert!(!err.contains("panicked"));
}

/// One seed of 20 steps: a quick run.
const QUICK: &[&str] = &["--seeds", "1", "--steps", "20"];

/// Runs `bench` on the linear plant into `out`, and asserts that it succeeds.
fn bench(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["bench", "--plant", "linear", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The small sweep of `sweep`: 2 plants × 3 β, 6 cells.
const SMALL: &[&str] = &[
    "--plant",
    "linear,pendulum",
    "--betas",
    "0,0.001,0.01",
    "--seeds",
    "5",
    "--steps",
    "600",
];

/// Runs the `SMALL` sweep into `out`, and asserts that it succeeds.
fn sweep(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", "--out", out.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    args.extend_from_slice(extra);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}
