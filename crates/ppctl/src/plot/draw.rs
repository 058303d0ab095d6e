//! The layout: panels in a grid under the title, each with its mesh, lines, legend and inset.

use super::axes::{fit_y, nondegenerate, tick_format};
use super::clip::{clip_polyline, clip_rect};
use super::figure::{Corner, Dash, Figure, Inset, Panel, Style};
use super::FAMILY;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Most tick labels per axis of a panel, and of an inset.
const MAIN_TICKS: usize = 8;
const INSET_TICKS: usize = 5;

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font())
}

pub(super) fn draw_figure<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = match &fig.title {
        Some(title) => root.titled(title, font(26.0))?,
        None => root.clone(),
    };
    for (panel, area) in fig.panels.iter().zip(body.split_evenly(fig.layout)) {
        draw_panel(panel, &area)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(panel: &Panel, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    let (xr, yr) = (panel.x_bounds(), panel.y_bounds());
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, font(20.0))
        .margin_top(6)
        .margin_bottom(8)
        .margin_left(12)
        .margin_right(24)
        .x_label_area_size(52)
        .y_label_area_size(78)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    let descriptions = (panel.x_label.as_str(), panel.y_label.as_str());
    let light = BLACK.mix(0.04);
    draw_mesh(
        &mut chart,
        (xr, yr),
        MAIN_TICKS,
        15.0,
        light,
        Some(descriptions),
    )?;

    // Legend entries are attached to empty series so that a line with no visible sample
    // still appears in the legend.
    for (label, style) in panel
        .series
        .iter()
        .map(|s| (&s.label, s.style))
        .chain(panel.vlines.iter().map(|v| (&v.label, v.style)))
    {
        if panel.legend.is_some() && !label.is_empty() {
            let shape = style.shape();
            let pieces = legend_pieces(style.dash);
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    let piece = |i: usize| {
                        let (a, b) = pieces[i];
                        PathElement::new(vec![(a, 0), (b, 0)], shape)
                    };
                    EmptyElement::at((x, y)) + piece(0) + piece(1) + piece(2) + piece(3)
                });
        }
    }
    draw_lines(&mut chart, panel, xr, yr)?;

    if let Some(inset) = &panel.inset {
        let iy = inset_y_bounds(panel, inset);
        // Outline of the zoomed window on the main chart.
        let window = clip_rect(inset.x_range, iy, xr, yr);
        if let Some(((x0, x1), (y0, y1))) = window {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x1, y1)],
                BLACK.mix(0.5).stroke_width(1),
            )))?;
        }
        let (px, py) = chart.plotting_area().get_pixel_range();
        draw_inset(panel, inset, iy, area, (px, py))?;
    }

    if let Some(corner) = panel.legend {
        let position = match corner {
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
        };
        chart
            .configure_series_labels()
            .position(position)
            .margin(10)
            .legend_area_size(34)
            .label_font(font(16.0))
            .background_style(WHITE.mix(0.92))
            .border_style(BLACK.mix(0.6))
            .draw()?;
    }
    Ok(())
}

type Chart<'c, DB> = ChartContext<
    'c,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Grid lines and tick labels over the window `xr` × `yr`: at most `ticks` labels an axis in
/// `size`-point text, minor lines in `light`, and the axis descriptions when given.
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    (xr, yr): ((f64, f64), (f64, f64)),
    ticks: usize,
    size: f64,
    light: RGBAColor,
    descriptions: Option<(&str, &str)>,
) -> DrawResult<DB> {
    let (x_fmt, y_fmt) = (tick_format(xr, ticks), tick_format(yr, ticks));
    let mut mesh = chart.configure_mesh();
    mesh.label_style(font(size))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(light)
        .x_labels(ticks)
        .y_labels(ticks)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt);
    if let Some((x, y)) = descriptions {
        mesh.x_desc(x).y_desc(y).axis_desc_style(font(18.0));
    }
    mesh.draw()
}

