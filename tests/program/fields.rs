//! Every parameter the library's errors name (`edhdp::error::FIELDS`), given a bad value on the
//! command line: the message names the flag that sets it, from the field the error carries.

use super::{edhdp, s, tmp};

/// For each field of the library given by a flag of `bench`, the flag and a bad value: the
/// message must lead with the flag. A field of the library without a case fails the test.
const BENCH: &[(&str, &str, &str)] = &[
    ("beta", "--beta", "-1"),
    ("protocol", "--protocol", "si-wang"),
    ("learner", "--learner", "nope"),
    ("seeds", "--seeds", "0"),
    ("steps", "--steps", "0"),
    ("max_trials", "--max-trials", "0"),
    ("step_budget", "--step-budget", "0"),
    ("failure_cost", "--failure-cost", "-1"),
    ("noise", "--noise", "nowhere:gauss:0,1"),
    ("x0", "--x0", "1,2,3"),
    ("q", "--q", "1,2,3"),
    ("r", "--r", "-1"),
    ("l_c", "--l-c", "-1"),
    ("l_a", "--l-a", "-1"),
    ("rate_decrement", "--rate-decrement", "-1"),
    ("rate_every", "--rate-every", "0"),
    ("rate_floor", "--rate-floor", "-1"),
    ("alpha", "--alpha", "-1"),
    ("critic_hidden", "--critic-hidden", "0"),
    ("actor_hidden", "--actor-hidden", "0"),
    ("input_scale", "--input-scale", "1"),
    ("init_range", "--init-range", "-1"),
    ("critic_cycles", "--critic-cycles", "0"),
    ("actor_cycles", "--actor-cycles", "0"),
    ("critic_tolerance", "--critic-tolerance", "-1"),
    ("actor_tolerance", "--actor-tolerance", "-1"),
    ("critic_rescale", "--critic-rescale", "-1"),
    ("bang_bang", "--bang-bang", "-1"),
    ("dead_band", "--dead-band", "-1"),
    ("plant_parameters", "--plant-param", "nope=1"),
    ("redraw", "--redraw", "1,5"),
    ("divergence_limit", "--divergence-limit", "0"),
    ("threads", "--threads", "1000000"),
];

/// The other fields: a whole command line that gives the field a bad value, and its flag.
const CASES: &[(&str, &str, &[&str])] = &[
    ("plant", "--plant", &["sweep", "--plant", "nope"]),
    (
        "betas",
        "--betas",
        &["sweep", "--plant", "linear", "--betas", "0,0"],
    ),
    (
        "trigger",
        "--trigger",
        &["bench", "--learner", "lqr", "--trigger", "paper:0.5"],
    ),
    (
        "triggers",
        "--triggers",
        &["sweep", "--plant", "linear", "--triggers", "nope"],
    ),
    (
        "seed",
        "--seed",
        &["bench", "--seed", "18446744073709551615", "--seeds", "2"],
    ),
    (
        "init",
        "--init",
        &["bench", "--learner", "lqr", "--init", "INIT"],
    ),
    (
        "critic_bias",
        "--critic-bias",
        &["bench", "--learner", "grhdp", "--critic-bias", "true"],
    ),
    (
        "critic_first",
        "--critic-first",
        &["bench", "--learner", "grhdp", "--critic-first", "true"],
    ),
    (
        "trial_spread",
        "--trial-spread",
        &["bench", "--plant", "cartpole", "--trial-spread", "1"],
    ),
    (
        "trace",
        "--trace",
        &["bench", "--out", "OUT", "--trace", "OUT"],
    ),
    (
        "plants",
        "--plants",
        &["reproduce", "--plants", "nope", "--out-dir", "OUT"],
    ),
    (
        "parts",
        "--parts",
        &["reproduce", "--parts", "nope", "--out-dir", "OUT"],
    ),
    (
        "physics_seeds",
        "--physics-seeds",
        &["reproduce", "--physics-seeds", "0", "--out-dir", "OUT"],
    ),
    (
        "frontier_seeds",
        "--frontier-seeds",
        &["reproduce", "--frontier-seeds", "0", "--out-dir", "OUT"],
    ),
    (
        "si_wang_seeds",
        "--si-wang-seeds",
        &["reproduce", "--si-wang-seeds", "0", "--out-dir", "OUT"],
    ),
    (
        "si_wang_steps",
        "--si-wang-steps",
        &["reproduce", "--si-wang-steps", "0", "--out-dir", "OUT"],
    ),
    (
        "shard",
        "--shard",
        &["sweep", "--plant", "linear", "--shard", "3/2"],
    ),
    (
        "time_threshold",
        "--time-threshold",
        &[
            "report",
            "results/sweep.json",
            "--time-threshold",
            "-1",
            "--out",
            "OUT",
        ],
    ),
    (
        "base",
        "--base",
        &[
            "report",
            "results/sweep.json",
            "--base",
            "results/sweep.json",
            "--base",
            "results/sweep.json",
            "--out",
            "OUT",
        ],
    ),
];

