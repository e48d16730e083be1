//! `edhdp plot`: any bench or sweep file drawn like Fig. 3, learning events and success versus
//! β, one SVG per plant; a plant with a single β (a bench file) is drawn run by run.

use super::emit;
use crate::error::Error;
use crate::figures::{events_point, EventsFigure};
use crate::plot::RunPoint;
use crate::results;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A results file of `bench`, `sweep` or `merge`.
    pub file: PathBuf,
    /// Where the SVGs go. [default: next to FILE]
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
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
    let _lock = crate::output::prepare_dir(&dir)?;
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
        let mut cells: Vec<_> = file
            .cells
            .iter()
            .filter(|c| c.config.plant == plant)
            .collect();
        cells.sort_by(|a, b| a.config.agent.beta.total_cmp(&b.config.agent.beta));
        let path = dir.join(format!("{stem}-{plant}-events.svg"));
        if let [cell] = cells[..] {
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
                "{plant}, β = {}: learning events per run ({stem}; {} of {} succeeded, {} diverged)",
                cell.config.agent.beta, a.successes, a.runs, a.diverged
            );
            let svg = crate::plot::runs(&points, &title)
                .map_err(|e| Error::input(&path, format!("cannot draw: {e}")))?;
            crate::results::write_atomic(&path, svg.as_bytes())?;
            report.push_str(&format!("wrote {}\n", path.display()));
            continue;
        }
        let fig = EventsFigure {
            figure: "events".into(),
            plant: plant.clone(),
            setting: format!("from {}", args.file.display()),
            seed: cells.first().map_or(0, |c| c.config.seed),
            points: cells
                .iter()
                .map(|c| {
                    let metrics: Vec<_> = c.runs.iter().map(|r| &r.metrics).collect();
                    events_point(c.config.agent.beta, &metrics)
                })
                .collect(),
        };
        let svg = crate::plot::events(&fig, &format!("{plant}: learning events versus β ({stem})"))
            .map_err(|e| Error::input(&path, format!("cannot draw: {e}")))?;
        crate::results::write_atomic(&path, svg.as_bytes())?;
        report.push_str(&format!("wrote {}\n", path.display()));
    }
    emit(&report)?;
    Ok(())
}
