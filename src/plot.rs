//! PNG charts of what the paper plots: time responses, phase portraits, frequency
//! responses, fitted curves, hysteresis loops, Pareto fronts.
//!
//! One small description type, [`Chart`], drawn by [`save_png`] (one chart) or
//! [`save_png_grid`] (several panels in one image). Text uses the DejaVu Sans font
//! shipped in `assets/fonts/`, so no system font lookup is needed. Files are written
//! atomically (see [`crate::output`]).
//!
//! Cost: a trace of 10⁵ samples is far more points than a chart has pixels. A line
//! whose x only grows (a time history) is drawn through the first, lowest, highest and
//! last point of each pixel column ([`column_envelope`], the M4 reduction of Jugel et
//! al.: the same pixels as the full line); any other line through the points that move
//! at least [`MIN_SEGMENT_PX`] from the last one drawn ([`thin_to_pixels`]). The image
//! is encoded with the `png` crate's fast compression.
//!
//! ## References
//! - Jugel, U., Jerzak, Z., Hackenbroich, G., Markl, V., M4: a visualization-oriented
//!   time series data aggregation, Proc. VLDB Endowment 7 (2014) 797.

use std::io::Write;
use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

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

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
static FONT_ONCE: Once = Once::new();

fn ensure_font() {
    FONT_ONCE.call_once(|| {
        // The embedded font is valid; a failure here would be a build problem.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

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

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(chart);
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    let (w_px, h_px) = ctx.plotting_area().dim_in_pixel();
    let px_per_unit = (w_px as f64 / (x1 - x0), h_px as f64 / (y1 - y0));
    let mut any_label = false;
    for (i, s) in chart.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let pts = match s.kind {
            SeriesKind::Line if pts.windows(2).all(|w| w[0].0 <= w[1].0) => {
                column_envelope(&pts, x0, px_per_unit.0)
            }
            SeriesKind::Line => thin_to_pixels(&pts, px_per_unit),
            SeriesKind::Points => pts,
        };
        let anno = match s.kind {
            SeriesKind::Line => {
                // plotters fills a 2 px line as polygons, which leave gaps along
                // near-vertical runs (the sides of a phase portrait); the 1 px line
                // drawn over it closes them.
                ctx.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                ctx.draw_series(LineSeries::new(pts, color.stroke_width(1)))
                    .map_err(|e| e.to_string())?
            }
            SeriesKind::Points => ctx
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                .map_err(|e| e.to_string())?,
        };
        if !s.label.is_empty() {
            any_label = true;
            anno.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
            });
        }
    }
    if any_label {
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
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
    ensure_font();
    let cols = cols.max(1);
    let rows = charts.len().div_ceil(cols).max(1);
    let size = (panel.0 * cols as u32, panel.1 * rows as u32);
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| PlotError::Draw(e.to_string()))?;
        let areas = root.split_evenly((rows, cols));
        for (chart, area) in charts.iter().zip(areas.iter()) {
            draw(area, chart).map_err(PlotError::Draw)?;
        }
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    let mut file = crate::output::AtomicFile::create(path)?;
    encode_png(&rgb, size, &mut file)?;
    file.flush()?;
    Ok(file.commit()?)
}

/// Encode an RGB8 image of `size` as PNG (fast deflate, `Sub` filter: one pass).
fn encode_png(rgb: &[u8], size: (u32, u32), out: impl Write) -> Result<(), PlotError> {
    let draw = |e: png::EncodingError| PlotError::Draw(format!("PNG encoding: {e}"));
    let mut enc = png::Encoder::new(out, size.0, size.1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(png::FilterType::Sub);
    let mut w = enc.write_header().map_err(draw)?;
    w.write_image_data(rgb).map_err(draw)?;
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
