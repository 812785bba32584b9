//! PNG charts of what the paper plots: time responses, phase portraits, frequency
//! responses, fitted curves, hysteresis loops, Pareto fronts.
//!
//! One small description type, [`Chart`], drawn by [`save_png`] (one chart) or
//! [`save_png_grid`] (several panels in one image). Files are written atomically (see
//! [`crate::output`]).
//!
//! The drawing is our own, on an indexed-colour [`Canvas`] (a byte per pixel naming
//! one of a fixed palette: white, 15 greys for anti-aliased text, two grid greys,
//! eight series colours), encoded as an 8-bit palette PNG: a third of the bytes of
//! RGB to draw and compress, and about 4× less time than a general plotting crate
//! took for the same charts (`flipflow lumped`'s time response: 1.3 against 7.4 ms,
//! 51 against 776 KB). Lines are 2 px wide and not anti-aliased; markers are discs of
//! radius 3 px. Ticks fall on 1, 2 or 5 × 10ᵏ (`plot/ticks.rs`). Text uses the DejaVu
//! Sans font shipped in `assets/fonts/`, rasterised once per glyph and size by
//! `ab_glyph` (`plot/text.rs`), so no system font lookup is needed.
//!
//! Cost: a trace of 10⁵ samples is far more points than a chart has pixels. A line
//! whose x only grows (a time history) is drawn through the first, lowest, highest and
//! last point of each pixel column ([`column_envelope`], the M4 reduction of Jugel et
//! al.: the same pixels as the full line); any other line through the points that move
//! at least [`MIN_SEGMENT_PX`] from the last one drawn ([`thin_to_pixels`]).
//!
//! ## References
//! - Jugel, U., Jerzak, Z., Hackenbroich, G., Markl, V., M4: a visualization-oriented
//!   time series data aggregation, Proc. VLDB Endowment 7 (2014) 797.

mod canvas;
mod text;
mod ticks;

use std::io::Write;
use std::path::Path;

pub use canvas::Canvas;
use canvas::{BLACK, MAJOR_GRID, MINOR_GRID, Rect, WHITE};
use text::{Align, Typesetter};
use ticks::Ticks;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// Connected line.
    Line,
    /// Unconnected markers (measured data, Poincaré points, Pareto points).
    Points,
}

/// One curve of a [`Chart`].
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label; empty for no legend entry.
    pub label: String,
    /// (x, y) points in chart units.
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub kind: SeriesKind,
}

impl Series {
    /// A line series.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            kind: SeriesKind::Line,
        }
    }
    /// A marker series.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            kind: SeriesKind::Points,
        }
    }
}

/// A 2-D chart: title, axis labels and series.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title drawn above the plot area.
    pub title: String,
    /// x axis label, with unit.
    pub x_label: String,
    /// y axis label, with unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Pad the x range by 5 % each side, as the y range always is (for charts whose x
    /// is not time, e.g. phase portraits, so a closed curve is not clipped at its ends).
    pub pad_x: bool,
}

impl Chart {
    /// A chart with a title and axis labels and no series yet.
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
            pad_x: false,
        }
    }

    /// This chart with its x range padded like its y range (builder style).
    pub fn with_padded_x(mut self) -> Self {
        self.pad_x = true;
        self
    }

    /// Add a series (builder style).
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
}

/// Errors from drawing a chart.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Writing the file failed.
    #[error("cannot write plot: {0}")]
    Io(#[from] std::io::Error),
    /// The drawing backend failed.
    #[error("cannot draw plot: {0}")]
    Draw(String),
}

/// Panel layout, px: outer margin, the caption's line, the areas of the tick labels
/// and axis descriptions below and left of the plot.
const MARGIN: i32 = 12;
const CAPTION_PX: f32 = 22.0;
const LABEL_PX: f32 = 14.0;
const X_LABEL_AREA: i32 = 42;
const Y_LABEL_AREA: i32 = 70;
const TICK_PX: i32 = 5;

