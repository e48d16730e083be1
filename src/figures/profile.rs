//! The SVG of a performance profile ([`crate::figures::aggregates::ProfileFigure`]): the
//! fraction of runs that succeeded within τ trials (or training cycles), one step curve per
//! configuration with its stratified-bootstrap band, τ on a log axis.

use crate::error::Error;
use crate::figures::aggregates::ProfileFigure;
use crate::figures::marks::{mark, short, Mark, Marked};
use crate::figures::svg::{axes, chart_on, colour, drawn, err, legend, Area, PlotResult};
use plotters::prelude::*;

/// The performance profile `fig` as SVG text, under `title`. Refuses a figure without a curve
/// or without a positive finite threshold.
pub fn profile(fig: &ProfileFigure, title: &str) -> Result<String, Error> {
    profile_marked(fig, title).map(|m| m.svg)
}

/// [`profile`], with a mark per configuration and threshold (the fraction and its band).
pub fn profile_marked(fig: &ProfileFigure, title: &str) -> Result<Marked, Error> {
    let positive = || {
        fig.curves
            .iter()
            .flat_map(|c| c.tau.iter().copied())
            .filter(|t| t.is_finite() && *t > 0.0)
    };
    if fig.curves.is_empty() || positive().next().is_none() {
        return Err(Error::invalid(
            "figure",
            format!(
                "the performance profile of {} has no run that succeeded",
                fig.score
            ),
        ));
    }
    drawn(480, title, |body, marks| draw(body, fig, positive(), marks))
}

/// The points of a right-continuous step function through `(x[j], y[j])`, from `x[0]` to
/// `end`.
fn steps(x: &[f64], y: &[f64], end: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * x.len() + 1);
    for j in 0..x.len() {
        let next = x.get(j + 1).copied().unwrap_or(end);
        out.push((x[j], y[j]));
        out.push((next, y[j]));
    }
    out
}

fn draw(
    body: &Area<'_>,
    fig: &ProfileFigure,
    positive: impl Iterator<Item = f64>,
    marks: &mut Vec<Mark>,
) -> PlotResult {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for t in positive {
        lo = lo.min(t);
        hi = hi.max(t);
    }
    let (x_lo, x_hi) = (lo / 1.5, hi * 1.5);
    let mut chart = chart_on(body, (x_lo..x_hi).log_scale(), 0.0..1.05)?;
    let axis = match fig.score.as_str() {
        "cycles" => "τ: training cycles (critic + actor) to success",
        _ => "τ: trials to success",
    };
    axes(&mut chart, axis, "fraction of runs within τ (95 % band)")?;
    for (i, c) in fig.curves.iter().enumerate() {
        let col = colour(i);
        // The thresholds on the axis (τ > 0), the curve held to the right edge.
        let keep: Vec<usize> = (0..c.tau.len()).filter(|&j| c.tau[j] > 0.0).collect();
        let x: Vec<f64> = keep.iter().map(|&j| c.tau[j]).collect();
        let pick = |v: &[f64]| -> Vec<f64> { keep.iter().map(|&j| v[j]).collect() };
        let (low, high) = (
            steps(&x, &pick(&c.low), x_hi),
            steps(&x, &pick(&c.high), x_hi),
        );
        let band: Vec<(f64, f64)> = low.iter().copied().chain(high.into_iter().rev()).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, col.mix(0.15).filled())))
            .map_err(err)?;
        let (f, lo, hi) = (pick(&c.fraction), pick(&c.low), pick(&c.high));
        marks.extend(x.iter().enumerate().map(|(j, &t)| {
            let text = format!(
                "{}: {} of the runs within τ = {} [{}, {}]",
                c.configuration,
                short(f[j]),
                short(t),
                short(lo[j]),
                short(hi[j])
            );
            mark(&chart, (t, f[j]), text)
        }));
        chart
            .draw_series(LineSeries::new(
                steps(&x, &pick(&c.fraction), x_hi),
                col.stroke_width(2),
            ))
            .map_err(err)?
            .label(c.configuration.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_hold_each_value_to_the_next_threshold() {
        assert_eq!(
            steps(&[1.0, 3.0], &[0.5, 1.0], 9.0),
            vec![(1.0, 0.5), (3.0, 0.5), (3.0, 1.0), (9.0, 1.0)]
        );
    }
}
