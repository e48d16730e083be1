//! SVG figures with plotters' SVG backend only: no bitmap backend and no system fonts (text is
//! SVG `<text>`). Axis labels, units and a legend on every figure; 760 px wide, README width.
//! Each function returns the SVG text, which the caller writes atomically.

use crate::error::Error;
use crate::figures::marks::{frontier_text, mark, short, Mark, Marked};
use crate::figures::{CurveFigure, EventsFigure, EventsPoint, FrontierFigure};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

pub(super) const WIDTH: u32 = 760;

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

pub(super) fn colour(i: usize) -> RGBColor {
    COLOURS[i % COLOURS.len()]
}

pub(super) type PlotResult = Result<(), String>;

/// A tick label: plain decimals from 0.001 to 10^4, else `1e-6` style.
pub(super) fn tick(v: &f64) -> String {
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

/// `v`, or 0 when it is a rounding residue of 0 on an axis spanning `span` (a tick at
/// `-2e-16` reads 0).
pub(super) fn snap(v: f64, span: f64) -> f64 {
    if v.abs() < 1e-9 * span {
        0.0
    } else {
        v
    }
}

/// Width of the legend column to the right of the curves, outside the data.
const LEGEND_WIDTH: u32 = 200;

pub(super) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A drawing area of an SVG figure.
pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// The SVG of a [`titled`] figure `height` pixels high whose body `draw` draws, with the marks
/// it records; a failure to draw is a failure of the machine.
pub(super) fn drawn(
    height: u32,
    title: &str,
    draw: impl FnOnce(&Area<'_>, &mut Vec<Mark>) -> PlotResult,
) -> Result<Marked, Error> {
    let (mut svg, mut marks) = (String::new(), Vec::new());
    titled(&mut svg, height, title)
        .and_then(|body| {
            draw(&body, &mut marks)?;
            body.present().map_err(err)
        })
        .map_err(|e| Error::Runtime(format!("cannot draw: {e}")))?;
    Ok(Marked { svg, marks })
}

/// Axes with the figures' tick labels (`tick` on both), described by `x` and `y`.
pub(super) fn axes<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    x: &str,
    y: &str,
) -> PlotResult
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x)
        .y_desc(y)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)
}

/// A chart of the figures over the coordinates `X` by `Y`, drawing into an SVG.
pub(super) type Chart<'a, 'b, X, Y> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<<X as AsRangedCoord>::CoordDescType, <Y as AsRangedCoord>::CoordDescType>,
>;

/// The chart of `area` over `x` and `y` with the figures' margin and label areas (36 pixels
/// under the x axis, 64 beside the y axis).
pub(super) fn chart_on<'a, 'b, X: AsRangedCoord, Y: AsRangedCoord>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    x: X,
    y: Y,
) -> Result<Chart<'a, 'b, X, Y>, String> {
    ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(x, y)
        .map_err(err)
}

/// The points `(k · scale, v)` of the values `v(k)` a curve can draw: finite ones, and on a
/// logarithmic axis (`log_y`) positive ones.
fn drawable(
    values: &[f64],
    scale: f64,
    log_y: bool,
) -> impl DoubleEndedIterator<Item = (f64, f64)> + '_ {
    values
        .iter()
        .enumerate()
        .filter(move |(_, v)| v.is_finite() && (!log_y || **v > 0.0))
        .map(move |(k, v)| (k as f64 * scale, *v))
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
/// η), the median of each β as a line and its interquartile range shaded, the legend in a
/// column of its own. `dt` converts steps to seconds on the x axis when given; `log_y` uses a
/// logarithmic y axis.
pub fn curves(
    fig: &CurveFigure,
    title: &str,
    y_labels: &[&str],
    dt: Option<f64>,
    log_y: bool,
) -> Result<String, Error> {
    let panels = fig.curves.first().map_or(1, |c| c.bands.len()).max(1);
    let height = 80 + 260 * panels as u32;
    drawn(height, title, |body, _| {
        draw_curves(body, fig, panels, y_labels, dt, log_y)
    })
    .map(|m| m.svg)
}

/// The first band of every curve as small multiples: one panel per β (two columns, a shared
/// y axis), each with its median and interquartile range and, for reference, the first
/// curve's median dashed. For figures whose bands would hide each other on one axis.
pub fn small_multiples(
    fig: &CurveFigure,
    title: &str,
    y_label: &str,
    dt: Option<f64>,
    log_y: bool,
) -> Result<String, Error> {
    let rows = fig.curves.len().max(1).div_ceil(2);
    let height = 60 + 210 * rows as u32;
    drawn(height, title, |body, _| {
        draw_small_multiples(body, fig, rows, y_label, dt, log_y)
    })
    .map(|m| m.svg)
}

