//! The results reader on files written by earlier versions.

#[test]
fn a_schema_1_file_reads_as_the_paper_rule() {
    // A results file written before trigger rules (schema 1, `beta` in each config) reads as
    // schema 2 with trigger paper:β, so compare, merge and plot accept committed old files.
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/sweep-v1.json"
    ));
    let file = edhdp::results::read(path).unwrap();
    assert_eq!(file.schema_version, 2);
    let triggers: Vec<String> = file
        .cells
        .iter()
        .map(|c| c.config.agent.trigger.to_string())
        .collect();
    assert_eq!(triggers, ["paper:0.001", "paper:0"]);
    assert!(file.cells[0].config.agent.trigger.beta() == Some(0.001));
}
