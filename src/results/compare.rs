//! What changed between two results files: configurations, deterministic metrics, timings.

use crate::error::Error;
use crate::experiment::metrics::Aggregate;
use crate::results::verdict::{verdicts, Call, Verdicts};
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
    // Computed from the runs when a file of schema 3 or older is read: in every file.
    ("steps to success (median)", |c| {
        c.aggregate
            .metrics
            .get(crate::experiment::metrics::STEPS_TO_SUCCESS)
            .map(|s| s.median)
    }),
    ("eta (mean)", |c| mean(c, "eta")),
    ("successes without a re-draw", |c| {
        Some(c.aggregate.successes_without_redraw as f64)
    }),
];

/// The figures a file of schema 2 lacks (the runs' training cycles): compared only where
/// both cells hold them, since an absent count is not a zero.
const FIGURES_SINCE_SCHEMA_3: &[(&str, Figure)] = &[
    ("trials since the last re-draw (mean)", |c| {
        mean(c, "trials_since_redraw")
    }),
    ("cycles per step (mean)", |c| mean(c, "cycles_per_step")),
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
    /// Changes of configurations and deterministic metrics: any of them fails the comparison
    /// (exit 3), better or worse, since the same configuration gives the same bits.
    pub changes: Vec<Change>,
    /// Cells slower (per step) by more than the time threshold: these fail it too.
    pub slower: Vec<Change>,
    /// Cells faster by more than the time threshold (reported, not regressions).
    pub faster: Vec<Change>,
    /// Cells only in the base file.
    pub removed: Vec<CellKey>,
    /// Cells only in the head file.
    pub added: Vec<CellKey>,
    /// Cells in both.
    pub common: usize,
    /// What the changes of the learning metrics mean, given the runs' spread.
    pub verdicts: Verdicts,
}

impl Comparison {
    /// Whether anything fails the comparison (exit 3): a change, a slowdown, a missing cell.
    pub fn regressed(&self) -> bool {
        !self.changes.is_empty() || !self.slower.is_empty() || !self.removed.is_empty()
    }

    /// Whether the head is significantly worse ([`Call::Regressed`] in a verdict), slower, or
    /// lacks a cell of the base: what fails a comparison that expects other bits (another
    /// seed, a change of behaviour) but no regression.
    pub fn significantly_regressed(&self) -> bool {
        self.verdicts.count(Call::Regressed) > 0
            || !self.slower.is_empty()
            || !self.removed.is_empty()
    }
}

/// `v` with `digits` significant digits: plain decimals from 1e-4 to 1e6 (trailing zeros
/// dropped), else scientific.
fn significant(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    if (-4..6).contains(&magnitude) {
        let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.*e}", digits - 1)
    }
}

/// Two figures as text for a reader: 4 significant digits, or as many more as it takes to
/// tell them apart (up to 17, every bit). The files keep full precision.
pub fn readable(x: Option<f64>, y: Option<f64>) -> (String, String) {
    let show = |v: Option<f64>, d: usize| v.map_or("-".into(), |v| significant(v, d));
    let mut d = 4;
    loop {
        let (a, b) = (show(x, d), show(y, d));
        if a != b || d >= 17 {
            return (a, b);
        }
        d += 1;
    }
}

