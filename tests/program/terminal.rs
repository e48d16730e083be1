//! What `bench` prints on the terminal: a table that stays narrow, and a note when β is past
//! the plant's useful range.

use super::{edhdp_in, edhdp_line, edhdp_ok, tmp};

use std::path::Path;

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
fn bench_says_when_beta_is_past_the_plants_useful_range() {
    // The design card's `bench --plant cartpole --beta 0.5`: eq. 25's threshold is so large
    // that only trial starts are events; bench says so in one line and names the useful grid.
    let out = tmp("past-range.json");
    let o = edhdp_ok(
        "bench --plant cartpole --beta 0.5 --seeds 1 --max-trials 20",
        &["--out", out.to_str().unwrap()],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    let notes: Vec<&str> = text.lines().filter(|l| l.starts_with("note: ")).collect();
    assert_eq!(notes.len(), 1, "{text}");
    assert!(notes[0].contains("past the useful range") && notes[0].contains("0.01, 0.03"));
    // It names the rule that saves updates on this plant.
    assert!(notes[0].contains("value:0.5"), "{}", notes[0]);
    // Within the useful range there is no note.
    let o = edhdp_line(
        "bench --plant linear --beta 0.01 --seeds 1",
        &["--out", tmp("in-range.json").to_str().unwrap()],
    );
    assert!(!String::from_utf8_lossy(&o.stdout).contains("note: "));
}