fn bounds(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &chart.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                xr = (xr.0.min(x), xr.1.max(x));
                yr = (yr.0.min(y), yr.1.max(y));
            }
        }
    }
    let pad = |r: (f64, f64), frac: f64| {
        if !r.0.is_finite() {
            return (0.0, 1.0);
        }
        let span = (r.1 - r.0).abs();
        let span = if span > 0.0 { span } else { r.0.abs().max(1.0) };
        (r.0 - frac * span, r.1 + frac * span)
    };
    (pad(xr, if chart.pad_x { 0.05 } else { 0.0 }), pad(yr, 0.05))
}

/// Chart units to pixel centres of the plot rectangle.
struct Mapping {
    plot: Rect,
    x0: f64,
    y1: f64,
    sx: f64,
    sy: f64,
}

impl Mapping {
    fn new(plot: Rect, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Self {
        Self {
            plot,
            x0,
            y1,
            sx: (plot.width() - 1).max(1) as f64 / (x1 - x0),
            sy: (plot.height() - 1).max(1) as f64 / (y1 - y0),
        }
    }
    fn x(&self, x: f64) -> i32 {
        self.plot.x0 + ((x - self.x0) * self.sx).round().clamp(-1e6, 1e6) as i32
    }
    fn y(&self, y: f64) -> i32 {
        self.plot.y0 + ((self.y1 - y) * self.sy).round().clamp(-1e6, 1e6) as i32
    }
}

/// Draw `chart` into the panel rectangle `panel` of `canvas`.
fn draw(canvas: &mut Canvas, text: &mut Typesetter, panel: Rect, chart: &Chart) {
    let ((x0, x1), (y0, y1)) = bounds(chart);
    let caption_h = if chart.title.is_empty() {
        0
    } else {
        CAPTION_PX as i32 + 10
    };
    let plot = Rect {
        x0: panel.x0 + MARGIN + Y_LABEL_AREA,
        y0: panel.y0 + MARGIN + caption_h,
        x1: panel.x1 - MARGIN,
        y1: panel.y1 - MARGIN - X_LABEL_AREA,
    };
    if plot.width() < 10 || plot.height() < 10 {
        return;
    }
    if !chart.title.is_empty() {
        let baseline = panel.y0 + MARGIN + text.ascent(CAPTION_PX);
        let centre = (panel.x0 + panel.x1) / 2;
        text.draw(
            canvas,
            &chart.title,
            CAPTION_PX,
            centre,
            baseline,
            Align::Centre,
        );
    }
    let map = Mapping::new(plot, (x0, x1), (y0, y1));
    let xt = Ticks::new(x0, x1, (plot.width() / 64).clamp(2, 12) as usize);
    let yt = Ticks::new(y0, y1, (plot.height() / 24).clamp(2, 12) as usize);

    // Grid: five light lines per tick step, a darker one at each tick.
    canvas.clip_to(plot);
    for (t, horizontal) in [(&xt, false), (&yt, true)] {
        let minor = t.step / 5.0;
        let px = minor * if horizontal { map.sy } else { map.sx };
        if px >= 4.0 {
            let (lo, hi) = if horizontal { (y0, y1) } else { (x0, x1) };
            for k in (lo / minor).ceil() as i64..=(hi / minor).floor() as i64 {
                let v = k as f64 * minor;
                if horizontal {
                    canvas.hline(plot.x0, plot.x1 - 1, map.y(v), MINOR_GRID);
                } else {
                    canvas.vline(map.x(v), plot.y0, plot.y1 - 1, MINOR_GRID);
                }
            }
        }
    }
    for &v in &xt.values {
        canvas.vline(map.x(v), plot.y0, plot.y1 - 1, MAJOR_GRID);
    }
    for &v in &yt.values {
        canvas.hline(plot.x0, plot.x1 - 1, map.y(v), MAJOR_GRID);
    }

    // The series, clipped to the plot.
    let mut legend: Vec<(&str, SeriesKind, u8)> = Vec::new();
    for (i, s) in chart.series.iter().enumerate() {
        let colour = canvas::series_colour(i);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        match s.kind {
            SeriesKind::Line => {
                let pts = if pts.windows(2).all(|w| w[0].0 <= w[1].0) {
                    column_envelope(&pts, x0, map.sx)
                } else {
                    thin_to_pixels(&pts, (map.sx, map.sy))
                };
                let px: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| (map.x(x), map.y(y))).collect();
                if let [only] = px.as_slice() {
                    canvas.line(*only, *only, 2, colour);
                }
                for w in px.windows(2) {
                    canvas.line(w[0], w[1], 2, colour);
                }
            }
            SeriesKind::Points => {
                for &(x, y) in &pts {
                    canvas.disc(map.x(x), map.y(y), 3, colour);
                }
            }
        }
        if !s.label.is_empty() {
            legend.push((&s.label, s.kind, colour));
        }
    }
    canvas.unclip();

