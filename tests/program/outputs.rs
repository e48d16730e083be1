//! Where and how outputs are written: devices in place, links kept, one writer per output
//! (locks), outputs checked before the work, names of 255 bytes, a killed writer's temporary
//! files removed, default outputs under `runs/` that never clash, write errors on stdout.

use super::{edhdp, edhdp_in, edhdp_line, edhdp_ok, edhdp_with, json, s, status, tmp, QUICK};

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A fresh folder of this test process.
fn folder(name: &str) -> PathBuf {
    let d = tmp(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file of `dir` whose name ends with `suffix`.
fn files_ending(dir: &Path, suffix: &str) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(suffix))
        .collect()
}

/// Arguments that would run for hours: an output must be checked before them.
const FOREVER: &[&str] = &["--seeds", "100000", "--steps", "100000000"];

// An output that is a device is written in place, never replaced by a regular file; a
// symbolic link stays a link.
#[test]
fn device_outputs_are_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let null = Path::new("/dev/null");
    assert!(null.metadata().unwrap().file_type().is_char_device());
    for force in [false, true] {
        let mut args = vec!["bench", "--out", "/dev/null"];
        args.extend_from_slice(QUICK);
        if force {
            args.push("--force");
        }
        let o = edhdp(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let t = null.metadata().unwrap().file_type();
        assert!(t.is_char_device(), "/dev/null was replaced");
    }
    edhdp_ok(
        "export results/sweep.json --format github --out /dev/null",
        &[],
    );
    assert!(null.metadata().unwrap().file_type().is_char_device());
    // A sweep to a device writes one file there, not a checkpoint per cell.
    let o = edhdp_ok(
        "sweep --plant linear --betas 0,0.1 --seeds 1 --steps 10 --out /dev/stdout",
        &[],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(text.matches("\"schema_version\"").count(), 1, "{text}");

    let dir = folder("links");
    let (real, link) = (dir.join("real.json"), dir.join("link.json"));
    let mut args = vec!["bench", "--out", s(&real)];
    args.extend_from_slice(QUICK);
    assert!(edhdp(&args).status.success());
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let mut args = vec!["bench", "--force", "--seed", "7", "--out", s(&link)];
    args.extend_from_slice(QUICK);
    assert!(edhdp(&args).status.success());
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert_eq!(json(&real)["cells"][0]["config"]["seed"], 7);
    // A folder is not an output.
    let o = edhdp(&["bench", "--force", "--out", s(&dir)]);
    status(&o, 2, "is a folder");
    // Two outputs of one run may not be one file, however it is spelled.
    let dotted = dir.join(".").join("real.json");
    let o = edhdp(&["bench", "--force", "--out", s(&real), "--trace", s(&dotted)]);
    status(&o, 2, "--trace: the same file as the results file");
}

// Two writers of one output: the second fails at once, exit 2, naming the lock; the lock
// file goes away at the end, and a killed writer's lock does not block the next run.
#[test]
fn a_second_writer_fails_at_once_naming_the_lock() {
    let dir = folder("lock");
    let out = dir.join("sweep.json");
    let mut first = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args([
            "sweep",
            "--plant",
            "pendulum",
            "--threads",
            "1",
            "--out",
            s(&out),
        ])
        .args(FOREVER)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while files_ending(&dir, ".lock").is_empty() {
        assert!(start.elapsed() < Duration::from_secs(60), "no lock file");
        std::thread::sleep(Duration::from_millis(10));
    }
    let t = Instant::now();
    let mut args = vec!["sweep", "--plant", "pendulum", "--force", "--out", s(&out)];
    args.extend_from_slice(QUICK);
    let o = edhdp(&args);
    let err = status(&o, 2, ".lock");
    assert!(err.contains("another edhdp run"), "{err}");
    assert!(
        t.elapsed() < Duration::from_secs(10),
        "did not fail at once"
    );
    let o = edhdp(&["merge", "results/sweep.json", "--out", s(&out), "--force"]);
    status(&o, 2, ".lock");
    first.kill().unwrap();
    first.wait().unwrap();
    // kill -9 leaves the lock file, which the next writer takes over.
    assert_eq!(files_ending(&dir, ".lock").len(), 1);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(files_ending(&dir, ".lock").is_empty());
}

// An output that cannot be written is found before the work, however long the work.
#[test]
fn unwritable_outputs_are_found_before_the_work() {
    let dir = folder("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("out.json");
    let start = Instant::now();
    for args in [
        vec!["bench", "--out", s(&under)],
        vec!["sweep", "--plant", "linear", "--out", s(&under)],
        vec![
            "bench",
            "--out",
            s(&dir.join("ok.json")),
            "--trace",
            s(&under),
        ],
        vec!["reproduce", "--out-dir", s(&under)],
        vec!["plot", "results/sweep.json", "--out-dir", s(&under)],
    ] {
        let mut a = args.clone();
        if args[0] != "reproduce" && args[0] != "plot" {
            a.extend_from_slice(FOREVER);
        }
        let err = status(&edhdp(&a), 1, "a-file is a file, not a folder");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    assert!(start.elapsed() < Duration::from_secs(30));
    assert!(!dir.join("ok.json").exists());
    // A folder without write permission (not for root, who may write anywhere).
    let locked = dir.join("read-only");
    std::fs::create_dir(&locked).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(locked.join("probe"), "x").is_err() {
        let mut a = vec!["bench", "--out"];
        let out = locked.join("out.json");
        a.push(s(&out));
        a.extend_from_slice(FOREVER);
        status(&edhdp(&a), 1, "out.json");
    }
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
}

// A legal file name of 255 bytes is a legal output (temporary and lock names stay short).
#[test]
fn the_longest_file_names_are_usable_outputs() {
    let dir = folder("long");
    let out = dir.join(format!("{}.json", "n".repeat(250)));
    let mut args = vec!["bench", "--out", s(&out)];
    args.extend_from_slice(QUICK);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(json(&out)["kind"], "bench");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

// The temporary files of a killed writer are removed by the next writer of the same
// output (`--resume` among them); other files stay.
#[test]
fn stale_temporary_files_are_removed() {
    let dir = folder("stale");
    let out = dir.join("sweep.json");
    let args = [
        "--plant", "linear", "--betas", "0", "--seeds", "2", "--steps", "20",
    ];
    let mut a = vec!["sweep", "--out", s(&out)];
    a.extend_from_slice(&args);
    assert!(edhdp(&a).status.success());
    let stale = edhdp::results::files::temp_path(&out, 999_999, 3).unwrap();
    std::fs::write(&stale, "{ half a file").unwrap();
    // As earlier versions named them.
    let legacy = dir.join(".sweep.json.4242.tmp");
    std::fs::write(&legacy, "{ half").unwrap();
    let other = dir.join(".other.json.0123.1-0.tmp");
    std::fs::write(&other, "not ours").unwrap();
    a.push("--resume");
    assert!(edhdp(&a).status.success());
    assert!(!stale.exists(), "the stale temporary is still there");
    assert!(
        !legacy.exists(),
        "the stale temporary of an earlier version is still there"
    );
    assert!(other.exists());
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

// A write error on stdout is exit 1 with a message (a closed pipe is not an error).
#[test]
fn write_errors_on_stdout_exit_1() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let inputs = tmp("full-inputs.csv");
    std::fs::write(&inputs, "1\n2\n").unwrap();
    let out = tmp("full-bench.json");
    for args in [
        vec!["plants"],
        vec!["--help"],
        vec!["simulate", "--plant", "pendulum", "--inputs", s(&inputs)],
        vec!["export", "results/sweep.json", "--format", "github"],
        vec!["compare", "results/sweep.json", "results/sweep.json"],
        vec![
            "bench",
            "--force",
            "--seeds",
            "1",
            "--steps",
            "20",
            "--out",
            s(&out),
        ],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = edhdp_with(&args, Stdio::null(), Stdio::from(full));
        let err = status(&o, 1, "standard output");
        assert!(err.contains("No space"), "{args:?}: {err}");
    }
}

#[test]
fn help_into_a_closed_pipe_is_not_an_error() {
    // `edhdp bench --help | head -3`: the reader closes the pipe early; the program must not
    // report that as a write error (a full device still is one: write_errors_on_stdout_exit_1).
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(["bench", "--help"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

// A FIFO as an output is written to its reader: the check before the work keeps its handle
// open (closing it ended the reader, and the real write then waited forever for another).
#[test]
fn a_fifo_output_reaches_its_reader() {
    let dir = folder("fifo");
    for (i, args) in [
        &[
            "bench", "--plant", "linear", "--seeds", "1", "--steps", "20",
        ][..],
        &[
            "sweep", "--plant", "linear", "--betas", "0,0.01", "--seeds", "1", "--steps", "20",
        ][..],
    ]
    .into_iter()
    .enumerate()
    {
        let fifo = dir.join(format!("out-{i}.json"));
        let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
        };
        let mut child = Command::new(env!("CARGO_BIN_EXE_edhdp"))
            .args(args)
            .args(["--out", s(&fifo)])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed() > Duration::from_secs(20) {
                child.kill().unwrap();
                let _ = child.wait();
                // Unblock the reader, if it still waits, before failing.
                let _ = std::fs::OpenOptions::new().write(true).open(&fifo);
                panic!("{args:?}: writing the FIFO hangs");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = reader.join().unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["kind"], args[0]);
        assert!(!fifo.is_file(), "the FIFO was replaced by a file");
    }
}

// A symbolic link as an output, also a dangling one, stays a link: the file it names is
// written, and its lock is that file's, so writers through the link and to the file are
// one writer.
#[test]
fn a_dangling_link_output_writes_the_file_it_names() {
    use edhdp::results::files::lock_path;
    let dir = folder("dangling");
    let (link, real) = (dir.join("link.json"), dir.join("real.json"));
    std::os::unix::fs::symlink("real.json", &link).unwrap();
    assert_eq!(lock_path(&link).unwrap(), lock_path(&real).unwrap());
    let mut args = vec!["bench", "--plant", "linear", "--out", s(&link)];
    args.extend_from_slice(QUICK);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(json(&real)["kind"], "bench");
    // A link to a link to a file in a folder that does not exist yet.
    let (second, far) = (dir.join("second.json"), dir.join("sub/far.json"));
    std::os::unix::fs::symlink("sub/far.json", &second).unwrap();
    let outer = dir.join("outer.json");
    std::os::unix::fs::symlink(&second, &outer).unwrap();
    let mut args = vec!["bench", "--plant", "linear", "--out", s(&outer)];
    args.extend_from_slice(QUICK);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::symlink_metadata(&outer)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::symlink_metadata(&second)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(json(&far)["kind"], "bench");
}

// A write past the file-size limit (`ulimit -f`) is an error like any other (exit 1, one
// line naming the file), not a kill by SIGXFSZ (exit 153); nothing is left behind.
#[test]
fn a_file_size_limit_is_a_clean_error() {
    let dir = folder("ulimit-f");
    let out = dir.join("o.json");
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 20 && exec '{}' bench --plant linear --seeds 20 --out '{}'",
            env!("CARGO_BIN_EXE_edhdp"),
            s(&out)
        ))
        .env_remove("RUST_BACKTRACE")
        .output()
        .unwrap();
    let err = status(&o, 1, "o.json");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(!out.exists());
    assert!(files_ending(&dir, ".tmp").is_empty());
}

// An output whose folder is a file with a newline in its name: one line of message, the name
// escaped in every place it appears (the output and the folder the message blames).
#[test]
fn a_newline_in_an_output_folder_is_escaped_everywhere() {
    let dir = folder("newline-folder");
    let bad = dir.join("bad\ndir");
    std::fs::write(&bad, "").unwrap();
    let out = bad.join("o.json");
    let o = edhdp_line("bench --plant linear --seeds 1", &["--out", s(&out)]);
    let err = status(&o, 1, "is a file, not a folder");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert_eq!(err.matches("bad\\ndir").count(), 2, "{err}");
}
