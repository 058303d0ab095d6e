//! Line plots written as SVG and PNG (with an embedded font).
//!
//! A [`Figure`] is a grid of [`Panel`]s, each a set of [`Series`] (polylines) with optional
//! vertical markers ([`VLine`]) and an optional zoom [`Inset`]. [`save`] writes `stem.svg` and
//! `stem.png` atomically: each is written under a temporary name in the same directory and
//! renamed when complete.
//!
//! Text in PNGs is drawn with the Ubuntu Light font compiled into the binary, so no system
//! font is needed. Non-finite samples break a line instead of failing the plot, and lines
//! are clipped to the axis ranges (plotters would otherwise pile out-of-range points up on
//! the border).

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use anyhow::{anyhow, bail, Context};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixel width of every figure.
pub const WIDTH: u32 = 1200;
/// Pixel height of one row of panels.
pub const ROW_HEIGHT: u32 = 500;

/// Most tick labels per axis of a panel, and of an inset.
const MAIN_TICKS: usize = 8;
const INSET_TICKS: usize = 5;

/// Font family registered with the embedded font; every text element uses it.
const FAMILY: &str = "sans-serif";

/// Line colours, indexed by [`Style::color`] (modulo the length).
const PALETTE: [RGBColor; 7] = [
    RGBColor(31, 119, 180),  // blue
    RGBColor(214, 39, 40),   // red
    RGBColor(44, 160, 44),   // green
    RGBColor(255, 127, 14),  // orange
    RGBColor(148, 103, 189), // purple
    RGBColor(0, 0, 0),       // black
    RGBColor(120, 120, 120), // grey
];

/// Palette indices for [`Style::color`].
pub mod palette {
    /// Blue.
    pub const BLUE: usize = 0;
    /// Red.
    pub const RED: usize = 1;
    /// Green.
    pub const GREEN: usize = 2;
    /// Orange.
    #[allow(dead_code, reason = "palette entry for runs with more series")]
    pub const ORANGE: usize = 3;
    /// Purple.
    #[allow(dead_code, reason = "palette entry for runs with more series")]
    pub const PURPLE: usize = 4;
    /// Black.
    #[allow(dead_code, reason = "palette entry for runs with more series")]
    pub const BLACK: usize = 5;
    /// Grey.
    pub const GREY: usize = 6;
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    /// Continuous line.
    Solid,
    /// Long dashes (8 px on, 5 px off).
    Dashed,
    /// Short dots (2 px on, 4 px off).
    Dotted,
}

/// Colour, dash pattern and width of a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Style {
    /// Index into the palette (see [`palette`]).
    pub color: usize,
    /// Dash pattern.
    pub dash: Dash,
    /// Stroke width in pixels.
    pub width: u32,
}

impl Style {
    /// A solid line, 2 px wide.
    pub fn solid(color: usize) -> Self {
        Self {
            color,
            dash: Dash::Solid,
            width: 2,
        }
    }

    /// A dashed line, 2 px wide.
    pub fn dashed(color: usize) -> Self {
        Self {
            dash: Dash::Dashed,
            ..Self::solid(color)
        }
    }

    /// A dotted line, 2 px wide.
    pub fn dotted(color: usize) -> Self {
        Self {
            dash: Dash::Dotted,
            ..Self::solid(color)
        }
    }

    /// The same style with another width.
    pub fn width(self, width: u32) -> Self {
        Self { width, ..self }
    }

    fn shape(&self) -> ShapeStyle {
        ShapeStyle {
            color: PALETTE[self.color % PALETTE.len()].to_rgba(),
            filled: false,
            stroke_width: self.width,
        }
    }
}

/// One polyline: `y` against `x`, sample by sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Series<'a> {
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// Abscissae.
    pub x: Cow<'a, [f64]>,
    /// Ordinates (only the first `min(x.len(), y.len())` pairs are drawn).
    pub y: Cow<'a, [f64]>,
    /// How the line is stroked.
    pub style: Style,
}