fn draw_small_multiples(
    body: &Area<'_>,
    fig: &CurveFigure,
    rows: usize,
    y_label: &str,
    dt: Option<f64>,
    log_y: bool,
) -> PlotResult {
    let areas = body.split_evenly((rows, 2));
    let scale = dt.unwrap_or(1.0);
    let x_label = if dt.is_some() { "time (s)" } else { "step k" };
    let len = fig
        .curves
        .iter()
        .map(|c| c.bands.first().map_or(0, |b| b.median.len()))
        .max()
        .unwrap_or(1)
        .max(2);
    let ys = fig.curves.iter().flat_map(|c| {
        c.bands
            .first()
            .into_iter()
            .flat_map(|b| b.q25.iter().chain(&b.q75).chain(&b.median).copied())
    });
    let (lo, hi) = range(ys, log_y);
    let x_max = (len - 1) as f64 * scale;
    for (i, (c, area)) in fig.curves.iter().zip(areas.iter()).enumerate() {
        let col = colour(i);
        let mut builder = ChartBuilder::on(area);
        builder
            .caption(
                if i == 0 {
                    label(c)
                } else {
                    format!("{} (dashed: β = {})", label(c), fig.curves[0].beta)
                },
                ("sans-serif", 13),
            )
            .margin(6)
            .x_label_area_size(32)
            .y_label_area_size(56);
        // One β per panel: the reference (the first curve's median) and this curve's band.
        let one = CurveFigure {
            curves: vec![c.clone()],
            ..fig.clone()
        };
        let reference: Vec<(f64, f64)> = fig
            .curves
            .first()
            .and_then(|r| r.bands.first())
            .map(|b| drawable(&b.median, scale, log_y).collect())
            .unwrap_or_default();
        macro_rules! draw {
            ($chart:expr, $span:expr) => {{
                let mut chart = $chart;
                let span: Option<f64> = $span;
                let y_tick = |v: &f64| tick(&span.map_or(*v, |s| snap(*v, s)));
                chart
                    .configure_mesh()
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .x_label_formatter(&tick)
                    .y_label_formatter(&y_tick)
                    .x_labels(6)
                    .y_labels(6)
                    .draw()
                    .map_err(err)?;
                if i > 0 && reference.len() > 1 {
                    chart
                        .draw_series(DashedLineSeries::new(
                            reference.clone(),
                            5,
                            4,
                            colour(0).mix(0.6).stroke_width(1),
                        ))
                        .map_err(err)?;
                }
                draw_coloured(&mut chart, &one, 0, scale, log_y, &|_| col, 0.15)?;
            }};
        }
        if log_y {
            draw!(
                builder
                    .build_cartesian_2d(0f64..x_max, (lo..hi).log_scale())
                    .map_err(err)?,
                None
            );
        } else {
            draw!(
                builder
                    .build_cartesian_2d(0f64..x_max, lo..hi)
                    .map_err(err)?,
                Some(hi - lo)
            );
        }
    }
    Ok(())
}

fn draw_curves(
    body: &Area<'_>,
    fig: &CurveFigure,
    panels: usize,
    y_labels: &[&str],
    dt: Option<f64>,
    log_y: bool,
) -> PlotResult {
    // The legend has a column of its own, so that it never hides a curve.
    let (body, key) = body.split_horizontally(WIDTH - LEGEND_WIDTH);
    curve_legend(&key, fig)?;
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
            panel(&mut chart, fig, p, scale, None, x_label, y_label)?;
        } else {
            let mut chart = builder
                .build_cartesian_2d(0f64..x_max, lo..hi)
                .map_err(err)?;
            panel(&mut chart, fig, p, scale, Some(hi - lo), x_label, y_label)?;
        }
    }
    Ok(())
}

/// The mesh and the bands of panel `p`, on a chart of either y scale: `y_span` is the span
/// of a linear y axis (its ticks snap to 0), `None` for a logarithmic one.
fn panel<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    fig: &CurveFigure,
    p: usize,
    scale: f64,
    y_span: Option<f64>,
    x_label: &str,
    y_label: &str,
) -> PlotResult
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let y_tick = |v: &f64| tick(&y_span.map_or(*v, |span| snap(*v, span)));
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&y_tick)
        .draw()
        .map_err(err)?;
    draw_bands(chart, fig, p, scale, y_span.is_none())
}

