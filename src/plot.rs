//! SVG figures with plotters' SVG backend only: no bitmap backend and no system fonts (text is
//! SVG `<text>`). Axis labels, units and a legend on every figure; 760 px wide, README width.
//! Each function returns the SVG text, which the caller writes atomically.

use crate::figures::{CurveFigure, EventsFigure};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;

const WIDTH: u32 = 760;

/// Distinct colours for up to eight series (then they repeat).
const COLOURS: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
];

fn colour(i: usize) -> RGBColor {
    COLOURS[i % COLOURS.len()]
}

type PlotResult = Result<(), String>;

/// A tick label: plain decimals from 0.001 to 10^4, else `1e-6` style.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (1e-6, 1.0) } else { (-1.0, 1.0) };
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else if hi - lo < 1e-12 {
        (lo - 1.0, hi + 1.0)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// A figure of curves over steps: one panel per band of the curves (a state component, or
/// η), the median of each β as a line and its interquartile range shaded. `dt` converts steps
/// to seconds on the x axis when given; `log_y` uses a logarithmic y axis.
pub fn curves(
    fig: &CurveFigure,
    title: &str,
    y_labels: &[&str],
    dt: Option<f64>,
    log_y: bool,
) -> Result<String, String> {
    let mut svg = String::new();
    draw_curves(&mut svg, fig, title, y_labels, dt, log_y)?;
    Ok(svg)
}

fn draw_curves(
    svg: &mut String,
    fig: &CurveFigure,
    title: &str,
    y_labels: &[&str],
    dt: Option<f64>,
    log_y: bool,
) -> PlotResult {
    let panels = fig.curves.first().map_or(1, |c| c.bands.len()).max(1);
    let height = 80 + 260 * panels as u32;
    let root = SVGBackend::with_string(svg, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, body) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 18)).map_err(err)?;
    let areas = body.split_evenly((panels, 1));
    let scale = dt.unwrap_or(1.0);
    let x_label = if dt.is_some() { "time (s)" } else { "step k" };
    for (p, area) in areas.iter().enumerate() {
        let len = fig
            .curves
            .iter()
            .map(|c| c.bands.get(p).map_or(0, |b| b.median.len()))
            .max()
            .unwrap_or(1)
            .max(2);
        let ys = fig.curves.iter().flat_map(|c| {
            c.bands
                .get(p)
                .into_iter()
                .flat_map(|b| b.q25.iter().chain(&b.q75).chain(&b.median).copied())
        });
        let (lo, hi) = range(ys, log_y);
        let x_max = (len - 1) as f64 * scale;
        let y_label = y_labels.get(p).copied().unwrap_or("");
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(64);
        if log_y {
            let mut chart = builder
                .build_cartesian_2d(0f64..x_max, (lo..hi).log_scale())
                .map_err(err)?;
            panel(&mut chart, fig, p, scale, true, x_label, y_label)?;
        } else {
            let mut chart = builder
                .build_cartesian_2d(0f64..x_max, lo..hi)
                .map_err(err)?;
            panel(&mut chart, fig, p, scale, false, x_label, y_label)?;
        }
    }
    root.present().map_err(err)
}

/// The mesh, the bands of panel `p` and the legend, on a chart of either y scale.
fn panel<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    fig: &CurveFigure,
    p: usize,
    scale: f64,
    log_y: bool,
    x_label: &str,
    y_label: &str,
) -> PlotResult
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)?;
    draw_bands(chart, fig, p, scale, log_y)?;
    legend(chart, SeriesLabelPosition::UpperRight)
}

