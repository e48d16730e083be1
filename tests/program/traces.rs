//! `--trace`: a CSV row per step, non-finite numbers spelt one way.

use super::{bench, cell, edhdp, json, s, tmp};

#[test]
fn trace_has_a_row_per_step() {
    let (out, trace) = (tmp("trace.json"), tmp("trace.csv"));
    bench(
        &out,
        &[
            "--beta",
            "0.001",
            "--seeds",
            "1",
            "--steps",
            "50",
            "--trace",
            trace.to_str().unwrap(),
        ],
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "k,x1,x2,u,event,V,threshold,critic_norm,actor_norm"
    );
    assert_eq!(lines.len(), 51);
    assert!(lines[1].starts_with("0,-1,1,"));
    let events = lines[1..]
        .iter()
        .filter(|l| l.split(',').nth(4) == Some("1"))
        .count() as u64;
    assert_eq!(cell(&out)["runs"][0]["metrics"]["events"], events);
}

// A trace writes a non-finite number one way: `NaN`, `inf` or `-inf`.
#[test]
fn traces_spell_non_finite_numbers_one_way() {
    let (out, trace) = (tmp("nf.json"), tmp("nf.csv"));
    // Zero actor weights: ‖ω_a‖ L_a = 0, so the threshold of eq. 25 is infinite.
    let w = tmp("zero-actor.json");
    let zero = serde_json::json!({
        "critic_input": vec![vec![0.1, 0.2, 0.3]; 6],
        "critic_output": vec![0.1; 6],
        "actor_input": vec![vec![0.1, -0.2]; 6],
        "actor_output": vec![vec![0.0]; 6],
    });
    std::fs::write(&w, zero.to_string()).unwrap();
    let o = edhdp(&[
        "bench",
        "--beta",
        "0.1",
        "--seeds",
        "1",
        "--steps",
        "5",
        "--init",
        s(&w),
        "--out",
        s(&out),
        "--trace",
        s(&trace),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(text.lines().nth(2).unwrap().contains(",inf,"), "{text}");
    let mut seen = 0;
    for line in text.lines().skip(1) {
        for field in line.split(',') {
            let v: f64 = field.parse().unwrap_or_else(|_| panic!("{field:?}"));
            if !v.is_finite() {
                assert!(["NaN", "inf", "-inf"].contains(&field), "{field}");
                seen += 1;
            }
        }
    }
    assert!(seen > 0);
}

// A trace is streamed to its file as the run goes, in bounded memory, with the same bytes as
// the traces made when it was held in memory (tests/data/trace-*.csv, made by that code).
#[test]
fn traces_stream_in_bounded_memory_with_the_same_bytes() {
    for (name, args) in [
        (
            "cartpole",
            &[
                "--plant", "cartpole", "--beta", "0.01", "--seeds", "1", "--steps", "120",
            ][..],
        ),
        (
            "linear",
            &[
                "--plant", "linear", "--beta", "0.001", "--seeds", "1", "--seed", "3", "--steps",
                "80",
            ][..],
        ),
    ] {
        let (out, trace) = (
            tmp(&format!("same-{name}.json")),
            tmp(&format!("same-{name}.csv")),
        );
        let mut all = vec!["bench"];
        all.extend(args);
        all.extend(["--trace", s(&trace), "--out", s(&out)]);
        let o = edhdp(&all);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let expected = std::fs::read(format!(
            "{}/tests/data/trace-{name}.csv",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        assert!(
            std::fs::read(&trace).unwrap() == expected,
            "{name}: the trace changed"
        );
    }
    // Ten million steps' room was reserved up front (880 MB): under a 400 MB address space
    // limit the run aborted before its first step.
    let (out, trace) = (tmp("long-trace.json"), tmp("long-trace.csv"));
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 400000 && exec '{}' bench --plant cartpole --seeds 1 --steps 10000000 \
             --max-trials 1 --trace '{}' --out '{}'",
            env!("CARGO_BIN_EXE_edhdp"),
            s(&trace),
            s(&out)
        ))
        .env_remove("RUST_BACKTRACE")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = std::fs::read_to_string(&trace).unwrap().lines().count() - 1;
    assert_eq!(
        json(&out)["cells"][0]["runs"][0]["metrics"]["steps"],
        rows as u64
    );
}
