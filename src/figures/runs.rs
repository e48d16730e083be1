//! The learning events of every run of one cell (a bench file, a single β), as SVG: one point
//! per seed, coloured by outcome, with the median over the runs that did not diverge.

use crate::error::Error;
use crate::figures::svg::{chart_on, colour, drawn, err, legend, snap, tick, Area, PlotResult};
use plotters::prelude::*;

/// One run of a single-β file, for [`runs`].
#[derive(Clone, Debug, PartialEq)]
pub struct RunPoint {
    /// The run's seed.
    pub seed: u64,
    /// Its learning events.
    pub events: f64,
    /// Whether it succeeded.
    pub success: bool,
    /// Whether it diverged.
    pub diverged: bool,
}

/// The learning events of every run of one cell (a bench file, a single β): one point per
/// seed, coloured by outcome, with the median over the runs that did not diverge.
pub fn runs(points: &[RunPoint], title: &str) -> Result<String, Error> {
    drawn(420, title, |body, _| draw_runs(body, points)).map(|m| m.svg)
}

fn draw_runs(body: &Area<'_>, points: &[RunPoint]) -> PlotResult {
    let (first, last) = (
        points.iter().map(|p| p.seed).min().unwrap_or(0) as f64,
        points.iter().map(|p| p.seed).max().unwrap_or(0) as f64,
    );
    let top_events = points.iter().map(|p| p.events).fold(1.0f64, f64::max);
    let mut chart = chart_on(body, first - 0.5..last + 0.5, 0f64..top_events * 1.5)?;
    // Headroom above the highest run keeps the legend off the points.
    let span = top_events * 1.5;
    let y_tick = |v: &f64| tick(&snap(*v, span));
    let seed_tick = |v: &f64| {
        if (v - v.round()).abs() < 1e-9 {
            format!("{}", v.round() as u64)
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc("seed")
        .y_desc("learning events of the run")
        .x_label_formatter(&seed_tick)
        .y_label_formatter(&y_tick)
        .x_labels(points.len().clamp(2, 20))
        .draw()
        .map_err(err)?;
    let mut ok: Vec<f64> = points
        .iter()
        .filter(|p| !p.diverged)
        .map(|p| p.events)
        .collect();
    ok.sort_by(f64::total_cmp);
    if !ok.is_empty() {
        let n = ok.len();
        let median = if n % 2 == 1 {
            ok[n / 2]
        } else {
            0.5 * (ok[n / 2 - 1] + ok[n / 2])
        };
        let grey = colour(7);
        chart
            .draw_series(DashedLineSeries::new(
                [(first - 0.5, median), (last + 0.5, median)],
                6,
                4,
                grey.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("median of the runs that did not diverge: {median}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey));
    }
    for (name, col, pick) in [
        ("succeeded", colour(3), (true, false)),
        ("did not succeed", colour(2), (false, false)),
        ("diverged (events before it)", colour(0), (false, true)),
    ] {
        let these: Vec<&RunPoint> = points
            .iter()
            .filter(|p| (p.success && !p.diverged, p.diverged) == pick)
            .collect();
        if these.is_empty() {
            continue;
        }
        chart
            .draw_series(
                these
                    .iter()
                    .map(|p| Circle::new((p.seed as f64, p.events), 5, col.filled())),
            )
            .map_err(err)?
            .label(format!("{name} ({})", these.len()))
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, col.filled()));
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}
