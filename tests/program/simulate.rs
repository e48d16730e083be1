//! `simulate`: the states for given inputs, streamed line by line; a bad line, however late,
//! named.

use super::{edhdp, edhdp_line, edhdp_ok, fails, s, status, tmp};

use std::io::{Read, Write};
use std::process::{Command, Stdio};
use std::time::Duration;

#[test]
fn simulate_prints_the_states() {
    let inputs = tmp("inputs.csv");
    std::fs::write(&inputs, "1.0\n# a comment\n\n-2\n0.5\n").unwrap();
    let o = edhdp_ok(
        "simulate --plant pendulum --x0 0.1,0 --inputs",
        &[inputs.to_str().unwrap()],
    );
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // k, the state, the applied (saturated) control, whether the state is a failure; the
    // last row, after the last input, has no control.
    assert_eq!(lines[0], "k,theta,theta_dot,u,failed");
    assert!(lines[1].starts_with("0,0.1,0,0.9"), "{}", lines[1]);
    assert!(lines[1].ends_with(",0"));
    assert!(
        lines[4].starts_with("3,") && lines[4].ends_with(",,0"),
        "{}",
        lines[4]
    );
    assert_eq!(lines.len(), 5);
    // --stop-at-failure ends at the first failed state (|θ| > 90°).
    let push = tmp("push.csv");
    std::fs::write(&push, "3\n".repeat(500)).unwrap();
    let o = edhdp_line(
        "simulate --plant pendulum --x0 0.1,0 --inputs",
        &[push.to_str().unwrap(), "--stop-at-failure"],
    );
    let text = String::from_utf8(o.stdout).unwrap();
    let last = text.lines().last().unwrap();
    assert!(last.ends_with(",,1"), "{last}");
    assert!(text.lines().count() < 500);
    assert_eq!(text.lines().filter(|l| l.ends_with(",1")).count(), 1);
    let bad = tmp("bad-inputs.csv");
    std::fs::write(&bad, "1.0\nabc\n").unwrap();
    fails(
        &[
            "simulate",
            "--plant",
            "pendulum",
            "--inputs",
            bad.to_str().unwrap(),
        ],
        "line 2",
    );
    fails(
        &[
            "simulate",
            "--plant",
            "pendulum",
            "--x0",
            "1,2,3",
            "--inputs",
            inputs.to_str().unwrap(),
        ],
        "--x0",
    );
}

// `simulate` streams: rows come out while the input is still being read, and a bad late
// line is still a clear error.
#[test]
fn simulate_streams_its_input_line_by_line() {
    let mut child = simulate_on_a_pipe("pendulum");
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = child.stdout.take().unwrap();
    // Enough rows to fill the output buffer, with stdin left open.
    stdin.write_all("0.1\n".repeat(5000).as_bytes()).unwrap();
    stdin.flush().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        // The header and the first row may come in separate reads (rows are flushed one by
        // one on a pipe): read until both are in.
        let (mut got, mut buf) = (Vec::new(), [0u8; 4096]);
        while got.iter().filter(|b| **b == b'\n').count() < 2 {
            match stdout.read(&mut buf) {
                Ok(0) | Err(_) => break,
                Ok(n) => got.extend_from_slice(&buf[..n]),
            }
        }
        let _ = tx.send(String::from_utf8_lossy(&got).to_string());
    });
    let first = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("no output before the input ended");
    assert!(
        first.starts_with("k,theta,theta_dot,u,failed\n0,"),
        "{first}"
    );
    drop(stdin);
    child.wait().unwrap();

    let bad = tmp("late-bad.csv");
    let mut text = "0.5\n".repeat(20_000);
    text.push_str("oops\n");
    std::fs::write(&bad, text).unwrap();
    let o = edhdp(&["simulate", "--plant", "pendulum", "--inputs", s(&bad)]);
    let err = status(&o, 2, "line 20001");
    assert!(err.contains("late-bad.csv"), "{err}");
}

// On a pipe, each row arrives as soon as its input line was read: a caller can send the next
// control after it has seen the state (a closed loop through a pipe).
#[test]
fn simulate_answers_each_line_on_a_pipe() {
    use std::io::{BufRead, BufReader};
    let mut child = simulate_on_a_pipe("linear");
    let mut stdin = child.stdin.take().unwrap();
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            if tx.send(line.unwrap()).is_err() {
                break;
            }
        }
    });
    let next = |what: &str| {
        rx.recv_timeout(Duration::from_secs(3))
            .unwrap_or_else(|_| panic!("no {what} within 3 s"))
    };
    assert!(next("header").starts_with("k,"));
    for k in 0..3 {
        writeln!(stdin, "0.5").unwrap();
        stdin.flush().unwrap();
        let row = next("row");
        assert!(row.starts_with(&format!("{k},")), "{row}");
    }
    drop(stdin);
    assert!(next("last row").starts_with("3,"));
    assert!(child.wait().unwrap().success());
}

/// `simulate --plant PLANT --inputs -` with its standard input and output piped.
fn simulate_on_a_pipe(plant: &str) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(["simulate", "--plant", plant, "--inputs", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}
