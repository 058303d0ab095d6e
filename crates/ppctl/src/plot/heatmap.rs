//! Heatmaps: a grid of cells coloured by value (viridis, readable in grey print), with a
//! colour bar, crosses on marked cells and, on small grids, each cell's value.

use super::axes::{finite_extent, log_ticks, nondegenerate, number_label, tick_format};
use super::draw::{draw_ticks, font, Chart, DrawResult, Side};
use super::{Drawing, WIDTH};
use anyhow::bail;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Pixel height of a heatmap.
const HEIGHT: u32 = 900;
/// Colour of cells without a value.
const NO_VALUE: RGBColor = RGBColor(200, 200, 200);
/// Most tick labels per axis; more cells get every k-th labelled.
const TICKS: usize = 12;

/// A grid of cells `z[iy][ix]` at the centres `xs[ix]`, `ys[iy]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Title above the chart; a second line, after `\n`, is drawn smaller as its subtitle.
    pub title: String,
    /// Abscissa description.
    pub x_label: String,
    /// Ordinate description.
    pub y_label: String,
    /// What the colour shows (the colour bar's description).
    pub z_label: String,
    /// Cell centres along the abscissa, strictly increasing.
    pub xs: Vec<f64>,
    /// Cell centres along the ordinate, strictly increasing.
    pub ys: Vec<f64>,
    /// Values, one row per ordinate: `z[iy][ix]`; NaN cells are grey.
    pub z: Vec<Vec<f64>>,
    /// Cells to cross out, same shape as `z`.
    pub marked: Vec<Vec<bool>>,
    /// What a cross means, e.g. "funnel left": the legend line under the chart.
    pub mark_label: String,
    /// Logarithmic abscissa (every `xs` positive).
    pub x_log: bool,
    /// Logarithmic ordinate (every `ys` positive).
    pub y_log: bool,
    /// Logarithmic colour scale (every finite `z` positive).
    pub z_log: bool,
    /// Print each cell's value in it.
    pub show_values: bool,
}

impl Drawing for Heatmap {
    fn size(&self) -> (u32, u32) {
        (WIDTH, HEIGHT)
    }

