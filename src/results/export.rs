//! Results in the formats of the tools projects already use: github-action-benchmark's
//! `customSmallerIsBetter` and Bencher's Metric Format.

use crate::results::{Cell, ResultsFile};
use serde_json::{json, Map, Value};

/// One exported figure of a cell (smaller is better).
struct Figure {
    name: &'static str,
    unit: &'static str,
    value: f64,
    /// A 95 % interval, where there is one.
    ci95: Option<[f64; 2]>,
    /// The standard deviation over seeds (0 where there is none).
    std: f64,
}

/// The exported figures of a cell.
fn figures(cell: &Cell) -> Vec<Figure> {
    let a = &cell.aggregate;
    let mut out = Vec::new();
    for (name, unit) in [
        ("events", "events"),
        ("updates", "updates"),
        ("cost", "cost"),
        ("trials", "trials"),
    ] {
        if let Some(s) = a.metrics.get(name) {
            out.push(Figure {
                name,
                unit,
                value: s.mean,
                ci95: Some(s.ci95),
                std: s.std,
            });
        }
    }
    let plain = |name, unit, value| Figure {
        name,
        unit,
        value,
        ci95: None,
        std: 0.0,
    };
    out.push(plain("failure_rate", "fraction", 1.0 - a.success_rate));
    if cell.timing.ns_per_step > 0.0 {
        out.push(plain("time_per_step", "ns", cell.timing.ns_per_step));
    }
    out
}

fn bench_name(cell: &Cell) -> String {
    format!("{}/{}", cell.config.plant, cell.config.agent.trigger)
}

/// github-action-benchmark's `customSmallerIsBetter` input: an array of
/// `{name, unit, value, range?}`, one entry per cell and figure.
pub fn github(file: &ResultsFile) -> Value {
    let mut out = Vec::new();
    for cell in &file.cells {
        for f in figures(cell) {
            let mut e = json!({
                "name": format!("{} {}", bench_name(cell), f.name),
                "unit": f.unit,
                "value": f.value,
            });
            if f.std > 0.0 {
                e["range"] = json!(format!("± {}", f.std));
            }
            out.push(e);
        }
    }
    Value::Array(out)
}

/// Bencher Metric Format: `{benchmark: {measure: {value, lower_value?, upper_value?}}}`.
pub fn bencher(file: &ResultsFile) -> Value {
    let mut out = Map::new();
    for cell in &file.cells {
        let mut measures = Map::new();
        for f in figures(cell) {
            let mut m = json!({ "value": f.value });
            if let Some([lo, hi]) = f.ci95 {
                m["lower_value"] = json!(lo);
                m["upper_value"] = json!(hi);
            }
            measures.insert(f.name.to_string(), m);
        }
        out.insert(bench_name(cell), Value::Object(measures));
    }
    Value::Object(out)
}