impl<'a> Series<'a> {
    /// A series from borrowed or owned samples.
    pub fn new(
        label: impl Into<String>,
        x: impl Into<Cow<'a, [f64]>>,
        y: impl Into<Cow<'a, [f64]>>,
        style: Style,
    ) -> Self {
        Self {
            label: label.into(),
            x: x.into(),
            y: y.into(),
            style,
        }
    }

    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.x.iter().copied().zip(self.y.iter().copied())
    }
}

/// A vertical line across the whole panel, e.g. at the preset time.
#[derive(Debug, Clone, PartialEq)]
pub struct VLine {
    /// Abscissa.
    pub x: f64,
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// How the line is stroked.
    pub style: Style,
}

/// A corner of the plotting area, for the legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(dead_code, reason = "the paper's figures all put the legend top right")]
pub enum Corner {
    /// Top left.
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

/// A small chart drawn inside a panel showing the same series over a smaller window.
#[derive(Debug, Clone, PartialEq)]
pub struct Inset {
    /// Caption above the inset; may be empty.
    pub title: String,
    /// Abscissa window.
    pub x_range: (f64, f64),
    /// Ordinate window; `None` fits the data inside `x_range`.
    pub y_range: Option<(f64, f64)>,
    /// Where the inset sits, as fractions of the plotting area: `(left, right)` from the left
    /// edge and `(top, bottom)` from the top edge, each in `[0, 1]`.
    pub place: ((f64, f64), (f64, f64)),
}

/// One chart: axes, lines, legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel<'a> {
    /// Caption above the chart.
    pub title: String,
    /// Abscissa description.
    pub x_label: String,
    /// Ordinate description.
    pub y_label: String,
    /// Lines, drawn in order (later on top) and listed in the legend in order.
    pub series: Vec<Series<'a>>,
    /// Vertical markers, drawn after the series.
    pub vlines: Vec<VLine>,
    /// Abscissa range; `None` spans the data exactly.
    pub x_range: Option<(f64, f64)>,
    /// Ordinate range; `None` fits the data (within `x_range`) with a 5 % margin.
    pub y_range: Option<(f64, f64)>,
    /// Extra room above the data when `y_range` is automatic, as a fraction of the data span,
    /// so that a legend in an upper corner does not hide lines.
    pub headroom: f64,
    /// Legend position; `None` draws no legend.
    pub legend: Option<Corner>,
    /// Optional zoom inset.
    pub inset: Option<Inset>,
}

impl<'a> Panel<'a> {
    /// An empty panel with a legend in the upper right corner and automatic ranges.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            vlines: Vec::new(),
            x_range: None,
            y_range: None,
            headroom: 0.0,
            legend: Some(Corner::UpperRight),
            inset: None,
        }
    }

    /// Adds a series.
    pub fn with(mut self, series: Series<'a>) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a labelled vertical line.
    pub fn with_vline(mut self, x: f64, label: impl Into<String>, style: Style) -> Self {
        self.vlines.push(VLine {
            x,
            label: label.into(),
            style,
        });
        self
    }

    /// The abscissa range drawn: the given one or the data's.
    pub fn x_bounds(&self) -> (f64, f64) {
        self.x_range.unwrap_or_else(|| {
            let xs = self.series.iter().flat_map(|s| s.points()).map(|p| p.0);
            let xs = xs.chain(self.vlines.iter().map(|v| v.x));
            nondegenerate(finite_extent(xs).unwrap_or((0.0, 1.0)))
        })
    }

    /// The ordinate range drawn: the given one or the data's (within [`Self::x_bounds`]).
    pub fn y_bounds(&self) -> (f64, f64) {
        self.y_range.unwrap_or_else(|| {
            let (lo, hi) = fit_y(&self.series, self.x_bounds());
            let span = hi - lo;
            (
                lo - 0.05 * span,
                hi + (0.05 + self.headroom.max(0.0)) * span,
            )
        })
    }
}

/// A grid of panels under an optional title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure<'a> {
    /// Title above all panels.
    pub title: Option<String>,
    /// Panels, filled row by row.
    pub panels: Vec<Panel<'a>>,
    /// Grid shape `(rows, cols)`.
    pub layout: (usize, usize),
}

