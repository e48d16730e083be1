//! The figures' drawing, called as a library (`edhdp::figures`); `reproduce` and `plot` are in
//! `program::figures`.

#[test]
fn small_multiples_give_each_beta_a_panel() {
    use edhdp::figures::{Band, CurveFigure, Curves};
    let band = |v: f64| Band {
        name: "eta".into(),
        median: vec![v; 10],
        q25: vec![v / 2.0; 10],
        q75: vec![v * 2.0; 10],
    };
    let fig = CurveFigure {
        figure: "fig4".into(),
        plant: "test".into(),
        setting: String::new(),
        seed: 0,
        curves: [0.0, 0.1, 1.0]
            .iter()
            .map(|&beta| Curves {
                beta,
                runs: 3,
                diverged: 0,
                bands: vec![band(1.0 + beta)],
            })
            .collect(),
    };
    let svg = edhdp::figures::svg::small_multiples(&fig, "t", "η", None, true).unwrap();
    for caption in ["β = 0", "β = 0.1 (dashed: β = 0)", "β = 1 (dashed: β = 0)"] {
        assert!(svg.contains(caption), "{caption}");
    }
}

/// The committed frontiers' verdicts (`results/paper/*/frontier.md`) are what the code says of
/// the committed frontier figures (`frontier.json`): a change of the verdict's rules shows up
/// here, and `EDHDP_BLESS=1 cargo test --release --test tests committed_frontier` rewrites the
/// markdown from the figures, which `reproduce` would otherwise remake from scratch.
#[test]
fn committed_frontier_verdicts_are_the_codes() {
    use edhdp::figures::FrontierFigure;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results/paper");
    let mut checked = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let dir = entry.unwrap().path();
        let json = dir.join("frontier.json");
        if !json.exists() {
            continue;
        }
        let fig: FrontierFigure =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let want = fig.verdict_markdown();
        let md = dir.join("frontier.md");
        if std::env::var_os("EDHDP_BLESS").is_some() {
            std::fs::write(&md, &want).unwrap();
        }
        assert_eq!(
            std::fs::read_to_string(&md).unwrap(),
            want,
            "{}: rerun with EDHDP_BLESS=1, or `reproduce --parts frontier`",
            md.display()
        );
        checked += 1;
    }
    assert!(checked >= 4, "{checked} frontiers");
}
