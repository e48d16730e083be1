//! `edhdp plot`: any bench or sweep file drawn like Fig. 3 (learning events and success
//! versus β, from the cells of the paper's rule; a plant with a single β, a bench file, is
//! drawn run by run), and, when the file holds other trigger rules, their frontier (success or
//! cost versus updates per step, or training cycles per step with `--budget cycles`), one SVG
//! each per plant; and, across the plants, rliable-style aggregates of the configurations on
//! every plant: performance profiles (FILE-profile-trials.svg, FILE-profile-cycles.svg where
//! the runs have cycles) and the IQM and probability-of-improvement table
//! (FILE-aggregates.json, printed too).

use super::emit;
use clap::{Args, ValueEnum};
use edhdp::error::Error;
use edhdp::figures::runs::RunPoint;
use edhdp::figures::{events_point, frontier, Budget, EventsFigure};
use edhdp::results;
use std::path::PathBuf;

/// Arguments of `plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A results file of `bench`, `sweep` or `merge`.
    pub file: PathBuf,
    /// Where the SVGs go. [default: next to FILE]
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// The frontier's x-axis: updates per step, or training cycles (critic + actor) per step
    /// (FILE-PLANT-frontier-cycles.svg; a file of schema 2 has no cycles).
    #[arg(long, value_enum, default_value = "updates")]
    pub budget: BudgetArg,
}

/// The values of `--budget`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BudgetArg {
    /// Updates per step.
    Updates,
    /// Training cycles (critic + actor) per step.
    Cycles,
}

impl From<BudgetArg> for Budget {
    fn from(b: BudgetArg) -> Self {
        match b {
            BudgetArg::Updates => Budget::Updates,
            BudgetArg::Cycles => Budget::Cycles,
        }
    }
}

pub fn run(args: PlotArgs) -> Result<(), Error> {
    let file = results::read(&args.file)?;
    let dir = match &args.out_dir {
        Some(d) => d.clone(),
        None => args
            .file
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(".")),
    };
    // The folder is made, checked and locked before any drawing.
    let _lock = edhdp::results::files::prepare_dir(&dir)?;
    let stem = args
        .file
        .file_stem()
        .map_or("results".into(), |s| s.to_string_lossy().to_string());
    let mut plants: Vec<String> = Vec::new();
    for c in &file.cells {
        if !plants.contains(&c.config.plant) {
            plants.push(c.config.plant.clone());
        }
    }
    let mut report = String::new();
    for plant in plants {
        let of_plant: Vec<_> = file
            .cells
            .iter()
            .filter(|c| c.config.plant == plant)
            .collect();
        let mut paper: Vec<_> = of_plant
            .iter()
            .filter_map(|c| c.config.agent.trigger.beta().map(|b| (b, *c)))
            .collect();
        paper.sort_by(|a, b| a.0.total_cmp(&b.0));
        let path = dir.join(format!("{stem}-{plant}-events.svg"));
        if let [(beta, cell)] = paper[..] {
            // One β (a bench file): the runs one by one, not a curve of one point.
            let points: Vec<RunPoint> = cell
                .runs
                .iter()
                .map(|r| RunPoint {
                    seed: r.seed,
                    events: r.metrics.events as f64,
                    success: r.metrics.success,
                    diverged: r.metrics.diverged,
                })
                .collect();
            let a = &cell.aggregate;
            let title = format!(
                "{plant}, β = {beta}: learning events per run ({stem}; {} of {} succeeded, {} diverged)",
                a.successes, a.runs, a.diverged
            );
            let svg = edhdp::figures::runs::runs(&points, &title)
                .map_err(|e| Error::input(&path, format!("cannot draw: {e}")))?;
            edhdp::results::write_atomic(&path, svg.as_bytes())?;
            report.push_str(&format!("wrote {}\n", path.display()));
        } else if !paper.is_empty() {
            let fig = EventsFigure {
                figure: "events".into(),
                plant: plant.clone(),
                setting: format!("from {}", args.file.display()),
                seed: paper[0].1.config.seed,
                points: paper
                    .iter()
                    .map(|(b, c)| {
                        let metrics: Vec<_> = c.runs.iter().map(|r| &r.metrics).collect();
                        events_point(*b, &metrics)
                    })
                    .collect(),
            };
            let svg = edhdp::figures::svg::events(
                &fig,
                &format!("{plant}: learning events versus β ({stem})"),
            )
            .map_err(|e| Error::input(&path, format!("cannot draw: {e}")))?;
            edhdp::results::write_atomic(&path, svg.as_bytes())?;
            report.push_str(&format!("wrote {}\n", path.display()));
        }
        if of_plant.len() > paper.len() {
            let budget = Budget::from(args.budget);
            let fig = frontier(&plant, &format!("from {}", args.file.display()), &of_plant)
                .at_budget(budget);
            if !fig.has_budget() {
                return Err(Error::input(
                    &args.file,
                    format!(
                        "--budget cycles: the runs of {plant} have no training cycles (a file of \
                         schema 2, written before they were recorded); rerun its sweep"
                    ),
                ));
            }
            let path = dir.join(format!("{stem}-{plant}-{}.svg", budget.figure()));
            let svg = edhdp::figures::svg::frontier(
                &fig,
                &format!(
                    "{plant}: trigger rules at equal {} ({stem})",
                    budget.plural()
                ),
            )
            .map_err(|e| Error::input(&path, format!("cannot draw: {e}")))?;
            edhdp::results::write_atomic(&path, svg.as_bytes())?;
            report.push_str(&format!("wrote {}\n", path.display()));
            // The verdict at matched budgets, when a periodic rule is there to match.
            let verdict = fig.verdict_markdown();
            if !verdict.is_empty() {
                let md = path.with_extension("md");
                edhdp::results::write_atomic(&md, verdict.as_bytes())?;
                report.push_str(&format!("wrote {}\n", md.display()));
            }
        }
    }
    aggregates(&file, &dir, &stem, &mut report)?;
    emit(&report)?;
    Ok(())
}