/// Draws the series and vertical lines of `panel`, clipped to the window `xr` × `yr`.
fn draw_lines<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    panel: &Panel,
    xr: (f64, f64),
    yr: (f64, f64),
) -> DrawResult<DB> {
    for s in &panel.series {
        for run in clip_polyline(&s.x, &s.y, xr, yr) {
            draw_run(chart, run, s.style)?;
        }
    }
    for v in &panel.vlines {
        if v.x.is_finite() && xr.0 <= v.x && v.x <= xr.1 {
            draw_run(chart, vec![(v.x, yr.0), (v.x, yr.1)], v.style)?;
        }
    }
    Ok(())
}

fn draw_run<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    run: Vec<(f64, f64)>,
    style: Style,
) -> DrawResult<DB> {
    let shape = style.shape();
    match style.dash {
        // A thick polyline's joins have no miter limit in the bitmap backend: a chattering
        // signal's sharp turns would shoot spikes far outside the chart. Separate segments
        // have no joins.
        Dash::Solid if style.width > 1 => chart.draw_series(
            run.windows(2)
                .map(|w| PathElement::new(vec![w[0], w[1]], shape)),
        )?,
        Dash::Solid => chart.draw_series(LineSeries::new(run, shape))?,
        Dash::Dashed => chart.draw_series(DashedLineSeries::new(run, 8, 5, shape))?,
        Dash::Dotted => chart.draw_series(DashedLineSeries::new(run, 2, 4, shape))?,
    };
    Ok(())
}

/// Four horizontal pieces (pixel offsets) that draw a 24 px legend sample of `dash`.
fn legend_pieces(dash: Dash) -> [(i32, i32); 4] {
    match dash {
        Dash::Solid => [(0, 6), (6, 12), (12, 18), (18, 24)],
        Dash::Dashed => [(0, 8), (13, 24), (13, 24), (13, 24)],
        Dash::Dotted => [(0, 2), (7, 9), (14, 16), (21, 23)],
    }
}

fn inset_y_bounds(panel: &Panel, inset: &Inset) -> (f64, f64) {
    inset.y_range.unwrap_or_else(|| {
        let (lo, hi) = fit_y(&panel.series, inset.x_range);
        let span = hi - lo;
        (lo - 0.08 * span, hi + 0.08 * span)
    })
}

/// Draws `inset` in the plotting area whose backend pixel ranges are `(px, py)`.
fn draw_inset<DB: DrawingBackend>(
    panel: &Panel,
    inset: &Inset,
    yr: (f64, f64),
    area: &DrawingArea<DB, Shift>,
    (px, py): (std::ops::Range<i32>, std::ops::Range<i32>),
) -> DrawResult<DB> {
    let xr = nondegenerate(inset.x_range);
    let yr = nondegenerate(yr);
    let ((l, r), (t, b)) = inset.place;
    let frac = |v: f64| v.clamp(0.0, 1.0);
    let (w, h) = (f64::from(px.end - px.start), f64::from(py.end - py.start));
    let base = area.get_base_pixel();
    let x0 = px.start - base.0 + (frac(l) * w) as i32;
    let x1 = px.start - base.0 + (frac(r) * w) as i32;
    let y0 = py.start - base.1 + (frac(t) * h) as i32;
    let y1 = py.start - base.1 + (frac(b) * h) as i32;
    if x1 - x0 < 80 || y1 - y0 < 60 {
        return Ok(()); // too small to be readable
    }
    let sub = area
        .clone()
        .shrink((x0, y0), ((x1 - x0) as u32, (y1 - y0) as u32));
    sub.fill(&WHITE)?;
    let (sw, sh) = sub.dim_in_pixel();
    sub.draw(&Rectangle::new(
        [(0, 0), (sw as i32 - 1, sh as i32 - 1)],
        BLACK.mix(0.7).stroke_width(1),
    ))?;
    let mut builder = ChartBuilder::on(&sub);
    if !inset.title.is_empty() {
        builder.caption(&inset.title, font(14.0));
    }
    let mut chart = builder
        .margin(6)
        .margin_right(12)
        .x_label_area_size(24)
        .y_label_area_size(54)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    draw_mesh(&mut chart, (xr, yr), INSET_TICKS, 12.0, TRANSPARENT, None)?;
    draw_lines(&mut chart, panel, xr, yr)
}