/// The legend of a curve figure, in its own column: one line per β, in the curve's colour.
fn curve_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &CurveFigure,
) -> PlotResult {
    let font = ("sans-serif", 12).into_font().color(&BLACK);
    area.draw(&Text::new("median, quartiles", (8, 12), font.clone()))
        .map_err(err)?;
    for (i, c) in fig.curves.iter().enumerate() {
        let y = 34 + 20 * i as i32;
        let col = colour(i);
        area.draw(&Rectangle::new(
            [(8, y - 6), (30, y + 6)],
            col.mix(BAND_OPACITY).filled(),
        ))
        .map_err(err)?;
        area.draw(&PathElement::new(
            vec![(8, y), (30, y)],
            col.stroke_width(2),
        ))
        .map_err(err)?;
        area.draw(&Text::new(label(c), (36, y - 6), font.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// Opacity of an interquartile band: light, so that overlapping bands stay readable.
const BAND_OPACITY: f64 = 0.06;

/// The legend label of a curve: its β, and how many of its runs diverged.
fn label(c: &crate::figures::Curves) -> String {
    if c.diverged > 0 {
        format!("β = {} ({} of {} diverged)", c.beta, c.diverged, c.runs)
    } else {
        format!("β = {}", c.beta)
    }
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
    draw_coloured(chart, fig, panel, scale, log_y, &colour, BAND_OPACITY)
}

fn draw_coloured<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    fig: &CurveFigure,
    panel: usize,
    scale: f64,
    log_y: bool,
    colour_of: &dyn Fn(usize) -> RGBColor,
    opacity: f64,
) -> PlotResult
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (i, c) in fig.curves.iter().enumerate() {
        let Some(b) = c.bands.get(panel) else {
            continue;
        };
        let col = colour_of(i);
        let upper: Vec<(f64, f64)> = drawable(&b.q75, scale, log_y).collect();
        let lower: Vec<(f64, f64)> = drawable(&b.q25, scale, log_y).rev().collect();
        let mut poly = upper;
        poly.extend(lower);
        if poly.len() > 2 {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    col.mix(opacity).filled(),
                )))
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(
                drawable(&b.median, scale, log_y),
                col.stroke_width(2),
            ))
            .map_err(err)?;
    }
    Ok(())
}

pub(super) fn legend<'a, DB: DrawingBackend + 'a, X, Y>(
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

/// A white figure `WIDTH × height` drawn into `svg` with `title` across its top 40 pixels;
/// returns the area below the title.
fn titled<'a>(
    svg: &'a mut String,
    height: u32,
    title: &str,
) -> Result<DrawingArea<SVGBackend<'a>, plotters::coord::Shift>, String> {
    let root = SVGBackend::with_string(svg, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, body) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 18)).map_err(err)?;
    Ok(body)
}

/// Learning events versus β (log axis; β = 0 drawn as a dashed line), median and
/// interquartile range over seeds; a second panel with the success rate and its Wilson
/// interval.
pub fn events(fig: &EventsFigure, title: &str) -> Result<String, Error> {
    events_marked(fig, title).map(|m| m.svg)
}

/// [`events`], with a mark per β > 0 (events and success).
pub fn events_marked(fig: &EventsFigure, title: &str) -> Result<Marked, Error> {
    drawn(640, title, |body, marks| draw_events(body, fig, marks))
}

fn draw_events(body: &Area<'_>, fig: &EventsFigure, marks: &mut Vec<Mark>) -> PlotResult {
    let (upper, lower) = body.split_vertically(360);
    let positive: Vec<_> = fig.points.iter().filter(|p| p.beta > 0.0).collect();
    let zero = fig.points.iter().find(|p| p.beta == 0.0);
    let (b_lo, b_hi) = range(positive.iter().map(|p| p.beta), true);
    let beta = (b_lo, b_hi);
    events_panel(&upper, fig, (&positive, zero), beta, marks)?;
    success_panel(&lower, (&positive, zero), beta, marks)
}

/// The points of an events figure at `β > 0`, and the time-driven one (`β = 0`) if any.
type EventsPoints<'p> = (&'p [&'p EventsPoint], Option<&'p EventsPoint>);

/// The upper panel of [`events`]: learning events per run versus β (log-log), the time-driven
/// count dashed.
fn events_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    fig: &EventsFigure,
    (positive, zero): EventsPoints<'_>,
    (b_lo, b_hi): (f64, f64),
    marks: &mut Vec<Mark>,
) -> PlotResult {
    let (e_lo, e_hi) = range(
        fig.points
            .iter()
            .flat_map(|p| [p.events_q25.max(0.5), p.events_q75.max(0.5)]),
        true,
    );
    let mut chart = chart_on(area, (b_lo..b_hi).log_scale(), (e_lo..e_hi).log_scale())?;
    axes(
        &mut chart,
        "β (threshold scale, eq. 25)",
        "learning events per run",
    )?;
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
    marks.extend(positive.iter().map(|p| {
        let text = format!(
            "β = {}: median {} events [{}, {}]",
            p.beta,
            short(p.events_median),
            short(p.events_q25),
            short(p.events_q75)
        );
        mark(&chart, (p.beta, p.events_median.max(e_lo)), text)
    }));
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
    Ok(())
}

