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