impl Figure<'_> {
    /// Pixel size of the figure: [`WIDTH`] × [`ROW_HEIGHT`] per row.
    pub fn size(&self) -> (u32, u32) {
        let rows = u32::try_from(self.layout.0).unwrap_or(u32::MAX);
        (WIDTH, ROW_HEIGHT.saturating_mul(rows))
    }

    fn validate(&self) -> anyhow::Result<()> {
        let (rows, cols) = self.layout;
        if rows == 0 || cols == 0 || rows > 8 || cols > 8 {
            bail!("figure layout {rows}×{cols}: rows and cols must be in 1..=8");
        }
        if self.panels.len() > rows * cols {
            bail!(
                "figure layout {rows}×{cols} has room for {} panels, not {}",
                rows * cols,
                self.panels.len()
            );
        }
        Ok(())
    }
}

/// The two files [`save`] writes for `stem`: `stem.svg` and `stem.png`.
pub fn outputs(stem: &Path) -> [PathBuf; 2] {
    [with_suffix(stem, "svg"), with_suffix(stem, "png")]
}

/// Writes `fig` as `stem.svg` and `stem.png`.
///
/// Both images are rendered in memory first; each file is then written under a temporary
/// name in the same directory and renamed, so a file with the final name is always complete.
pub fn save(fig: &Figure, stem: &Path) -> anyhow::Result<()> {
    let [svg_path, png_path] = outputs(stem);
    let svg = render_svg(fig).with_context(|| format!("drawing {}", svg_path.display()))?;
    let (pixels, size) =
        render_rgb(fig).with_context(|| format!("drawing {}", png_path.display()))?;

    let svg_tmp = TempFile::new(&svg_path)?;
    std::fs::write(&svg_tmp.path, svg).with_context(|| {
        format!(
            "writing {} (as {})",
            svg_path.display(),
            svg_tmp.path.display()
        )
    })?;
    let png_tmp = TempFile::new(&png_path)?;
    write_png(&png_tmp.path, &pixels, size).with_context(|| {
        format!(
            "writing {} (as {})",
            png_path.display(),
            png_tmp.path.display()
        )
    })?;
    svg_tmp.commit()?;
    png_tmp.commit()?;
    Ok(())
}

/// The figure as an SVG document.
pub fn render_svg(fig: &Figure) -> anyhow::Result<String> {
    fig.validate()?;
    register_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
        draw_figure(fig, &root).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(svg)
}

/// The figure rasterised: RGB bytes, row by row, and the pixel size.
pub fn render_rgb(fig: &Figure) -> anyhow::Result<(Vec<u8>, (u32, u32))> {
    fig.validate()?;
    register_font()?;
    let (w, h) = fig.size();
    let mut pixels = vec![255u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        draw_figure(fig, &root).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok((pixels, (w, h)))
}

/// Encodes RGB pixels as PNG at `path` (whose extension must be `png`: the encoder picks the
/// format from it).
fn write_png(path: &Path, pixels: &[u8], (w, h): (u32, u32)) -> anyhow::Result<()> {
    let mut backend = BitMapBackend::new(path, (w, h));
    backend
        .blit_bitmap((0, 0), (w, h), pixels)
        .map_err(|e| anyhow!("{e}"))?;
    backend.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Registers the embedded font under [`FAMILY`], once per process.
fn register_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            FAMILY,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        bail!("the embedded Ubuntu Light font could not be parsed")
    }
}

