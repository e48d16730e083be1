//! The same command gives the same results file, bit for bit in every deterministic field,
//! whatever `--threads`; `--init` weights reproduce the runs they were drawn for.

use super::{bench, cell, cells, json, sweep, tmp, untimed};

use std::path::Path;

/// A results file without its machine-dependent parts (`meta`, and every cell's and run's
/// `timing`).
fn deterministic(path: &Path) -> serde_json::Value {
    let mut v = json(path);
    v.as_object_mut().unwrap().remove("meta");
    for c in v["cells"].as_array_mut().unwrap() {
        c.as_object_mut().unwrap().remove("timing");
        c["runs"] = untimed(&c["runs"]);
    }
    v
}

#[test]
fn same_command_same_file_bit_for_bit() {
    let (a, b) = (tmp("det-a.json"), tmp("det-b.json"));
    let args = [
        "--beta",
        "0.001",
        "--seeds",
        "4",
        "--steps",
        "300",
        "--noise",
        "process:gauss:0.1,1@100..200",
    ];
    bench(&a, &args);
    bench(&b, &args);
    // Every field but the machine's (meta, timing) is the same, bit for bit.
    assert_eq!(deterministic(&a), deterministic(&b));
    assert_ne!(json(&a)["cells"][0]["timing"]["seconds"], 0.0);
    assert!(json(&a)["cells"][0]["runs"][0]["timing"]["wall_seconds"].as_f64() > Some(0.0));
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let (one, two) = (tmp("t1.json"), tmp("t2.json"));
    sweep(&one, &["--threads", "1"]);
    sweep(&two, &["--threads", "2"]);
    assert_eq!(cells(&one), cells(&two));
    assert_eq!(json(&one)["cells"].as_array().unwrap().len(), 6);
    assert_eq!(json(&two)["meta"]["threads"], 2);
}

#[test]
fn init_file_reproduces_the_weights_given() {
    let (a, w, b) = (tmp("init-a.json"), tmp("init-w.json"), tmp("init-b.json"));
    bench(
        &a,
        &[
            "--beta", "0.01", "--seed", "5", "--seeds", "1", "--steps", "300",
        ],
    );
    let first = cell(&a)["runs"][0].clone();
    std::fs::write(
        &w,
        serde_json::to_string(&first["initial_weights"]).unwrap(),
    )
    .unwrap();
    bench(
        &b,
        &[
            "--beta",
            "0.01",
            "--seed",
            "11",
            "--seeds",
            "2",
            "--steps",
            "300",
            "--init",
            w.to_str().unwrap(),
        ],
    );
    let v = cell(&b);
    for run in v["runs"].as_array().unwrap() {
        assert_eq!(run["initial_weights"], first["initial_weights"]);
        assert_eq!(run["metrics"], first["metrics"]);
    }
    assert_eq!(v["config"]["init_file"], w.to_str().unwrap());
}