    // Axes, ticks and their labels.
    canvas.vline(plot.x0 - 1, plot.y0, plot.y1, BLACK);
    canvas.hline(plot.x0 - 1, plot.x1 - 1, plot.y1, BLACK);
    let digit_h = text.cap_height(LABEL_PX);
    for &v in &xt.values {
        let x = map.x(v);
        canvas.vline(x, plot.y1, plot.y1 + TICK_PX, BLACK);
        let baseline = plot.y1 + TICK_PX + 4 + digit_h;
        text.draw(canvas, &xt.label(v), LABEL_PX, x, baseline, Align::Centre);
    }
    for &v in &yt.values {
        let y = map.y(v);
        canvas.hline(plot.x0 - 1 - TICK_PX, plot.x0 - 1, y, BLACK);
        let baseline = y + digit_h / 2;
        text.draw(
            canvas,
            &yt.label(v),
            LABEL_PX,
            plot.x0 - TICK_PX - 5,
            baseline,
            Align::Right,
        );
    }
    if !chart.x_label.is_empty() {
        let baseline = plot.y1 + X_LABEL_AREA - 4;
        let centre = (plot.x0 + plot.x1) / 2;
        text.draw(
            canvas,
            &chart.x_label,
            LABEL_PX,
            centre,
            baseline,
            Align::Centre,
        );
    }
    if !chart.y_label.is_empty() {
        let column = panel.x0 + MARGIN + text.ascent(LABEL_PX);
        text.draw_up(
            canvas,
            &chart.y_label,
            LABEL_PX,
            column,
            (plot.y0 + plot.y1) / 2,
        );
    }

    // The legend, top right inside the plot.
    if !legend.is_empty() {
        let row_h = LABEL_PX as i32 + 6;
        let text_w = legend
            .iter()
            .map(|(l, _, _)| text.width(l, LABEL_PX))
            .max()
            .unwrap_or(0);
        let boxed = Rect {
            x0: plot.x1 - 10 - (text_w + 40),
            y0: plot.y0 + 10,
            x1: plot.x1 - 10,
            y1: plot.y0 + 10 + row_h * legend.len() as i32 + 8,
        };
        canvas.fill(boxed, WHITE);
        canvas.frame(boxed, BLACK);
        for (k, (label, kind, colour)) in legend.iter().enumerate() {
            let mid = boxed.y0 + 4 + row_h * k as i32 + row_h / 2;
            match kind {
                SeriesKind::Line => {
                    canvas.line((boxed.x0 + 8, mid), (boxed.x0 + 26, mid), 3, *colour)
                }
                SeriesKind::Points => canvas.disc(boxed.x0 + 17, mid, 3, *colour),
            }
            text.draw(
                canvas,
                label,
                LABEL_PX,
                boxed.x0 + 32,
                mid + digit_h / 2,
                Align::Left,
            );
        }
    }
}

