//! `reproduce` and `plot`: the figures' JSON and SVG are written, and the same command writes
//! the same files (so the committed SVGs are the ones `reproduce` produces). The drawing as a
//! library is tested in `figures`.

use super::{edhdp, edhdp_in, edhdp_ok, s, tmp};

use std::path::Path;

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn reproduce_writes_deterministic_figures() {
    let (a, b) = (tmp("paper-a"), tmp("paper-b"));
    for dir in [&a, &b] {
        let o = edhdp_ok(
            "reproduce --plants linear --seeds 3",
            &["--out-dir", s(dir)],
        );
        // A line as each figure is written (a progress bar too, on a terminal), and one for the
        // folder's index page, last.
        let text = String::from_utf8_lossy(&o.stdout);
        let wrote: Vec<&str> = text.lines().filter(|l| l.starts_with("wrote ")).collect();
        assert_eq!(wrote.len(), 7, "{text}");
        assert!(wrote[6].ends_with("index.html"), "{text}");
        // Each part's wall time at the end, and in timing.json beside the plants' folders.
        assert!(text.contains("time: linear figures "), "{text}");
        assert!(text.contains("time: all "), "{text}");
        let t: serde_json::Value = serde_json::from_str(&read(&dir.join("timing.json"))).unwrap();
        let parts: Vec<(&str, &str)> = t["parts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p["plant"].as_str().unwrap(), p["part"].as_str().unwrap()))
            .collect();
        assert_eq!(parts, [("linear", "figures"), ("linear", "frontier")]);
        let seconds: f64 = t["parts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["seconds"].as_f64().unwrap())
            .sum();
        assert!(seconds > 0.0 && seconds <= t["total_seconds"].as_f64().unwrap());
    }
    for name in ["fig2", "fig3", "fig4", "fig4-small-noise", "frontier"] {
        let (ja, sa) = (
            a.join(format!("linear/{name}.json")),
            a.join(format!("linear/{name}.svg")),
        );
        let v: serde_json::Value = serde_json::from_str(&read(&ja)).unwrap();
        assert_eq!(v["plant"], "linear");
        let svg = read(&sa);
        let legend = if name == "frontier" {
            "periodic"
        } else {
            "β = 0"
        };
        assert!(svg.starts_with("<svg") && svg.contains(legend), "{name}");
        // Ticks near zero read 0, not a rounding residue like -2e-16.
        assert!(!svg.contains("e-16") && !svg.contains("e-17"), "{name}");
        assert_eq!(
            read(&ja),
            read(&b.join(format!("linear/{name}.json"))),
            "{name}.json"
        );
        assert_eq!(
            svg,
            read(&b.join(format!("linear/{name}.svg"))),
            "{name}.svg"
        );
    }
    let v: serde_json::Value = serde_json::from_str(&read(&a.join("linear/fig3.json"))).unwrap();
    let events: Vec<f64> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["events_median"].as_f64().unwrap())
        .collect();
    assert!(events.first().unwrap() > events.last().unwrap());
}

#[test]
fn reproduce_makes_only_the_parts_asked_for() {
    // `--parts frontier` writes the frontier and nothing else: none of the figures. On the
    // linear plant only, so it is quick.
    let dir = tmp("paper-parts");
    edhdp_ok(
        "reproduce --plants linear --parts frontier --seeds 2",
        &["--out-dir", s(&dir)],
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.join("linear"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    assert_eq!(names, ["frontier.json", "frontier.md", "frontier.svg"]);
}

#[test]
fn plot_draws_a_sweep_file() {
    let out = tmp("sweep.json");
    edhdp_ok(
        "sweep --plant linear --betas 0,0.001,0.01 --seeds 3 --steps 300",
        &["--out", s(&out)],
    );
    edhdp_ok("plot", &[s(&out)]);
    let svg = read(&tmp("sweep-linear-events.svg"));
    assert!(svg.starts_with("<svg") && svg.contains("learning events"));
    let bad = tmp("not-results.json");
    std::fs::write(&bad, "[1, 2]").unwrap();
    assert_eq!(edhdp(&["plot", s(&bad)]).status.code(), Some(2));
}

#[test]
fn plot_draws_a_single_beta_file_run_by_run() {
    let out = tmp("single.json");
    edhdp_ok(
        "bench --beta 0.01 --seeds 4 --steps 200",
        &["--out", s(&out)],
    );
    let dir = tmp("single-plots");
    edhdp_ok("plot", &[s(&out), "--out-dir", s(&dir)]);
    let svg = read(&dir.join("single-linear-events.svg"));
    assert!(
        svg.contains("learning events per run") && svg.contains("seed"),
        "{svg}"
    );
    assert!(svg.contains("succeeded (4)"));
}

#[test]
fn plot_draws_the_frontier_at_either_budget() {
    // `--budget cycles` puts training cycles per step on the frontier's x-axis, in a file of
    // its own; a schema-2 file has no cycles, which is said, not drawn as zeros.
    let out = tmp("budgets.json");
    edhdp_ok(
        "sweep --plant linear --seeds 2 --steps 200",
        &["--triggers", "paper:0,0.01 periodic:2,4", "--out", s(&out)],
    );
    let dir = tmp("budget-plots");
    for (budget, name, axis) in [
        ("updates", "frontier", "updates per step"),
        ("cycles", "frontier-cycles", "training cycles per step"),
    ] {
        edhdp_ok("plot", &[s(&out), "--budget", budget, "--out-dir", s(&dir)]);
        let svg = read(&dir.join(format!("budgets-linear-{name}.svg")));
        assert!(svg.starts_with("<svg") && svg.contains(axis), "{budget}");
        assert!(svg.contains("periodic"), "{budget}");
        // Beside it, the verdict at matched budgets: a row per periodic point.
        let md = read(&dir.join(format!("budgets-linear-{name}.md")));
        assert!(
            md.starts_with("| budget (periodic) | periodic | paper |"),
            "{md}"
        );
        assert_eq!(
            md.lines().filter(|l| l.contains("periodic:")).count(),
            2,
            "{md}"
        );
    }
    let v2 = crate::SWEEP_V2;
    let old = tmp("budget-plots-v2");
    edhdp_ok("plot", &[v2, "--out-dir", s(&old)]);
    assert!(old.join("sweep-v2-cartpole-frontier.svg").exists());
    let o = edhdp(&["plot", v2, "--budget", "cycles", "--out-dir", s(&old)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no training cycles"), "{err}");
    assert!(!old.join("sweep-v2-cartpole-frontier-cycles.svg").exists());
    let o = edhdp(&["plot", s(&out), "--budget", "steps"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn committed_plots_are_what_plot_draws() {
    // A results file under results/learners drawn by `plot` (`DIR/X.json`, its frontier's
    // verdict `X-PLANT-frontier.md` beside it) is drawn again from the checkout's root, as its
    // script does, and every committed `X-*.svg` and `X-*.md` is what `plot` writes now: the
    // verdict the docs quote is the code's.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut checked = Vec::new();
    for dir in std::fs::read_dir(root.join("results/learners")).unwrap() {
        let dir = dir.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        for json in names.iter().filter(|n| n.ends_with(".json")) {
            let stem = json.trim_end_matches(".json");
            let drawn: Vec<&String> = names
                .iter()
                .filter(|n| n.starts_with(&format!("{stem}-")))
                .filter(|n| n.ends_with(".svg") || n.ends_with(".md"))
                .collect();
            if !drawn.iter().any(|n| n.ends_with("-frontier.md")) {
                continue;
            }
            let file = dir.join(json);
            let rel = file.strip_prefix(root).unwrap();
            let folder = dir.file_name().unwrap().to_string_lossy();
            let out = tmp(&format!("committed-plot-{folder}-{stem}"));
            edhdp_in(root, &["plot", s(rel), "--out-dir", s(&out)]);
            for name in drawn {
                assert_eq!(
                    read(&dir.join(name)),
                    read(&out.join(name)),
                    "{}: rerun `edhdp plot {} --out-dir {}`",
                    name,
                    rel.display(),
                    rel.parent().unwrap().display()
                );
                checked.push(name.clone());
            }
        }
    }
    assert!(
        checked.iter().any(|n| n == "sac-cartpole-frontier.md"),
        "{checked:?}"
    );
}

#[test]
fn plot_writes_the_aggregates_across_plants() {
    // Two plants, the same configurations on both: profiles of trials and of cycles, and the
    // IQM and probability-of-improvement table, as JSON and printed.
    let out = tmp("aggregates.json");
    edhdp_ok(
        "sweep --plant linear,pendulum --seeds 2 --steps 100",
        &["--triggers", "paper:0 periodic:2", "--out", s(&out)],
    );
    let dir = tmp("aggregates-plots");
    let o = edhdp_ok("plot", &[s(&out), "--out-dir", s(&dir)]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("aggregates across linear, pendulum (2 tasks"),
        "{text}"
    );
    assert!(text.contains("P(paper:0 > periodic:2)"), "{text}");
    for (name, axis) in [
        ("trials", "trials to success"),
        ("cycles", "training cycles"),
    ] {
        let svg = read(&dir.join(format!("aggregates-profile-{name}.svg")));
        assert!(svg.starts_with("<svg") && svg.contains(axis), "{name}");
    }
    let table: serde_json::Value =
        serde_json::from_str(&read(&dir.join("aggregates-aggregates.json"))).unwrap();
    assert_eq!(table["plants"], serde_json::json!(["linear", "pendulum"]));
    assert_eq!(table["scores"][0]["score"], "success");
    assert_eq!(table["scores"][1]["improvement"][0]["x"], "paper:0");
    // Run twice, the same bytes.
    let first = read(&dir.join("aggregates-aggregates.json"));
    edhdp_ok("plot", &[s(&out), "--out-dir", s(&dir)]);
    assert_eq!(read(&dir.join("aggregates-aggregates.json")), first);
    // A schema-2 file has no cycles: its cycles profile is skipped, and said to be.
    let v2 = crate::SWEEP_V2;
    let old = tmp("aggregates-v2");
    let o = edhdp_ok("plot", &[v2, "--out-dir", s(&old)]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("no training cycles"), "{text}");
    assert!(old.join("sweep-v2-profile-trials.svg").exists());
    assert!(!old.join("sweep-v2-profile-cycles.svg").exists());
}
