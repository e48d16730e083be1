//! A sweep in pieces: killed and resumed, resumed with other arguments (refused), in shards
//! merged back into the unsharded sweep (a missing or unfinished shard refused), bad shards
//! refused.

use super::{cells, edhdp, json, s, status, sweep, tmp, QUICK};

use std::process::{Command, Stdio};

#[test]
fn a_killed_sweep_resumes_without_losing_finished_cells() {
    // Kill a sweep once its checkpoint holds a finished cell, resume it, and compare with an
    // uninterrupted sweep.
    let args = [
        "--plant",
        "cartpole,pendulum",
        "--betas",
        "0,0.001,0.01,0.1",
        "--seeds",
        "4",
        "--threads",
        "1",
    ];
    let (out, whole) = (tmp("killed.json"), tmp("whole.json"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(["sweep", "--out", out.to_str().unwrap()])
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let finished = loop {
        if let Ok(text) = std::fs::read_to_string(&out) {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
                break v["cells"].as_array().map_or(0, Vec::len);
            }
        }
        assert!(start.elapsed().as_secs() < 120, "no checkpoint");
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    let _ = child.kill();
    let status = child.wait().unwrap();
    // Killed before the end (the whole sweep takes seconds, a cell a fraction of one): the
    // checkpoint is a valid, partial results file.
    assert!(!status.success(), "the sweep finished before it was killed");
    let checkpoint = json(&out);
    assert_eq!(checkpoint["complete"], false);
    assert!((1..8).contains(&finished), "{finished} cells");
    let mut resume = vec!["sweep", "--resume", "--out", out.to_str().unwrap()];
    resume.extend_from_slice(&args);
    assert!(edhdp(&resume).status.success());
    let mut fresh = vec!["sweep", "--out", whole.to_str().unwrap()];
    fresh.extend_from_slice(&args);
    assert!(edhdp(&fresh).status.success());
    assert_eq!(cells(&out), cells(&whole));
    assert_eq!(json(&out)["complete"], true);
}

// `--resume` with other arguments refuses, saying what differs, unless --force.
#[test]
fn resume_refuses_a_file_made_with_other_arguments() {
    let out = tmp("resume-mismatch.json");
    let base = ["--plant", "linear", "--betas", "0,0.1", "--steps", "30"];
    let run = |extra: &[&str]| {
        let mut a = vec!["sweep", "--out", s(&out)];
        a.extend_from_slice(&base);
        a.extend_from_slice(extra);
        edhdp(&a)
    };
    assert!(run(&["--seeds", "2", "--force"]).status.success());
    let before = std::fs::read_to_string(&out).unwrap();
    status(
        &run(&["--seeds", "3", "--resume"]),
        2,
        "config.seeds is 2 in the file, 3 here",
    );
    status(
        &run(&["--seeds", "2", "--resume", "--shard", "1/2"]),
        2,
        "--shard",
    );
    status(
        &run(&["--seeds", "2", "--resume", "--l-c", "0.2"]),
        2,
        "config.l_c",
    );
    let bench = tmp("resume-bench.json");
    let mut a = vec!["bench", "--out", s(&bench)];
    a.extend_from_slice(QUICK);
    assert!(edhdp(&a).status.success());
    let o = edhdp(&["sweep", "--plant", "linear", "--resume", "--out", s(&bench)]);
    status(&o, 2, "bench file");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
    // The same arguments resume; --force discards what differs.
    assert!(run(&["--seeds", "2", "--resume"]).status.success());
    assert!(run(&["--seeds", "3", "--resume", "--force"])
        .status
        .success());
    assert_eq!(json(&out)["cells"][0]["runs"].as_array().unwrap().len(), 3);
}

#[test]
fn merged_shards_equal_the_unsharded_sweep() {
    let full = tmp("full.json");
    sweep(&full, &[]);
    let mut shards = Vec::new();
    for i in 1..=4 {
        let s = tmp(&format!("shard{i}.json"));
        sweep(&s, &["--shard", &format!("{i}/4")]);
        assert_eq!(json(&s)["shard"]["count"], 4);
        assert_eq!(json(&s)["complete"], false);
        shards.push(s);
    }
    let merged = tmp("merged.json");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(cells(&merged), cells(&full));
    assert_eq!(json(&merged)["complete"], true);

    // Three of the four shards: refused in one line naming the missing one, nothing written.
    let partial = tmp("merged-partial.json");
    let mut args = vec!["merge"];
    args.extend([0, 2, 3].map(|i| shards[i].to_str().unwrap()));
    args.extend(["--out", partial.to_str().unwrap()]);
    let err = status(&edhdp(&args), 2, "shard 2/4 is missing");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!partial.exists());

    // A shard's checkpoint (a killed shard: its first cell only) is refused as incomplete.
    let killed = tmp("shard2-killed.json");
    let mut checkpoint = json(&shards[1]);
    checkpoint["cells"].as_array_mut().unwrap().truncate(1);
    std::fs::write(&killed, checkpoint.to_string()).unwrap();
    let mut args = vec!["merge"];
    args.extend([s(&shards[0]), s(&killed), s(&shards[2]), s(&shards[3])]);
    args.extend(["--out", s(&partial)]);
    status(&edhdp(&args), 2, "shard 2/4 is incomplete");
    assert!(!partial.exists());
}

#[test]
fn bad_shards_are_refused() {
    for bad in ["0/4", "5/4", "a/b", "3", "1/0"] {
        let o = edhdp(&[
            "sweep",
            "--shard",
            bad,
            "--out",
            tmp("never-shard.json").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("shard"), "{bad}: {err}");
    }
}

// Checkpoints are written by time (at most one per `CHECKPOINT_INTERVAL` after the first
// finished cell), not after every cell: the time of a sweep grows with its cells, not with
// their square. 2000 one-seed cells of the linear plant take about a second; with a
// checkpoint per cell they took minutes (1000 cells: more than 60 s).
#[test]
fn a_sweep_of_many_cells_takes_linear_time() {
    let out = tmp("many-cells.json");
    let betas: Vec<String> = (0..2000)
        .map(|i| format!("{}", f64::from(i) * 1e-5))
        .collect();
    let betas = betas.join(",");
    let start = std::time::Instant::now();
    let o = edhdp(&[
        "sweep",
        "--plant",
        "linear",
        "--seeds",
        "1",
        "--steps",
        "20",
        "--betas",
        &betas,
        "--out",
        s(&out),
    ]);
    let took = start.elapsed();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(json(&out)["cells"].as_array().unwrap().len(), 2000);
    assert_eq!(json(&out)["complete"], true);
    assert!(took.as_secs() < 30, "2000 cells took {took:?}");
}