/// Smallest move, in pixels along x or y, from one drawn point of a line to the next.
pub const MIN_SEGMENT_PX: f64 = 0.5;

/// The points of a line that are drawn at `px_per_unit` = (pixels per x unit, pixels
/// per y unit): the first, every point at least [`MIN_SEGMENT_PX`] from the last kept
/// one in x or y, and the last. Extremes of an oscillation survive (they move the pen).
pub fn thin_to_pixels(points: &[(f64, f64)], px_per_unit: (f64, f64)) -> Vec<(f64, f64)> {
    let (sx, sy) = (px_per_unit.0.abs(), px_per_unit.1.abs());
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len().min(1 << 16));
    for &p in points {
        match out.last() {
            Some(&(x, y))
                if ((p.0 - x) * sx).abs() < MIN_SEGMENT_PX
                    && ((p.1 - y) * sy).abs() < MIN_SEGMENT_PX => {}
            _ => out.push(p),
        }
    }
    if let (Some(&last), Some(&kept)) = (points.last(), out.last())
        && last != kept
    {
        out.push(last);
    }
    out
}

/// The points of a line with non-decreasing x that are drawn at `px_per_unit_x`
/// pixels per x unit, from `x0` at the left edge: per pixel column the first, the
/// lowest, the highest and the last point, in their original order (M4). The lines
/// between them cover the same pixels as the full line.
pub fn column_envelope(points: &[(f64, f64)], x0: f64, px_per_unit_x: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let column = |p: &(f64, f64)| ((p.0 - x0) * px_per_unit_x).floor();
    let mut start = 0;
    while start < points.len() {
        let c = column(&points[start]);
        let mut end = start + 1;
        while end < points.len() && column(&points[end]) == c {
            end += 1;
        }
        let bucket = &points[start..end];
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in bucket.iter().enumerate() {
            if p.1 < bucket[lo].1 {
                lo = i;
            }
            if p.1 > bucket[hi].1 {
                hi = i;
            }
        }
        let mut keep = [0, lo, hi, bucket.len() - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(bucket[k]);
                last = k;
            }
        }
        start = end;
    }
    out
}

/// Draw one chart to a PNG of `size` pixels.
pub fn save_png(chart: &Chart, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    save_png_grid(std::slice::from_ref(chart), 1, path, size)
}

/// Draw several charts as a grid with `cols` columns; `panel` is one panel's size.
pub fn save_png_grid(
    charts: &[Chart],
    cols: usize,
    path: &Path,
    panel: (u32, u32),
) -> Result<(), PlotError> {
    let canvas = render_grid(charts, cols, panel);
    let mut file = crate::output::AtomicFile::create(path)?;
    encode_png(&canvas, &mut file)?;
    file.flush()?;
    Ok(file.commit()?)
}

/// The image of [`save_png_grid`], not yet encoded.
pub fn render_grid(charts: &[Chart], cols: usize, panel: (u32, u32)) -> Canvas {
    let cols = cols.max(1);
    let rows = charts.len().div_ceil(cols).max(1);
    let (pw, ph) = (panel.0 as i32, panel.1 as i32);
    let mut canvas = Canvas::new(pw as usize * cols, ph as usize * rows);
    let mut text = Typesetter::new();
    for (k, chart) in charts.iter().enumerate() {
        let (r, c) = ((k / cols) as i32, (k % cols) as i32);
        let rect = Rect {
            x0: c * pw,
            y0: r * ph,
            x1: (c + 1) * pw,
            y1: (r + 1) * ph,
        };
        draw(&mut canvas, &mut text, rect, chart);
    }
    canvas
}

