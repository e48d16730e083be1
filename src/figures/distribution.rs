//! Per-run distributions of one metric (trials, cost) over the cells of a plant: one strip per
//! cell, one dot per run (succeeded or not), the median marked; a log axis where every value
//! is positive. Each dot and each median is a hover [`Mark`].

use crate::error::Error;
use crate::figures::marks::{mark, short, Mark, Marked};
use crate::figures::svg::{colour, drawn, err, tick, Area, PlotResult};
use crate::results::Cell;
use plotters::prelude::*;

/// The metric of a [`Distribution`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunValue {
    /// Trials taken (to success, or the budget spent), every run that did not diverge.
    Trials,
    /// Cost J, every run that did not diverge.
    Cost,
}

impl RunValue {
    /// Its name (`trials`, `cost`).
    pub fn name(self) -> &'static str {
        match self {
            RunValue::Trials => "trials",
            RunValue::Cost => "cost",
        }
    }

    /// The axis, in words.
    pub fn axis(self) -> &'static str {
        match self {
            RunValue::Trials => "trials of the run (to success, or all it took)",
            RunValue::Cost => "cost J of the run, every trial's cost counted",
        }
    }
}

/// One strip: a cell's runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Strip {
    /// The cell's name (its configuration).
    pub label: String,
    /// `(seed, value, succeeded)` of each run that did not diverge, in seed order.
    pub runs: Vec<(u64, f64, bool)>,
}

/// The per-run values of one metric over cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution {
    /// The metric.
    pub value: RunValue,
    /// One strip per cell.
    pub strips: Vec<Strip>,
}

/// The distribution of `value` over `cells`, each strip labelled by `label(cell)`; diverged
/// runs and non-finite values are left out.
pub fn of_cells(cells: &[(String, &Cell)], value: RunValue) -> Distribution {
    let strips = cells
        .iter()
        .map(|(label, c)| Strip {
            label: label.clone(),
            runs: c
                .runs
                .iter()
                .filter(|r| !r.metrics.diverged)
                .map(|r| {
                    let v = match value {
                        RunValue::Trials => r.metrics.trials as f64,
                        RunValue::Cost => r.metrics.cost,
                    };
                    (r.seed, v, r.metrics.success)
                })
                .filter(|(_, v, _)| v.is_finite())
                .collect(),
        })
        .collect();
    Distribution { value, strips }
}

fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

/// The SVG of `d` under `title`, with its marks. Refuses a distribution without a value.
pub fn distribution(d: &Distribution, title: &str) -> Result<Marked, Error> {
    let values = || d.strips.iter().flat_map(|s| s.runs.iter().map(|r| r.1));
    if values().next().is_none() {
        return Err(Error::invalid(
            "figure",
            format!(
                "the distribution of {} has no run that did not diverge",
                d.value.name()
            ),
        ));
    }
    let height = 40 + 60 + 30 * d.strips.len().max(1) as u32;
    drawn(height, title, |body, marks| draw(body, d, marks))
}

fn draw(body: &Area<'_>, d: &Distribution, marks: &mut Vec<Mark>) -> PlotResult {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &d.strips {
        for r in &s.runs {
            lo = lo.min(r.1);
            hi = hi.max(r.1);
        }
    }
    let log = lo > 0.0 && hi / lo > 10.0;
    let mut builder = ChartBuilder::on(body);
    builder.margin(8).x_label_area_size(36).y_label_area_size(8);
    let y_range = -0.6..(d.strips.len().max(1) as f64 - 0.4);
    if log {
        let mut chart = builder
            .build_cartesian_2d((lo / 1.5..hi * 1.5).log_scale(), y_range)
            .map_err(err)?;
        strips(&mut chart, d, lo / 1.5, marks)
    } else {
        let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
        let mut chart = builder
            .build_cartesian_2d(lo - pad..hi + pad, y_range)
            .map_err(err)?;
        strips(&mut chart, d, lo - pad, marks)
    }
}

/// The mesh, the strips (top to bottom in the given order) and their labels on `chart`.
fn strips<'a, DB: DrawingBackend + 'a, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    d: &Distribution,
    left: f64,
    marks: &mut Vec<Mark>,
) -> PlotResult
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>
        + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let none = |_: &f64| String::new();
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc(d.value.axis())
        .x_label_formatter(&tick)
        .y_label_formatter(&none)
        .y_labels(0)
        .draw()
        .map_err(err)?;
    let n = d.strips.len();
    let font = ("sans-serif", 11).into_font().color(&BLACK);
    for (i, s) in d.strips.iter().enumerate() {
        // Top to bottom: strip 0 at the top.
        let row = (n - 1 - i) as f64;
        chart
            .draw_series(std::iter::once(Text::new(
                s.label.clone(),
                (left, row + 0.45),
                font.clone(),
            )))
            .map_err(err)?;
        let k = s.runs.len().max(1) as f64;
        for (j, &(seed, v, ok)) in s.runs.iter().enumerate() {
            // A small spread over the strip's height, by seed order, so that equal values show.
            let y = row - 0.25 + 0.4 * (j as f64 + 0.5) / k;
            let col = if ok { colour(3) } else { colour(2) };
            chart
                .draw_series(std::iter::once(Circle::new(
                    (v, y),
                    2,
                    col.mix(0.7).filled(),
                )))
                .map_err(err)?;
            let what = if ok { "succeeded" } else { "did not succeed" };
            let text = format!(
                "{}, seed {seed}: {} {} ({what})",
                s.label,
                short(v),
                d.value.name()
            );
            marks.push(mark(chart, (v, y), text));
        }
        let mut sorted: Vec<f64> = s.runs.iter().map(|r| r.1).collect();
        if sorted.is_empty() {
            continue;
        }
        sorted.sort_by(f64::total_cmp);
        let m = median(&sorted);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(m, row - 0.3), (m, row + 0.2)],
                BLACK.stroke_width(2),
            )))
            .map_err(err)?;
        let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
        let text = format!(
            "{}: median {} {} over {} runs (quartiles about {} and {})",
            s.label,
            short(m),
            d.value.name(),
            sorted.len(),
            short(q(0.25)),
            short(q(0.75))
        );
        marks.push(mark(chart, (m, row + 0.2), text));
    }
    Ok(())
}