/// The lower panel of [`events`]: the success rate versus β with its Wilson interval, the
/// time-driven rate dashed.
fn success_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    (positive, zero): EventsPoints<'_>,
    (b_lo, b_hi): (f64, f64),
    marks: &mut Vec<Mark>,
) -> PlotResult {
    let mut chart = chart_on(area, (b_lo..b_hi).log_scale(), 0f64..1.05f64)?;
    axes(&mut chart, "β", "success rate")?;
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
    marks.extend(positive.iter().map(|p| {
        let (lo, hi) = (short(p.success_ci95[0]), short(p.success_ci95[1]));
        let text = format!(
            "β = {}: {}/{} succeeded [{lo}, {hi}]",
            p.beta, p.successes, p.runs
        );
        mark(
            &chart,
            (p.beta, p.successes as f64 / p.runs.max(1) as f64),
            text,
        )
    }));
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
    Ok(())
}

/// The frontier of trigger rules: success rate with its Wilson interval (or median cost with
/// its interquartile range) versus the figure's budget (updates or training cycles per step)
/// on a log axis, one curve per rule; a point without its budget is left out, and a figure
/// with none ([`FrontierFigure::has_budget`]) is refused.
pub fn frontier(fig: &FrontierFigure, title: &str) -> Result<String, Error> {
    frontier_marked(fig, title).map(|m| m.svg)
}

/// [`frontier`], with a mark per point.
pub fn frontier_marked(fig: &FrontierFigure, title: &str) -> Result<Marked, Error> {
    if !fig.has_budget() {
        return Err(Error::invalid(
            "figure",
            format!(
                "the frontier of {} has no point with {}: its runs did not record them (a \
             results file of schema 2 has no training cycles)",
                fig.plant,
                fig.budget.axis()
            ),
        ));
    }
    drawn(480, title, |body, marks| draw_frontier(body, fig, marks))
}

fn draw_frontier(body: &Area<'_>, fig: &FrontierFigure, marks: &mut Vec<Mark>) -> PlotResult {
    let success = fig.metric == "success";
    let budget = fig.budget;
    let points = || {
        fig.curves
            .iter()
            .flat_map(|c| &c.points)
            .filter(move |p| budget.of(p).is_some())
    };
    let x = |p: &crate::figures::FrontierPoint| budget.of(p).unwrap_or(0.0);
    let (x_lo, x_hi) = range(points().map(x), true);
    let (y_lo, y_hi) = if success {
        (0.0, 1.05)
    } else {
        range(
            points()
                .filter(|p| p.diverged < p.runs)
                .flat_map(|p| [p.cost_q25, p.cost_q75]),
            true,
        )
    };
    let mut chart = chart_on(body, (x_lo..x_hi).log_scale(), y_lo..y_hi)?;
    let y_axis = if success {
        "success rate (Wilson 95 %)"
    } else {
        "cost J, median and quartiles"
    };
    axes(&mut chart, budget.axis(), y_axis)?;
    for (i, c) in fig.curves.iter().enumerate() {
        let col = colour(i);
        let pts: Vec<_> = c
            .points
            .iter()
            .filter(|p| budget.of(p).is_some() && (success || p.diverged < p.runs))
            .collect();
        let y = |p: &crate::figures::FrontierPoint| {
            if success {
                p.successes as f64 / p.runs.max(1) as f64
            } else {
                p.cost_median
            }
        };
        chart
            .draw_series(pts.iter().map(|p| {
                let (lo, hi) = if success {
                    (p.success_ci95[0], p.success_ci95[1])
                } else {
                    (p.cost_q25, p.cost_q75)
                };
                ErrorBar::new_vertical(x(p), lo, y(p), hi, col.stroke_width(1), 6)
            }))
            .map_err(err)?;
        marks.extend(pts.iter().map(|p| {
            mark(
                &chart,
                (x(p), y(p)),
                frontier_text(&c.rule, p, success, budget),
            )
        }));
        let mut line: Vec<(f64, f64)> = pts.iter().map(|p| (x(p), y(p))).collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(line, col.stroke_width(2)))
            .map_err(err)?
            .label(c.rule.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    }
    legend(
        &mut chart,
        if success {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperRight
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_near_zero_read_zero() {
        assert_eq!(tick(&snap(-2.220446049250313e-16, 2.0)), "0");
        assert_eq!(tick(&snap(0.2, 2.0)), "0.2");
        assert_eq!(tick(&snap(1e-12, 1e-6)), "1e-12");
    }
}