/// Fields no command line can give a bad value: `resume` needs `out`, and `sweep --resume`
/// always has one (the newest runs/sweep*.json without `--out`).
const UNREACHABLE: &[&str] = &["resume"];

/// A weights file for the linear plant (as `--init` reads it).
fn weights() -> std::path::PathBuf {
    let path = tmp("fields-init.json");
    let w = serde_json::json!({
        "critic_input": vec![vec![0.1; 3]; 6],
        "critic_output": vec![0.1; 6],
        "actor_input": vec![vec![0.1, -0.2]; 6],
        "actor_output": vec![vec![0.1]; 6],
    });
    std::fs::write(&path, w.to_string()).unwrap();
    path
}

#[test]
fn every_parameter_error_names_its_flag() {
    let init = weights();
    for field in edhdp::error::FIELDS {
        if UNREACHABLE.contains(field) {
            continue;
        }
        let bench = BENCH
            .iter()
            .find(|(f, _, _)| f == field)
            .map(|&(_, flag, value)| (flag, vec!["bench", flag, value]));
        let other = CASES
            .iter()
            .find(|(f, _, _)| f == field)
            .map(|&(_, flag, args)| (flag, args.to_vec()));
        let Some((flag, args)) = bench.or(other) else {
            panic!("no case gives the field {field} a bad value on the command line");
        };
        let out = tmp(&format!("fields-{field}.out"));
        let args: Vec<&str> = args
            .iter()
            .map(|a| match *a {
                "INIT" => s(&init),
                "OUT" => s(&out),
                a => a,
            })
            .collect();
        let o = edhdp(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{field}: {args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        // The library's refusal is one line led by the flag; the parser's own (a shard) names
        // the flag in its first line.
        let first = err.lines().next().unwrap_or("");
        if *field == "shard" {
            assert!(
                first.contains(flag),
                "{field}: {err:?} does not name {flag}"
            );
        } else {
            assert_eq!(err.trim_end().lines().count(), 1, "{field}: {err:?}");
            assert!(
                first.starts_with(&format!("error: {flag}: ")),
                "{field}: {err:?} is not led by {flag}"
            );
        }
    }
    let cases = BENCH.iter().map(|c| c.0).chain(CASES.iter().map(|c| c.0));
    for field in cases {
        assert!(
            edhdp::error::FIELDS.contains(&field),
            "{field} is not a field of the library"
        );
    }
}

/// Every field the library's code names where it builds a bad-parameter error (the first
/// argument of `Error::invalid`, `Error::bad` or a check's `invalid` helper, when a literal) is one of its `FIELDS` (which the
/// test above provokes) or of its `DERIVED` values: a new field cannot skip the flag test.
#[test]
fn the_library_names_only_its_own_fields() {
    let files = crate::source_files(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    let known = |f: &str| edhdp::error::FIELDS.contains(&f) || edhdp::error::DERIVED.contains(&f);
    let mut named = 0;
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        for head in ["Error::bad(", "invalid("] {
            for (at, _) in text.match_indices(head) {
                let rest = text[at + head.len()..].trim_start();
                let Some(rest) = rest.strip_prefix('"') else {
                    continue;
                };
                let Some(end) = rest.find('"') else { continue };
                let field = &rest[..end];
                // A field is one lower-case word (another function's text argument is not).
                if field
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
                {
                    named += 1;
                    assert!(
                        known(field),
                        "{}: names the unknown field {field:?}",
                        file.display()
                    );
                }
            }
        }
    }
    assert!(
        named > 50,
        "found only {named} fields named: the scan is broken"
    );
}
