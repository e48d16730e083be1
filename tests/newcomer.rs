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