/// A relative change for a reader: two decimals, or two significant digits when smaller
/// than 0.01 % (a change in the last bits is not `+0.00 %`).
pub fn percent(p: f64) -> String {
    if p.abs() >= 0.01 || p == 0.0 {
        format!("{p:+.2} %")
    } else {
        format!("{p:+.1e} %")
    }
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

/// That `time_threshold`, the percent a time per step may move before it counts, is a
/// number of percent `>= 0` (`inf`: timings never count); the error names it.
pub fn check_time_threshold(time_threshold: f64) -> Result<(), Error> {
    if time_threshold.is_nan() || time_threshold < 0.0 {
        return Err(Error::bad(
            "time_threshold",
            format!("must be a number of percent >= 0, got {time_threshold}"),
        ));
    }
    Ok(())
}

/// Compares `head` against `base`; timings count only beyond `time_threshold` percent.
pub fn compare(base: &ResultsFile, head: &ResultsFile, time_threshold: f64) -> Comparison {
    let mut c = Comparison {
        verdicts: verdicts(base, head),
        ..Comparison::default()
    };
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
        let newer = FIGURES_SINCE_SCHEMA_3.iter().map(|f| (f, true));
        for ((name, get), both_only) in FIGURES.iter().map(|f| (f, false)).chain(newer) {
            let (x, y) = (get(b), get(h));
            if both_only && (x.is_none() || y.is_none()) {
                continue;
            }
            if x != y {
                let percent = match (x, y) {
                    (Some(x), Some(y)) if x != 0.0 => Some(100.0 * (y - x) / x.abs()),
                    _ => None,
                };
                let (base, head) = readable(x, y);
                c.changes.push(Change {
                    cell: key.clone(),
                    what: name.to_string(),
                    base,
                    head,
                    percent,
                });
            }
        }
        if !b.same_runs(h) && !c.changes.iter().any(|ch| ch.cell == key) {
            c.changes.push(Change {
                cell: key.clone(),
                what: "runs differ (final states or per-run metrics)".into(),
                base: String::new(),
                head: String::new(),
                percent: None,
            });
        }
        // The same runs summarised otherwise (medians, spreads, intervals): the statistics
        // changed, and every one of their fields is deterministic too.
        if !b.aggregate.same_measurements(&h.aggregate)
            && !c.changes.iter().any(|ch| ch.cell == key)
        {
            c.changes.push(Change {
                cell: key.clone(),
                what: format!(
                    "summaries differ over the same runs ({})",
                    summary_diff(&b.aggregate, &h.aggregate)
                ),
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

/// Which summary fields differ between two aggregates, e.g. `cost: ci95; eta: median, ci95`.
fn summary_diff(base: &Aggregate, head: &Aggregate) -> String {
    let fields = |v: &serde_json::Value| v.as_object().cloned().unwrap_or_default();
    let (b, h) = (
        serde_json::to_value(base).unwrap_or_default(),
        serde_json::to_value(head).unwrap_or_default(),
    );
    let mut parts = Vec::new();
    // Top-level figures (rates and their intervals), then each metric's summary.
    let top: Vec<String> = fields(&b)
        .into_iter()
        .filter(|(k, v)| k != "metrics" && h.get(k) != Some(v))
        .map(|(k, _)| k)
        .collect();
    if !top.is_empty() {
        parts.push(top.join(", "));
    }
    let (bm, hm) = (fields(&b["metrics"]), fields(&h["metrics"]));
    let mut names: Vec<&String> = bm.keys().chain(hm.keys()).collect();
    names.sort();
    names.dedup();
    for name in names {
        let moved: Vec<String> = match (bm.get(name), hm.get(name)) {
            (Some(x), Some(y)) => fields(x)
                .into_iter()
                .filter(|(k, v)| y.get(k) != Some(v))
                .map(|(k, _)| k)
                .collect(),
            // A summary schema 2 did not make is not a change.
            _ if crate::experiment::metrics::SINCE_SCHEMA_3.contains(&name.as_str()) => Vec::new(),
            _ => vec!["present in one file only".into()],
        };
        if !moved.is_empty() {
            parts.push(format!("{name}: {}", moved.join(", ")));
        }
    }
    parts.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_read_short_but_never_hide_a_change() {
        assert_eq!(
            readable(Some(0.39075000000000004), Some(0.5)),
            ("0.3908".into(), "0.5".into())
        );
        assert_eq!(readable(Some(20.0), Some(19.0)), ("20".into(), "19".into()));
        // A change in the last bit still shows.
        let (a, b) = readable(Some(0.1 + 0.2), Some(0.3));
        assert_ne!(a, b);
        assert_eq!(readable(Some(1.5e8), None), ("1.500e8".into(), "-".into()));
        assert_eq!(percent(12.345), "+12.35 %");
        assert_eq!(percent(-2.2e-14), "-2.2e-14 %");
        assert_ne!(percent(1e-9), "+0.00 %");
    }
}
