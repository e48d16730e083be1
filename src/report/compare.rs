//! The compare view: each file against its base ([`crate::results::compare`]), the verdicts
//! of the learning metrics with their tests and intervals, regressions first, the deterministic
//! changes, and the exit status `edhdp compare --fail-on regression` (and `--fail-on change`)
//! would give.

use crate::error::Error;
use crate::report::page::{esc, num, num_td, section, table, text_td};
use crate::report::Report;
use crate::results::compare::{compare, percent, Change, Comparison};
use crate::results::verdict::{Call, Verdict, ALPHA, COMPARED};
use std::fmt::Write as _;
use std::path::Path;

/// The exit status of `compare` when a comparison fails.
pub const EXIT_REGRESSION: u8 = 3;

/// Each file compared with its base, in the files' order (none without base files). Refuses a
/// pair with no cell in common, as `compare` does.
pub fn comparisons(report: &Report) -> Result<Vec<Comparison>, Error> {
    report
        .base
        .iter()
        .zip(&report.files)
        .map(|(b, h)| {
            let c = compare(&b.file, &h.file, report.time_threshold);
            if c.common == 0 {
                return Err(Error::input_against(
                    Path::new(&h.name),
                    "base",
                    format!(
                        "no cell (plant, trigger) in common with its base {}",
                        b.name
                    ),
                ));
            }
            Ok(c)
        })
        .collect()
}

/// What `compare --fail-on regression` would exit on the worst pair (`None` without pairs).
pub fn exit_status(comparisons: &[Comparison]) -> Option<u8> {
    if comparisons.is_empty() {
        return None;
    }
    Some(if comparisons.iter().any(|c| c.significantly_regressed()) {
        EXIT_REGRESSION
    } else {
        0
    })
}

/// The order of the verdict rows: regressed, improved, no evidence, too few; within a call by
/// the corrected p-value.
fn rank(v: &Verdict) -> (u8, f64) {
    let call = match v.call {
        Call::Regressed => 0,
        Call::Improved => 1,
        Call::NoEvidence => 2,
        Call::TooFew => 3,
    };
    (call, v.p_holm)
}

/// The verdict rows of `c`, regressions first.
pub fn ranked(c: &Comparison) -> Vec<&Verdict> {
    let mut rows: Vec<&Verdict> = c.verdicts.rows.iter().collect();
    rows.sort_by(|a, b| {
        let (x, y) = (rank(a), rank(b));
        x.0.cmp(&y.0).then(x.1.total_cmp(&y.1))
    });
    rows
}

fn verdict_row(v: &Verdict) -> String {
    let class = match v.call {
        Call::Regressed => "regressed",
        Call::Improved => "improved",
        _ => "",
    };
    let runs = if v.test.paired() {
        format!("{} pairs", v.runs.0)
    } else {
        format!("{} / {}", v.runs.0, v.runs.1)
    };
    let p = if v.call == Call::TooFew {
        "<td class=\"n\">–</td>".to_string()
    } else {
        num_td(v.p_holm)
    };
    format!(
        "<tr class=\"{class}\" data-call=\"{}\">{}{}{}{}{}{}{}<td class=\"n\">[{}, {}]</td>{p}{}</tr>",
        esc(v.call.name()),
        text_td(&v.cell.to_string()),
        text_td(v.metric),
        text_td(v.test.name()),
        text_td(&runs),
        num_td(v.base),
        num_td(v.head),
        num_td(v.effect),
        num(v.interval.0),
        num(v.interval.1),
        text_td(v.call.name()),
    )
}

fn changes_table(id: &str, rows: &[Change]) -> String {
    let body: Vec<String> = rows
        .iter()
        .map(|ch| {
            format!(
                "<tr>{}{}{}{}{}</tr>",
                text_td(&ch.cell.to_string()),
                text_td(&ch.what),
                text_td(&ch.base),
                text_td(&ch.head),
                text_td(&ch.percent.map_or(String::new(), percent)),
            )
        })
        .collect();
    table(id, &["cell", "what", "base", "head", "change"], &body)
}

/// One pair's part of the view.
fn pair(i: usize, base: &str, head: &str, c: &Comparison, threshold: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<h3>{} against the base {}</h3>", esc(head), esc(base));
    let regression = c.significantly_regressed();
    let (class, code) = if regression {
        ("fail", EXIT_REGRESSION)
    } else {
        ("pass", 0)
    };
    let change_code = if c.regressed() { EXIT_REGRESSION } else { 0 };
    let _ = writeln!(
        s,
        "<p><span class=\"status {class}\" data-exit=\"{code}\">edhdp compare --fail-on \
         regression would exit {code}</span> <span class=\"note\">(--fail-on change: exit \
         {change_code}; {} regressed, {} improved, {} no evidence of change, {} too few runs; \
         {} of {} common cell(s) have identical runs; {} slower, {} missing cell(s))</span></p>",
        c.verdicts.count(Call::Regressed),
        c.verdicts.count(Call::Improved),
        c.verdicts.count(Call::NoEvidence),
        c.verdicts.count(Call::TooFew),
        c.verdicts.identical,
        c.common,
        c.slower.len(),
        c.removed.len(),
    );
    if c.verdicts.rows.is_empty() {
        s.push_str("<p>Every common cell has the same runs in both files: no test to make.</p>\n");
    } else {
        let _ = writeln!(
            s,
            "<p class=\"note\">Each learning metric of each cell whose runs differ, tested \
             (paired by seed where both files ran the same seeds); p-values Holm-corrected over \
             the {} tests, family-wise level {ALPHA}; the effect is head − base with its 95 % \
             interval. Regressions first.</p>",
            c.verdicts.tests()
        );
        let rows: Vec<String> = ranked(c).into_iter().map(verdict_row).collect();
        s.push_str(&table(
            &format!("verdicts-{i}"),
            &[
                &COMPARED[..],
                &["effect", "95 % interval", "p (Holm)", "verdict"],
            ]
            .concat(),
            &rows,
        ));
    }
    if !c.changes.is_empty() {
        s.push_str(
            "<h4>Changed configurations or deterministic metrics</h4>\n<p class=\"note\">The \
             same configuration gives the same bits: any of these fails `compare` (its default \
             --fail-on change).</p>\n",
        );
        s.push_str(&changes_table(&format!("changes-{i}"), &c.changes));
    }
    for (title, rows, id) in [
        (
            format!("Slower by more than {threshold} %"),
            &c.slower,
            "slower",
        ),
        (
            format!("Faster by more than {threshold} %"),
            &c.faster,
            "faster",
        ),
    ] {
        if !rows.is_empty() {
            let _ = writeln!(s, "<h4>{}</h4>", esc(&title));
            s.push_str(&changes_table(&format!("{id}-{i}"), rows));
        }
    }
    for (what, keys) in [
        ("only in the base", &c.removed),
        ("only in the head", &c.added),
    ] {
        if !keys.is_empty() {
            let list: Vec<String> = keys.iter().map(|k| esc(&k.to_string())).collect();
            let _ = writeln!(s, "<p>Cells {what}: {}</p>", list.join(", "));
        }
    }
    s
}

/// The compare view of every pair.
pub fn view(report: &Report, comparisons: &[Comparison]) -> String {
    let mut s = String::new();
    for (i, ((b, h), c)) in report
        .base
        .iter()
        .zip(&report.files)
        .zip(comparisons)
        .enumerate()
    {
        s.push_str(&pair(i, &b.name, &h.name, c, report.time_threshold));
    }
    section("compare", "Compared with the base", &s)
}