/// The aggregates across the plants of `file` ([`edhdp::figures::aggregates`]): its profiles
/// as SVG and its table as JSON into `dir`, the table's text and what was skipped (and why)
/// into `report`.
fn aggregates(
    file: &results::ResultsFile,
    dir: &std::path::Path,
    stem: &str,
    report: &mut String,
) -> Result<(), Error> {
    use edhdp::figures::aggregates::{across, aggregate_table, profile_figure, ProfileScore};
    let across = match across(&file.cells) {
        Ok(a) if !a.configurations.is_empty() => a,
        Ok(_) => {
            report.push_str("aggregates across plants skipped: no configuration on every plant\n");
            return Ok(());
        }
        Err(e) => {
            report.push_str(&format!("aggregates across plants skipped: {e}\n"));
            return Ok(());
        }
    };
    let plants = across.plants.join(", ");
    for score in [ProfileScore::Trials, ProfileScore::Cycles] {
        let path = dir.join(format!("{stem}-profile-{}.svg", score.name()));
        let Some(fig) = profile_figure(&across, score) else {
            report.push_str(&format!(
                "{} skipped: the runs have no training cycles (a file of schema 2)\n",
                path.display()
            ));
            continue;
        };
        let title = format!("success within τ {} across {plants} ({stem})", score.name());
        match edhdp::figures::profile::profile(&fig, &title) {
            Ok(svg) => {
                edhdp::results::write_atomic(&path, svg.as_bytes())?;
                report.push_str(&format!("wrote {}\n", path.display()));
            }
            Err(e) => report.push_str(&format!("{} skipped: {e}\n", path.display())),
        }
    }
    let table = aggregate_table(&across);
    let path = dir.join(format!("{stem}-aggregates.json"));
    results::write_json(&path, &table)?;
    report.push_str(&format!("wrote {}\n", path.display()));
    report.push_str(&table.text());
    Ok(())
}