/// A file being written under a temporary name next to its final `target`; removed on drop
/// unless [`TempFile::commit`] renamed it.
struct TempFile {
    path: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl TempFile {
    fn new(target: &Path) -> anyhow::Result<Self> {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let name = target
            .file_name()
            .and_then(|n| n.to_str())
            .with_context(|| format!("{} has no file name", target.display()))?;
        let ext = target.extension().and_then(|e| e.to_str()).unwrap_or("tmp");
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        // Same directory, so the rename cannot cross file systems; the extension is kept
        // because the PNG encoder picks the format from it.
        let tmp = format!(".{name}.{}-{n}.tmp.{ext}", std::process::id());
        Ok(Self {
            path: target.with_file_name(tmp),
            target: target.to_path_buf(),
            committed: false,
        })
    }

    fn commit(mut self) -> anyhow::Result<()> {
        std::fs::rename(&self.path, &self.target).with_context(|| {
            format!(
                "renaming {} to {}",
                self.path.display(),
                self.target.display()
            )
        })?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: the file may never have been created.
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font())
}

fn draw_figure<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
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
    let (x_fmt, y_fmt) = (tick_format(xr, MAIN_TICKS), tick_format(yr, MAIN_TICKS));
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(font(15.0))
        .axis_desc_style(font(18.0))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .x_labels(MAIN_TICKS)
        .y_labels(MAIN_TICKS)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .draw()?;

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
    let (x_fmt, y_fmt) = (tick_format(xr, INSET_TICKS), tick_format(yr, INSET_TICKS));
    chart
        .configure_mesh()
        .label_style(font(12.0))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .x_labels(INSET_TICKS)
        .y_labels(INSET_TICKS)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .draw()?;
    draw_lines(&mut chart, panel, xr, yr)
}

/// Tick labels for an axis over `range` with at most `ticks` labels: every label with the
/// decimals the finest tick needs (`0.05, 0.10`; `10, 20`), and `0` rather than `-0.0`.
fn tick_format(range: (f64, f64), ticks: usize) -> impl Fn(&f64) -> String {
    // The same key points the mesh will label.
    let coord: RangedCoordf64 = (range.0..range.1).into();
    let decimals = coord
        .key_points(ticks)
        .into_iter()
        .map(decimals_needed)
        .max()
        .unwrap_or(0);
    move |&v| {
        let s = format!("{v:.decimals$}");
        match s.strip_prefix('-') {
            Some(abs) if abs.chars().all(|c| c == '0' || c == '.') => abs.to_owned(),
            _ => s,
        }
    }
}

/// Fewest decimals (at most 6) that print `v` exactly, up to rounding noise.
fn decimals_needed(v: f64) -> usize {
    (0..=6)
        .find(|&d| {
            let scaled = v * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0)
        })
        .unwrap_or(6)
}

/// Smallest and largest finite value, if any.
fn finite_extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// The ordinate extent of the finite samples whose abscissa lies in `xr`, widened if flat.
fn fit_y(series: &[Series], xr: (f64, f64)) -> (f64, f64) {
    let ys = series
        .iter()
        .flat_map(|s| s.points())
        .filter(|&(x, _)| xr.0 <= x && x <= xr.1)
        .map(|p| p.1);
    nondegenerate(finite_extent(ys).unwrap_or((0.0, 1.0)))
}

/// Widens an empty or inverted range so that a chart can be built on it.
fn nondegenerate((lo, hi): (f64, f64)) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo > 1e-12 * scale && hi > lo {
        (lo, hi)
    } else {
        let d = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        let mid = 0.5 * (lo + hi);
        (mid - d, mid + d)
    }
}

/// The intersection of two windows, if not empty.
fn clip_rect(
    ax: (f64, f64),
    ay: (f64, f64),
    bx: (f64, f64),
    by: (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let x = (ax.0.max(bx.0), ax.1.min(bx.1));
    let y = (ay.0.max(by.0), ay.1.min(by.1));
    (x.0 < x.1 && y.0 < y.1).then_some((x, y))
}

/// Splits the polyline through `(x[i], y[i])` into runs lying inside `xr` × `yr`: a run ends
/// where the line leaves the window or meets a non-finite sample.
pub fn clip_polyline(x: &[f64], y: &[f64], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut flush = |run: &mut Vec<(f64, f64)>| {
        if run.len() >= 2 {
            runs.push(std::mem::take(run));
        } else {
            run.clear();
        }
    };
    let points: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        match clip_segment(a, b, xr, yr) {
            None => flush(&mut run),
            Some((t0, t1)) => {
                let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                if t0 > 0.0 || run.is_empty() {
                    flush(&mut run);
                    run.push(if t0 > 0.0 { at(t0) } else { a });
                }
                run.push(if t1 < 1.0 { at(t1) } else { b });
                if t1 < 1.0 {
                    flush(&mut run);
                }
            }
        }
    }
    flush(&mut run);
    runs
}