fn draw_bands<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    fig: &CurveFigure,
    panel: usize,
    scale: f64,
    log_y: bool,
) -> PlotResult
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let ok = |v: f64| v.is_finite() && (!log_y || v > 0.0);
    for (i, c) in fig.curves.iter().enumerate() {
        let Some(b) = c.bands.get(panel) else {
            continue;
        };
        let col = colour(i);
        let upper: Vec<(f64, f64)> = b
            .q75
            .iter()
            .enumerate()
            .filter(|(_, v)| ok(**v))
            .map(|(k, v)| (k as f64 * scale, *v))
            .collect();
        let lower: Vec<(f64, f64)> = b
            .q25
            .iter()
            .enumerate()
            .filter(|(_, v)| ok(**v))
            .map(|(k, v)| (k as f64 * scale, *v))
            .rev()
            .collect();
        let mut poly = upper;
        poly.extend(lower);
        if poly.len() > 2 {
            chart
                .draw_series(std::iter::once(Polygon::new(poly, col.mix(0.08).filled())))
                .map_err(err)?;
        }
        let label = if c.diverged > 0 {
            format!("β = {} ({} of {} diverged)", c.beta, c.diverged, c.runs)
        } else {
            format!("β = {}", c.beta)
        };
        chart
            .draw_series(LineSeries::new(
                b.median
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| ok(**v))
                    .map(|(k, v)| (k as f64 * scale, *v)),
                col.stroke_width(2),
            ))
            .map_err(err)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    }
    Ok(())
}

fn legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> PlotResult
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(err)
}

/// Learning events versus β (log axis; β = 0 drawn as a dashed line), median and
/// interquartile range over seeds; a second panel with the success rate and its Wilson
/// interval.
pub fn events(fig: &EventsFigure, title: &str) -> Result<String, String> {
    let mut svg = String::new();
    draw_events(&mut svg, fig, title)?;
    Ok(svg)
}

fn draw_events(svg: &mut String, fig: &EventsFigure, title: &str) -> PlotResult {
    let root = SVGBackend::with_string(svg, (WIDTH, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, body) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 18)).map_err(err)?;
    let (upper, lower) = body.split_vertically(360);
    let positive: Vec<_> = fig.points.iter().filter(|p| p.beta > 0.0).collect();
    let zero = fig.points.iter().find(|p| p.beta == 0.0);
    let (b_lo, b_hi) = range(positive.iter().map(|p| p.beta), true);
    let (e_lo, e_hi) = range(
        fig.points
            .iter()
            .flat_map(|p| [p.events_q25.max(0.5), p.events_q75.max(0.5)]),
        true,
    );
    let mut chart = ChartBuilder::on(&upper)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d((b_lo..b_hi).log_scale(), (e_lo..e_hi).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("β (threshold scale, eq. 25)")
        .y_desc("learning events per run")
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)?;
    let col = colour(1);
    chart
        .draw_series(positive.iter().map(|p| {
            ErrorBar::new_vertical(
                p.beta,
                p.events_q25.max(e_lo),
                p.events_median.max(e_lo),
                p.events_q75.max(e_lo),
                col.stroke_width(2),
                8,
            )
        }))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            positive.iter().map(|p| (p.beta, p.events_median.max(e_lo))),
            col.stroke_width(2),
        ))
        .map_err(err)?
        .label("event-driven: median, quartiles over seeds")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    if let Some(z) = zero {
        let black = colour(0);
        chart
            .draw_series(DashedLineSeries::new(
                [(b_lo, z.events_median), (b_hi, z.events_median)],
                6,
                4,
                black.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("time-driven (β = 0): {}", z.events_median))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], black));
    }
    legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    let mut chart = ChartBuilder::on(&lower)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d((b_lo..b_hi).log_scale(), 0f64..1.05f64)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("β")
        .y_desc("success rate")
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)?;
    let green = colour(3);
    chart
        .draw_series(positive.iter().map(|p| {
            let rate = p.successes as f64 / p.runs.max(1) as f64;
            ErrorBar::new_vertical(
                p.beta,
                p.success_ci95[0],
                rate,
                p.success_ci95[1],
                green.stroke_width(2),
                8,
            )
        }))
        .map_err(err)?
        .label("success, Wilson 95 % interval")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], green.stroke_width(2)));
    if let Some(z) = zero {
        let rate = z.successes as f64 / z.runs.max(1) as f64;
        let black = colour(0);
        chart
            .draw_series(DashedLineSeries::new(
                [(b_lo, rate), (b_hi, rate)],
                6,
                4,
                black.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("time-driven: {}/{}", z.successes, z.runs))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], black));
    }
    legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    root.present().map_err(err)
}
