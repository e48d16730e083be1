//! `edhdp compare`: what changed from one results file to another, for a terminal or a
//! pull-request comment, with an exit status that CI can act on.

use super::emit;
use super::exit::{EXIT_OK, EXIT_REGRESSION};
use clap::{Args, ValueEnum};
use edhdp::error::Error;
use edhdp::results;
use edhdp::results::compare::{check_time_threshold, compare, Change, Comparison};
use edhdp::results::verdict::{Call, ALPHA, COMPARED};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Output formats of `compare`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned text.
    Terminal,
    /// A Markdown table, for a pull-request comment.
    Markdown,
}

/// What makes `compare` exit 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FailOn {
    /// Any change of a configuration or a deterministic metric (the same configuration gives
    /// the same bits: what CI's baseline check pins).
    Change,
    /// Only a significant regression of a learning metric (a verdict `regressed`), a missing
    /// cell or a slowdown: for changes of behaviour or of seeds.
    Regression,
}

/// Arguments of `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The base results file.
    pub base: PathBuf,
    /// The results file to compare with the base.
    pub head: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "terminal")]
    pub format: Format,
    /// Report a cell's time per step only when it changed by more than this many percent
    /// (timings from different machines are not comparable).
    #[arg(long, default_value_t = 50.0, allow_hyphen_values = true)]
    pub time_threshold: f64,
    /// What exits 3: any change (the default), or only a significant regression.
    #[arg(long, value_enum, default_value = "change")]
    pub fail_on: FailOn,
}

/// Runs the comparison; returns the exit status (0, or [`EXIT_REGRESSION`]).
pub fn run(args: CompareArgs) -> Result<u8, Error> {
    check_time_threshold(args.time_threshold)?;
    let base = results::read(&args.base)?;
    let head = results::read(&args.head)?;
    let c = compare(&base, &head, args.time_threshold);
    if c.common == 0 {
        return Err(Error::input(
            &args.head,
            format!(
                "no cell (plant, beta) in common with {}",
                args.base.display()
            ),
        ));
    }
    let md = args.format == Format::Markdown;
    let mut s = String::new();
    if md {
        let _ = writeln!(
            s,
            "**base** `{}`: {}  ",
            args.base.display(),
            base.meta.machine()
        );
        let _ = writeln!(
            s,
            "**head** `{}`: {}\n",
            args.head.display(),
            head.meta.machine()
        );
    } else {
        let _ = writeln!(s, "base {}: {}", args.base.display(), base.meta.machine());
        let _ = writeln!(s, "head {}: {}", args.head.display(), head.meta.machine());
    }
    report_verdicts(&mut s, &c, md);
    report(&mut s, &c, md, args.time_threshold);
    emit(&s)?;
    let failed = match args.fail_on {
        FailOn::Change => c.regressed(),
        FailOn::Regression => c.significantly_regressed(),
    };
    Ok(if failed { EXIT_REGRESSION } else { EXIT_OK })
}

/// The verdicts first: for each cell whose runs differ and each learning metric, the test, both
/// means, the effect with its interval, the p-value after Holm's correction, and the call.
fn report_verdicts(s: &mut String, c: &Comparison, md: bool) {
    let v = &c.verdicts;
    if v.rows.is_empty() {
        return;
    }
    let title = format!(
        "Verdicts ({} tests, Holm-corrected, family-wise level {}; {} of {} common cell(s) have \
         identical runs: no change)",
        v.tests(),
        ALPHA,
        v.identical,
        c.common
    );
    let header = [&COMPARED[..], &["effect [95% CI]", "p (Holm)", "verdict"]].concat();
    let row = |r: &edhdp::results::verdict::Verdict| -> Vec<String> {
        let n = |x: f64| super::table::num(x);
        vec![
            r.cell.to_string(),
            r.metric.to_string(),
            r.test.name().to_string(),
            if r.test.paired() {
                format!("{} pairs", r.runs.0)
            } else {
                format!("{} / {}", r.runs.0, r.runs.1)
            },
            n(r.base),
            n(r.head),
            format!(
                "{} [{}, {}]",
                Signed(r.effect),
                n(r.interval.0),
                n(r.interval.1)
            ),
            if r.call == Call::TooFew {
                "-".into()
            } else {
                n(r.p_holm)
            },
            r.call.name().to_string(),
        ]
    };
    if md {
        let _ = writeln!(s, "#### {title}\n");
        let _ = writeln!(s, "| {} |", header.join(" | "));
        let _ = writeln!(s, "|{}", "---|".repeat(header.len()));
        for r in &v.rows {
            let _ = writeln!(s, "| {} |", row(r).join(" | "));
        }
        s.push('\n');
    } else {
        let _ = writeln!(s, "{title}:");
        let mut t = super::table::Table::new(&header);
        for r in &v.rows {
            t.row(row(r));
        }
        s.push_str(&t.render());
    }
    let _ = writeln!(
        s,
        "{b}verdicts: {} improved, {} regressed, {} no evidence of change, {} too few runs{b}\n",
        v.count(Call::Improved),
        v.count(Call::Regressed),
        v.count(Call::NoEvidence),
        v.count(Call::TooFew),
        b = if md { "**" } else { "" },
    );
}

/// A number with its sign, as the table prints numbers.
struct Signed(f64);

impl std::fmt::Display for Signed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let text = super::table::num(self.0);
        if self.0 > 0.0 {
            write!(f, "+{text}")
        } else {
            write!(f, "{text}")
        }
    }
}

fn report(s: &mut String, c: &Comparison, md: bool, threshold: f64) {
    let section = |s: &mut String, title: &str, rows: &[Change]| {
        if rows.is_empty() {
            return;
        }
        if md {
            let _ = writeln!(s, "#### {title}\n");
            let _ = writeln!(s, "| cell | what | base | head | change |");
            let _ = writeln!(s, "|---|---|---|---|---|");
        } else {
            let _ = writeln!(s, "{title}:");
        }
        let mut t = super::table::Table::new(&["cell", "what", "base", "head", "change"]);
        for ch in rows {
            let pct = ch
                .percent
                .map_or(String::new(), edhdp::results::compare::percent);
            if md {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {pct} |",
                    ch.cell, ch.what, ch.base, ch.head
                );
            } else {
                t.row(vec![
                    ch.cell.to_string(),
                    ch.what.clone(),
                    ch.base.clone(),
                    ch.head.clone(),
                    pct,
                ]);
            }
        }
        if !md {
            s.push_str(&t.render());
        }
        s.push('\n');
    };
    section(
        s,
        "Changed (configuration or deterministic metrics)",
        &c.changes,
    );
    section(s, &format!("Slower by more than {threshold} %"), &c.slower);
    section(s, &format!("Faster by more than {threshold} %"), &c.faster);
    for k in &c.removed {
        let _ = writeln!(s, "only in base: {k}");
    }
    for k in &c.added {
        let _ = writeln!(s, "only in head: {k}");
    }
    let verdict = if c.regressed() {
        format!(
            "{} change(s), {} slower cell(s), {} missing cell(s) in {} common cell(s): changed",
            c.changes.len(),
            c.slower.len(),
            c.removed.len(),
            c.common
        )
    } else {
        format!("no change in {} common cell(s)", c.common)
    };
    let _ = writeln!(
        s,
        "{}{verdict}{}",
        if md { "**" } else { "" },
        if md { "**" } else { "" }
    );
}