/// Encode a canvas as an 8-bit indexed PNG of the chart palette: fast deflate after
/// the Paeth filter, which zeroes the runs a chart is made of (vertical as well as
/// horizontal). On the 1000 × 720 time response of the baseline world it gives 51 KB
/// in 1.3 ms, against 94 KB (Up), 215 KB (Sub) and 253 KB (none).
fn encode_png(canvas: &Canvas, out: impl Write) -> Result<(), PlotError> {
    let draw = |e: png::EncodingError| PlotError::Draw(format!("PNG encoding: {e}"));
    let mut enc = png::Encoder::new(out, canvas.width as u32, canvas.height as u32);
    enc.set_color(png::ColorType::Indexed);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_palette(canvas::palette().concat());
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(png::FilterType::Paeth);
    let mut w = enc.write_header().map_err(draw)?;
    w.write_image_data(&canvas.pixels).map_err(draw)?;
    w.finish().map_err(draw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_ends_and_every_visible_move() {
        // A 1000-sample sine over 100 px wide, 40 px tall: the kept points leave no gap
        // wider than half a pixel in x and follow the curve within half a pixel in y.
        let pts: Vec<(f64, f64)> = (0..1000)
            .map(|i| {
                let t = i as f64 / 999.0;
                (t, (20.0 * t).sin())
            })
            .collect();
        let scale = (100.0, 20.0);
        let kept = thin_to_pixels(&pts, scale);
        assert!(kept.len() < pts.len() / 2, "{} kept", kept.len());
        assert_eq!((kept[0], *kept.last().unwrap()), (pts[0], pts[999]));
        for p in &pts {
            // The nearest kept point is within half a pixel in both directions.
            let near = kept.iter().any(|k| {
                ((p.0 - k.0) * scale.0).abs() <= MIN_SEGMENT_PX
                    && ((p.1 - k.1) * scale.1).abs() <= MIN_SEGMENT_PX
            });
            assert!(near, "{p:?} lost");
        }
        // The extremes survive.
        let max = kept.iter().map(|k| k.1).fold(f64::MIN, f64::max);
        assert!(max > 1.0 - 0.5 / scale.1, "max {max}");
    }

    #[test]
    fn column_envelope_keeps_each_columns_extremes_and_ends_in_order() {
        // 8 samples per column of a zig-zag: each column keeps its first, min, max, last.
        let pts: Vec<(f64, f64)> = (0..80)
            .map(|i| {
                (
                    i as f64 / 8.0,
                    if i % 2 == 0 { i as f64 } else { -(i as f64) },
                )
            })
            .collect();
        let kept = column_envelope(&pts, 0.0, 1.0);
        assert!(kept.len() <= 4 * 10, "{}", kept.len());
        assert!(kept.windows(2).all(|w| w[0].0 <= w[1].0), "order kept");
        for c in 0..10 {
            let col: Vec<&(f64, f64)> = pts.iter().filter(|p| p.0.floor() as i32 == c).collect();
            let got: Vec<&(f64, f64)> = kept.iter().filter(|p| p.0.floor() as i32 == c).collect();
            let min = col.iter().map(|p| p.1).fold(f64::MAX, f64::min);
            let max = col.iter().map(|p| p.1).fold(f64::MIN, f64::max);
            assert_eq!(got.first(), col.first(), "column {c}");
            assert_eq!(got.last(), col.last(), "column {c}");
            assert!(got.iter().any(|p| p.1 == min) && got.iter().any(|p| p.1 == max));
        }
        assert!(column_envelope(&[], 0.0, 1.0).is_empty());
    }

    #[test]
    fn a_chart_is_a_decodable_png_of_its_size() {
        let dir = std::env::temp_dir().join(format!("flipflow-plot-{}", std::process::id()));
        let path = dir.join("chart.png");
        let line: Vec<(f64, f64)> = (0..5000)
            .map(|i| (i as f64, (i as f64 * 0.01).sin()))
            .collect();
        let chart = Chart::new("t", "x", "y").with(Series::line("sin", line));
        save_png(&chart, &path, (320, 200)).unwrap();
        let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
        let reader = decoder.read_info().unwrap();
        let info = reader.info();
        assert_eq!((info.width, info.height), (320, 200));
        assert!(!crate::output::temp_path_for(&path).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