    fn validate(&self) -> anyhow::Result<()> {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        if nx == 0 || ny == 0 {
            bail!("heatmap {nx}×{ny}: both axes need a value");
        }
        for (name, v, log) in [("xs", &self.xs, self.x_log), ("ys", &self.ys, self.y_log)] {
            if v.iter().any(|x| !x.is_finite() || (log && *x <= 0.0)) {
                bail!("heatmap {name} {v:?}: every value must be finite (positive on a log axis)");
            }
            if v.windows(2).any(|w| w[0] >= w[1]) {
                bail!("heatmap {name} {v:?}: values must increase strictly");
            }
        }
        for (name, rows) in [
            ("z", self.z.iter().map(Vec::len).collect::<Vec<_>>()),
            ("marked", self.marked.iter().map(Vec::len).collect()),
        ] {
            if rows.len() != ny || rows.iter().any(|&n| n != nx) {
                bail!("heatmap {name}: rows of lengths {rows:?}, expected {ny} rows of {nx}");
            }
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let body = super::draw::titled(root, &self.title)?;
        let (_, h) = body.dim_in_pixel();
        let (main, foot) = body.split_vertically(h.saturating_sub(44));
        let (w, _) = main.dim_in_pixel();
        let (cells, bar) = main.split_horizontally(w.saturating_sub(220));
        let scale = ColourScale::new(self);
        self.draw_cells(&cells, &scale)?;
        draw_colour_bar(&bar, &scale, &self.z_label)?;
        self.draw_legend(&foot)
    }
}

impl Heatmap {
    fn draw_cells<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        scale: &ColourScale,
    ) -> DrawResult<DB> {
        let (ex, ey) = (edges(&self.xs, self.x_log), edges(&self.ys, self.y_log));
        let (xr, yr) = ((ex[0], ex[ex.len() - 1]), (ey[0], ey[ey.len() - 1]));
        let mut chart = ChartBuilder::on(area)
            .margin_top(10)
            .margin_left(12)
            .margin_right(10)
            .x_label_area_size(60)
            .y_label_area_size(96)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(0)
            .y_labels(0)
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .axis_desc_style(font(18.0))
            .draw()?;
        let cell_px = |i: usize, j: usize| {
            let a = chart.backend_coord(&(ex[i], ey[j]));
            let b = chart.backend_coord(&(ex[i + 1], ey[j + 1]));
            ((b.0 - a.0).abs(), (b.1 - a.1).abs())
        };
        // One text size for all cells, from the median cell; a value that does not fit its
        // cell is left out.
        let mut sizes: Vec<(i32, i32)> = (0..self.xs.len())
            .flat_map(|i| (0..self.ys.len()).map(move |j| (i, j)))
            .map(|(i, j)| cell_px(i, j))
            .collect();
        sizes.sort_unstable_by_key(|&(w, h)| w.min(2 * h));
        let typical = sizes[sizes.len() / 2];
        let text_size = (f64::from(typical.1) * 0.3)
            .min(f64::from(typical.0) * 0.18)
            .clamp(11.0, 20.0);
        let plot = chart.plotting_area();
        for (j, row) in self.z.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                let (x0, x1, y0, y1) = (ex[i], ex[i + 1], ey[j], ey[j + 1]);
                let fill = scale.colour(v);
                plot.draw(&Rectangle::new([(x0, y0), (x1, y1)], fill.filled()))?;
                plot.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.stroke_width(1)))?;
                if self.marked[j][i] {
                    // A white stroke under a black one: the cross shows on dark and light cells.
                    let (dx, dy) = (0.18 * (x1 - x0), 0.18 * (y1 - y0));
                    let diagonals = [
                        [(x0 + dx, y0 + dy), (x1 - dx, y1 - dy)],
                        [(x0 + dx, y1 - dy), (x1 - dx, y0 + dy)],
                    ];
                    for (colour, width) in [(WHITE, 7), (BLACK, 3)] {
                        for d in diagonals {
                            plot.draw(&PathElement::new(d, colour.stroke_width(width)))?;
                        }
                    }
                }
                if self.show_values {
                    let label = if v.is_finite() {
                        number_label(significant(v, 3))
                    } else {
                        "–".into()
                    };
                    let ink = if scale.is_dark(v) { WHITE } else { BLACK };
                    let (tw, th) = area.estimate_text_size(&label, &font(text_size))?;
                    let (cw, ch) = cell_px(i, j);
                    let fits =
                        i64::from(tw) + 4 <= i64::from(cw) && i64::from(th) + 2 <= i64::from(ch);
                    if !fits {
                        continue;
                    }
                    // On a crossed cell the value sits low, clear of the cross's centre.
                    let up = if self.marked[j][i] { 0.2 } else { 0.5 };
                    let at = (0.5 * (x0 + x1), y0 + up * (y1 - y0));
                    let style = font(text_size)
                        .color(&ink)
                        .pos(Pos::new(HPos::Center, VPos::Center));
                    plot.draw(&Text::new(label, at, style))?;
                }
            }
        }
        let centres = |v: &[f64], log: bool| -> Vec<(f64, String)> {
            let stride = v.len().div_ceil(TICKS).max(1);
            v.iter()
                .step_by(stride)
                .map(|&c| (transform(c, log), number_label(c)))
                .collect()
        };
        draw_ticks(
            &chart,
            area,
            Side::Bottom,
            &centres(&self.xs, self.x_log),
            15.0,
            None,
        )?;
        draw_ticks(
            &chart,
            area,
            Side::Left,
            &centres(&self.ys, self.y_log),
            15.0,
            None,
        )
    }

    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let cells = self.xs.len() * self.ys.len();
        let marked = self.marked.iter().flatten().filter(|&&m| m).count();
        let empty = self.z.iter().flatten().filter(|v| !v.is_finite()).count();
        let mut parts = Vec::new();
        if !self.mark_label.is_empty() {
            parts.push(if marked > 0 {
                format!("× {} ({marked} of {cells} cells)", self.mark_label)
            } else {
                format!("{}: no cell", self.mark_label)
            });
        }
        if empty > 0 {
            parts.push(format!("grey: no value ({empty} of {cells} cells)"));
        }
        if self.z_log {
            parts.push("logarithmic colour scale".into());
        }
        let (w, h) = area.dim_in_pixel();
        let style = font(17.0).pos(Pos::new(HPos::Center, VPos::Center));
        let at = (
            i32::try_from(w / 2).unwrap_or(0),
            i32::try_from(h / 2).unwrap_or(0),
        );
        area.draw(&Text::new(parts.join("    "), at, style))
    }
}

/// Maps values to colours: viridis over the finite extent of `z` (of `log10 z` when log).
struct ColourScale {
    log: bool,
    range: (f64, f64),
}

impl ColourScale {
    fn new(map: &Heatmap) -> Self {
        let values = map.z.iter().flatten().map(|&v| transform(v, map.z_log));
        Self {
            log: map.z_log,
            range: nondegenerate(finite_extent(values).unwrap_or((0.0, 1.0))),
        }
    }

    /// Position of `v` on the scale in `[0, 1]`, or `None` without a value.
    fn fraction(&self, v: f64) -> Option<f64> {
        let t = transform(v, self.log);
        t.is_finite()
            .then(|| ((t - self.range.0) / (self.range.1 - self.range.0)).clamp(0.0, 1.0))
    }