/// Liang–Barsky: the parameter interval `[t0, t1]` of the segment `a → b` inside the window,
/// or `None` if it misses the window or has a non-finite end.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    if !(a.0.is_finite() && a.1.is_finite() && dx.is_finite() && dy.is_finite()) {
        return None;
    }
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - xr.0),
        (dx, xr.1 - a.0),
        (-dy, a.1 - yr.0),
        (dy, yr.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                if r > t1 {
                    return None;
                }
                t0 = t0.max(r);
            } else {
                if r < t0 {
                    return None;
                }
                t1 = t1.min(r);
            }
        }
    }
    Some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch_dir(name: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "ppctl-plot-{name}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn small_figure() -> Figure<'static> {
        let t: Vec<f64> = (0..=300).map(|i| f64::from(i) * 0.01).collect();
        let mut e: Vec<f64> = t
            .iter()
            .map(|t| 2.0 * (-t).exp() * (5.0 * t).cos())
            .collect();
        e[100] = f64::NAN; // must break the line, not the plot
        e[101] = f64::INFINITY;
        let up: Vec<f64> = t.iter().map(|t| 0.1 + 2.0 * (-t).exp()).collect();
        let panel_a = Panel {
            inset: Some(Inset {
                title: "zoom".into(),
                x_range: (2.0, 3.0),
                y_range: None,
                place: ((0.5, 0.95), (0.35, 0.8)),
            }),
            ..Panel::new("(a) error ξ", "t (s)", "e(t) μ")
                .with(Series::new(
                    "e(t)",
                    t.clone(),
                    e,
                    Style::solid(palette::BLUE),
                ))
                .with(Series::new(
                    "upper σ",
                    t.clone(),
                    up,
                    Style::dashed(palette::RED),
                ))
                .with_vline(1.5, "t_s", Style::dotted(palette::GREY))
        };
        let panel_b = Panel {
            y_range: Some((-1.0, 1.0)),
            ..Panel::new("(b) sine", "t (s)", "y").with(Series::new(
                "sin",
                t.clone(),
                t.iter().map(|t| (3.0 * t).sin()).collect::<Vec<_>>(),
                Style::solid(palette::GREEN),
            ))
        };
        Figure {
            title: Some("Test figure".into()),
            panels: vec![panel_a, panel_b],
            layout: (1, 2),
        }
    }

    /// Width and height from the IHDR chunk, after checking the PNG signature.
    fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&bytes[12..16], b"IHDR");
        let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
        (be(16), be(20))
    }

    #[test]
    fn save_writes_both_files_and_no_temporaries() {
        let dir = scratch_dir("save");
        let stem = dir.join("small");
        let fig = small_figure();
        save(&fig, &stem).unwrap();

        let svg = std::fs::read_to_string(dir.join("small.svg")).unwrap();
        for text in [
            "t (s)",
            "e(t) μ",
            "upper σ",
            "(a) error ξ",
            "Test figure",
            "zoom",
        ] {
            assert!(svg.contains(text), "SVG lacks {text:?}");
        }

        let png = std::fs::read(dir.join("small.png")).unwrap();
        assert_eq!(png_size(&png), (WIDTH, ROW_HEIGHT));

        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["small.png", "small.svg"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn raster_is_not_blank_and_has_coloured_lines() {
        let fig = small_figure();
        let (pixels, (w, h)) = render_rgb(&fig).unwrap();
        assert_eq!(pixels.len(), 3 * (w * h) as usize);
        let white = pixels.chunks(3).filter(|p| p == &[255, 255, 255]).count();
        let total = (w * h) as usize;
        assert!(
            white < total * 99 / 100,
            "almost blank: {white} of {total} white"
        );
        assert!(white > total / 2, "mostly ink: {white} of {total} white");
        // Some pixels of the blue series and of the dark text.
        let blue = PALETTE[palette::BLUE];
        assert!(pixels.chunks(3).any(|p| p == [blue.0, blue.1, blue.2]));
        assert!(pixels.chunks(3).any(|p| p.iter().all(|&c| c < 60)));
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_file() {
        let scratch = scratch_dir("missing");
        let dir = scratch.join("does-not-exist");
        let stem = dir.join("fig");
        let err = save(&small_figure(), &stem).unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains(&dir.join("fig.svg").display().to_string()),
            "{msg}"
        );
        std::fs::remove_dir_all(&scratch).unwrap();
    }

    #[test]
    fn bad_layout_is_refused() {
        let mut fig = small_figure();
        fig.layout = (1, 1);
        let msg = format!("{:#}", render_svg(&fig).unwrap_err());
        assert!(msg.contains("room for 1 panels, not 2"), "{msg}");
    }

    #[test]
    fn all_non_finite_data_still_plots() {
        let nan = vec![f64::NAN; 10];
        let fig = Figure {
            title: None,
            panels: vec![Panel::new("empty", "x", "y").with(Series::new(
                "nan",
                nan.clone(),
                nan,
                Style::solid(0),
            ))],
            layout: (1, 1),
        };
        assert!(render_svg(&fig).unwrap().contains("nan"));
        render_rgb(&fig).unwrap();
    }

    #[test]
    fn auto_ranges_fit_the_finite_data() {
        let panel = Panel::new("p", "x", "y").with(Series::new(
            "s",
            vec![0.0, 1.0, 2.0, 3.0],
            vec![1.0, f64::NAN, 3.0, f64::NEG_INFINITY],
            Style::solid(0),
        ));
        assert_eq!(panel.x_bounds(), (0.0, 3.0));
        let (lo, hi) = panel.y_bounds();
        assert!(
            (lo - 0.9).abs() < 1e-12 && (hi - 3.1).abs() < 1e-12,
            "{lo} {hi}"
        );
        let flat = Panel::new("p", "x", "y").with(Series::new(
            "s",
            vec![0.0, 1.0],
            vec![2.0, 2.0],
            Style::solid(0),
        ));
        let (lo, hi) = flat.y_bounds();
        assert!(lo < 2.0 && hi > 2.0);
    }

    #[test]
    fn tick_labels_share_their_decimals() {
        let f = tick_format((-0.1, 0.1), 5);
        assert_eq!(f(&0.05), "0.05");
        assert_eq!(f(&0.1), "0.10");
        assert_eq!(f(&-1e-17), "0.00");
        let f = tick_format((0.0, 30.0), 8);
        assert_eq!(f(&10.0), "10");
        assert_eq!(f(&-0.0), "0");
        let f = tick_format((-0.37, 6.8), 8);
        assert_eq!(f(&2.0), "2");
    }

    #[test]
    fn clipping_splits_at_window_edges_and_non_finite_samples() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [0.0, 0.5, 2.0, 0.5, f64::NAN, 0.5];
        let runs = clip_polyline(&x, &y, (0.0, 5.0), (0.0, 1.0));
        // 0 → 1 → exit at y = 1 between x = 1 and 2; re-enter between 2 and 3; NaN ends it.
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0][0], (0.0, 0.0));
        assert_eq!(runs[0][1], (1.0, 0.5));
        let exit = runs[0][2];
        assert!((exit.1 - 1.0).abs() < 1e-12 && (exit.0 - 1.0 / 3.0 - 1.0).abs() < 1e-12);
        let entry = runs[1][0];
        assert!((entry.1 - 1.0).abs() < 1e-12 && (entry.0 - 2.0 - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(*runs[1].last().unwrap(), (3.0, 0.5));
        for run in &runs {
            for &(px, py) in run {
                assert!((0.0..=5.0).contains(&px) && (0.0..=1.0).contains(&py));
            }
        }
        // A segment crossing the whole window with both ends outside.
        let runs = clip_polyline(&[-1.0, 2.0], &[0.5, 0.5], (0.0, 1.0), (0.0, 1.0));
        assert_eq!(runs, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
    }
}
