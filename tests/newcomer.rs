//! The newcomer's path (issue #15): runs without `--out` land in the git-ignored `runs/`
//! under names that never clash, so every documented command works the first time and again.

mod common;
use common::{json, tmp};

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the program in the folder `dir`.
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

fn wrote(o: &Output) -> PathBuf {
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let line = text
        .lines()
        .rfind(|l| l.starts_with("wrote "))
        .expect("a wrote line");
    PathBuf::from(&line["wrote ".len()..])
}

#[test]
fn default_outputs_go_to_runs_and_never_clash() {
    let dir = tmp("newcomer");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bench = ["bench", "--beta", "0.01", "--seeds", "2", "--steps", "30"];
    let a = wrote(&edhdp_in(&dir, &bench));
    let b = wrote(&edhdp_in(&dir, &bench));
    assert_eq!(a, Path::new("runs/bench-linear-beta0.01.json"));
    assert_eq!(b, Path::new("runs/bench-linear-beta0.01-2.json"));
    // Two at once: both succeed, with two names.
    let spawn = || {
        Command::new(env!("CARGO_BIN_EXE_edhdp"))
            .args(bench)
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let (x, y) = std::thread::scope(|s| {
        let x = s.spawn(spawn);
        let y = s.spawn(spawn);
        (x.join().unwrap(), y.join().unwrap())
    });
    assert!(x.status.success() && y.status.success());
    assert_ne!(wrote(&x), wrote(&y));
    // A sweep, again, and --resume without --out continues the newest.
    let sweep = [
        "sweep", "--plant", "linear", "--betas", "0,0.1", "--seeds", "2", "--steps", "30",
    ];
    assert_eq!(wrote(&edhdp_in(&dir, &sweep)), Path::new("runs/sweep.json"));
    assert_eq!(
        wrote(&edhdp_in(&dir, &sweep)),
        Path::new("runs/sweep-2.json")
    );
    let mut resume = sweep.to_vec();
    resume.push("--resume");
    assert_eq!(
        wrote(&edhdp_in(&dir, &resume)),
        Path::new("runs/sweep-2.json")
    );
    assert_eq!(json(&dir.join("runs/sweep-2.json"))["complete"], true);
    assert!(!dir.join("results").exists());
}

#[test]
fn the_bench_table_stays_narrow_when_runs_diverge() {
    let out = tmp("narrow.json");
    let o = edhdp_in(
        Path::new("."),
        &[
            "bench",
            "--seeds",
            "3",
            "--steps",
            "3000",
            "--l-c",
            "40",
            "--l-a",
            "40",
            "--out",
            out.to_str().unwrap(),
            "--force",
        ],
    );
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let header = text.lines().nth(1).unwrap();
    assert!(
        header.starts_with("seed") && header.ends_with("diverged"),
        "{header}"
    );
    for row in text.lines().skip(2).take(3) {
        assert!(row.ends_with(" yes") && row.len() <= header.len(), "{row}");
    }
    let notes: Vec<&str> = text
        .lines()
        .filter(|l| l.contains(" diverged at step "))
        .collect();
    assert_eq!(notes.len(), 3, "{text}");
    assert!(
        notes[0].starts_with("seed 0 diverged at step "),
        "{}",
        notes[0]
    );
}

#[test]
fn export_has_one_spelling_of_each_metric_and_a_simpler_option() {
    let run = |args: &[&str]| {
        let o = edhdp_in(Path::new("."), args);
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let new = run(&["export", "results/sweep.json", "--format", "bencher"]);
    let old = run(&["export", "results/sweep.json", "--export", "bencher"]);
    assert_eq!(new, old);
    assert!(new["cartpole/paper:0"]["failure_rate"]["value"].is_number());
    let github = run(&["export", "results/sweep.json", "--format", "github"]);
    assert!(github
        .as_array()
        .unwrap()
        .iter()
        .any(|e| e["name"] == "cartpole/paper:0 failure_rate"));
    // Every name is spelled the same way in both formats.
    for e in github.as_array().unwrap() {
        let name = e["name"].as_str().unwrap();
        let (bench, measure) = name.split_once(' ').unwrap();
        assert!(new[bench][measure].is_object(), "{name}");
    }
}