    fn colour(&self, v: f64) -> RGBColor {
        self.fraction(v).map_or(NO_VALUE, viridis)
    }

    /// Whether text on the colour of `v` should be white.
    fn is_dark(&self, v: f64) -> bool {
        self.fraction(v).is_some_and(|f| f < 0.55)
    }
}

fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: &ColourScale,
    label: &str,
) -> DrawResult<DB> {
    let (lo, hi) = scale.range;
    let mut chart: Chart<'_, DB> = ChartBuilder::on(area)
        .margin_top(10)
        .margin_bottom(60)
        .margin_left(14)
        .margin_right(16)
        .right_y_label_area_size(124)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let steps = 128;
    let plot = chart.plotting_area();
    for k in 0..steps {
        let f0 = f64::from(k) / f64::from(steps);
        let f1 = f64::from(k + 1) / f64::from(steps);
        let colour = viridis(0.5 * (f0 + f1));
        let (y0, y1) = (lo + f0 * (hi - lo), lo + f1 * (hi - lo));
        plot.draw(&Rectangle::new([(0.0, y0), (1.0, y1)], colour.filled()))?;
    }
    plot.draw(&Rectangle::new([(0.0, lo), (1.0, hi)], BLACK.mix(0.7)))?;
    let ticks = if scale.log {
        log_ticks((lo, hi), 8)
    } else {
        let coord: plotters::coord::types::RangedCoordf64 = (lo..hi).into();
        let format = tick_format((lo, hi), 8);
        coord
            .key_points(8)
            .into_iter()
            .map(|v| (v, format(&v)))
            .collect()
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .x_labels(0)
        .y_labels(0)
        .y_desc(label)
        .axis_desc_style(font(18.0))
        .draw()?;
    draw_ticks(&chart, area, Side::Right, &ticks, 15.0, None)
}

/// The decimal logarithm of `v` when `log` (NaN where not positive), else `v`.
fn transform(v: f64, log: bool) -> f64 {
    match log {
        true if v > 0.0 => v.log10(),
        true => f64::NAN,
        false => v,
    }
}

/// Cell edges around the centres `v` (in log space when `log`): halfway between neighbours,
/// and as far out again at both ends; a lone centre gets a cell of its own width.
fn edges(v: &[f64], log: bool) -> Vec<f64> {
    let t: Vec<f64> = v.iter().map(|&c| transform(c, log)).collect();
    if t.len() == 1 {
        let (lo, hi) = nondegenerate((t[0], t[0]));
        return vec![lo, hi];
    }
    let mut e = Vec::with_capacity(t.len() + 1);
    e.push(t[0] - 0.5 * (t[1] - t[0]));
    e.extend(t.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    let n = t.len();
    e.push(t[n - 1] + 0.5 * (t[n - 1] - t[n - 2]));
    e
}

/// `v` rounded to `digits` significant digits.
fn significant(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// The viridis colour map (matplotlib's default; its lightness rises monotonically, so it
/// reads in grey print) at `f` in `[0, 1]`, interpolated between the anchors plotters'
/// `ViridisRGB` uses (that colour map sits behind a plotters feature this crate leaves off).
pub(super) fn viridis(f: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 8] = [
        (68, 1, 84),
        (70, 50, 127),
        (54, 92, 141),
        (39, 127, 143),
        (31, 162, 136),
        (74, 194, 110),
        (160, 219, 57),
        (254, 232, 37),
    ];
    let x = f.clamp(0.0, 1.0) * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let r = x - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |p: u8, q: u8| ((1.0 - r) * f64::from(p) + r * f64::from(q)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_runs_from_purple_to_yellow_getting_lighter() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(254, 232, 37));
        let luma =
            |c: RGBColor| 0.3 * f64::from(c.0) + 0.59 * f64::from(c.1) + 0.11 * f64::from(c.2);
        let l: Vec<f64> = (0..=20)
            .map(|k| luma(viridis(f64::from(k) / 20.0)))
            .collect();
        assert!(l.windows(2).all(|w| w[0] < w[1]), "{l:?}");
    }

    #[test]
    fn edges_lie_halfway_between_centres() {
        assert_eq!(edges(&[1.0, 2.0, 4.0], false), [0.5, 1.5, 3.0, 5.0]);
        let e = edges(&[1.0, 10.0, 100.0], true);
        assert!(e
            .iter()
            .zip([-0.5, 0.5, 1.5, 2.5])
            .all(|(a, b)| (a - b).abs() < 1e-12));
        let lone = edges(&[3.0], false);
        assert!(lone[0] < 3.0 && 3.0 < lone[1]);
    }

    #[test]
    fn values_round_to_significant_digits() {
        assert_eq!(significant(0.012345, 3), 0.0123);
        assert_eq!(significant(98765.0, 3), 98800.0);
        assert_eq!(significant(0.0, 3), 0.0);
    }
}
