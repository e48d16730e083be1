//! What changed between two results files: configurations, deterministic metrics, timings.

use crate::results::{Cell, CellKey, ResultsFile};

/// Reads one figure of a cell.
type Figure = fn(&Cell) -> Option<f64>;

/// The deterministic figures compared for every cell, by name.
const FIGURES: &[(&str, Figure)] = &[
    ("runs", |c| Some(c.aggregate.runs as f64)),
    ("success rate", |c| Some(c.aggregate.success_rate)),
    ("diverged", |c| Some(c.aggregate.diverged as f64)),
    ("events (mean)", |c| mean(c, "events")),
    ("updates (mean)", |c| mean(c, "updates")),
    ("event ratio (mean)", |c| mean(c, "event_ratio")),
    ("cost (mean)", |c| mean(c, "cost")),
    ("cost (median)", |c| {
        c.aggregate.metrics.get("cost").map(|s| s.median)
    }),
    ("trials (mean)", |c| mean(c, "trials")),
    ("eta (mean)", |c| mean(c, "eta")),
];

fn mean(c: &Cell, name: &str) -> Option<f64> {
    c.aggregate.metrics.get(name).map(|s| s.mean)
}

/// One changed figure of a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Change {
    /// The cell.
    pub cell: CellKey,
    /// What changed, e.g. `"cost (mean)"`, `"config.l_c"`, `"runs differ"`.
    pub what: String,
    /// The base value, as text.
    pub base: String,
    /// The head value, as text.
    pub head: String,
    /// Relative change in percent, when both are numbers and the base is not 0.
    pub percent: Option<f64>,
}

/// The comparison of two files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Comparison {
    /// Changes of configurations and deterministic metrics: any of them is a regression.
    pub changes: Vec<Change>,
    /// Cells slower (per step) by more than the time threshold: also regressions.
    pub slower: Vec<Change>,
    /// Cells faster by more than the time threshold (reported, not regressions).
    pub faster: Vec<Change>,
    /// Cells only in the base file.
    pub removed: Vec<CellKey>,
    /// Cells only in the head file.
    pub added: Vec<CellKey>,
    /// Cells in both.
    pub common: usize,
}

impl Comparison {
    /// Whether anything counts as a regression.
    pub fn regressed(&self) -> bool {
        !self.changes.is_empty() || !self.slower.is_empty() || !self.removed.is_empty()
    }
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v}"))
}

/// The configuration fields (as flat JSON paths) whose values differ, with both values as
/// text, appended to `out`.
pub fn config_diff(
    base: &serde_json::Value,
    head: &serde_json::Value,
    at: &str,
    out: &mut Vec<(String, String, String)>,
) {
    use serde_json::Value;
    match (base, head) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let path = format!("{at}.{k}");
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => config_diff(x, y, &path, out),
                    (x, y) => out.push((
                        path,
                        x.map_or("absent".into(), Value::to_string),
                        y.map_or("absent".into(), Value::to_string),
                    )),
                }
            }
        }
        (a, b) if a != b => out.push((at.to_string(), a.to_string(), b.to_string())),
        _ => {}
    }
}

/// Compares `head` against `base`; timings count only beyond `time_threshold` percent.
pub fn compare(base: &ResultsFile, head: &ResultsFile, time_threshold: f64) -> Comparison {
    let mut c = Comparison::default();
    for b in &base.cells {
        let key = b.key();
        let Some(h) = head.cells.iter().find(|h| h.key() == key) else {
            c.removed.push(key);
            continue;
        };
        c.common += 1;
        let mut diffs = Vec::new();
        let (bc, hc) = (
            serde_json::to_value(&b.config).unwrap_or_default(),
            serde_json::to_value(&h.config).unwrap_or_default(),
        );
        config_diff(&bc, &hc, "config", &mut diffs);
        for (what, base, head) in diffs {
            c.changes.push(Change {
                cell: key.clone(),
                what,
                base,
                head,
                percent: None,
            });
        }
        for (name, get) in FIGURES {
            let (x, y) = (get(b), get(h));
            if x != y {
                let percent = match (x, y) {
                    (Some(x), Some(y)) if x != 0.0 => Some(100.0 * (y - x) / x.abs()),
                    _ => None,
                };
                c.changes.push(Change {
                    cell: key.clone(),
                    what: name.to_string(),
                    base: fmt(x),
                    head: fmt(y),
                    percent,
                });
            }
        }
        if b.runs != h.runs && !c.changes.iter().any(|ch| ch.cell == key) {
            c.changes.push(Change {
                cell: key.clone(),
                what: "runs differ (final states or per-run metrics)".into(),
                base: String::new(),
                head: String::new(),
                percent: None,
            });
        }
        let (tb, th) = (b.timing.ns_per_step, h.timing.ns_per_step);
        if tb > 0.0 && th > 0.0 {
            let percent = 100.0 * (th - tb) / tb;
            let change = Change {
                cell: key.clone(),
                what: "ns per step".into(),
                base: format!("{tb:.1}"),
                head: format!("{th:.1}"),
                percent: Some(percent),
            };
            if percent > time_threshold {
                c.slower.push(change);
            } else if percent < -time_threshold {
                c.faster.push(change);
            }
        }
    }
    for h in &head.cells {
        if !base.cells.iter().any(|b| b.key() == h.key()) {
            c.added.push(h.key());
        }
    }
    c
}
