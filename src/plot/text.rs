//! Text on a [`Canvas`]: the embedded DejaVu Sans, rasterised once per glyph and size
//! into coverage maps, drawn horizontally or turned a quarter anticlockwise (the y
//! axis label).

use std::collections::HashMap;

use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont, point};

use super::canvas::{Canvas, TEXT_LEVELS};

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Where a string is anchored horizontally at its given x.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    Left,
    Centre,
    Right,
}

/// One rasterised glyph: coverage levels (0..=[`TEXT_LEVELS`]) in a `w × h` box whose
/// top-left corner is `(dx, dy)` from the pen on the baseline.
struct Glyph {
    dx: i32,
    dy: i32,
    w: usize,
    h: usize,
    levels: Vec<u8>,
}

/// The font and the glyphs rasterised so far (one per image: a chart needs a few
/// dozen).
pub struct Typesetter {
    font: FontRef<'static>,
    glyphs: HashMap<(GlyphId, u32), Glyph>,
}

impl Typesetter {
    /// The embedded font.
    pub fn new() -> Self {
        // The embedded font is a valid TrueType file (checked by a test): a failure
        // here is a broken build, not bad input.
        let font = FontRef::try_from_slice(FONT_BYTES).expect("embedded DejaVu Sans parses");
        Self {
            font,
            glyphs: HashMap::new(),
        }
    }

    /// The glyph ids of `text` and the pen advance before each (kerning included), px.
    fn layout(&self, text: &str, size: f32) -> (Vec<(GlyphId, f32)>, f32) {
        let sf = self.font.as_scaled(PxScale::from(size));
        let mut pen = 0.0;
        let mut prev: Option<GlyphId> = None;
        let mut out = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = sf.glyph_id(c);
            if let Some(p) = prev {
                pen += sf.kern(p, id);
            }
            out.push((id, pen));
            pen += sf.h_advance(id);
            prev = Some(id);
        }
        (out, pen)
    }

    /// Width of `text` at `size` px, rounded up.
    pub fn width(&self, text: &str, size: f32) -> i32 {
        self.layout(text, size).1.ceil() as i32
    }

    /// Ascent (above the baseline) of the font at `size` px.
    pub fn ascent(&self, size: f32) -> i32 {
        self.font.as_scaled(PxScale::from(size)).ascent().round() as i32
    }

    /// Height of a line of digits and capitals (cap height, about 0.73 em) at `size` px.
    pub fn cap_height(&self, size: f32) -> i32 {
        (0.73 * size).round() as i32
    }

    fn glyph(&mut self, id: GlyphId, size: f32) -> &Glyph {
        let font = &self.font;
        self.glyphs.entry((id, size.to_bits())).or_insert_with(|| {
            let g = id.with_scale_and_position(PxScale::from(size), point(0.0, 0.0));
            match font.outline_glyph(g) {
                None => Glyph {
                    dx: 0,
                    dy: 0,
                    w: 0,
                    h: 0,
                    levels: Vec::new(),
                },
                Some(o) => {
                    let b = o.px_bounds();
                    let (w, h) = (b.width() as usize, b.height() as usize);
                    let mut levels = vec![0u8; w * h];
                    o.draw(|x, y, c| {
                        let (x, y) = (x as usize, y as usize);
                        if x < w && y < h {
                            levels[y * w + x] =
                                (c.clamp(0.0, 1.0) * TEXT_LEVELS as f32).round() as u8;
                        }
                    });
                    Glyph {
                        dx: b.min.x as i32,
                        dy: b.min.y as i32,
                        w,
                        h,
                        levels,
                    }
                }
            }
        })
    }

    /// Draw `text` with its baseline at `y`, anchored at `x` as `align` says.
    pub fn draw(
        &mut self,
        canvas: &mut Canvas,
        text: &str,
        size: f32,
        x: i32,
        y: i32,
        align: Align,
    ) {
        let (glyphs, width) = self.layout(text, size);
        let x0 = x - anchor(width, align);
        for (id, pen) in glyphs {
            let px = x0 + pen.round() as i32;
            let g = self.glyph(id, size);
            for j in 0..g.h {
                for i in 0..g.w {
                    let l = g.levels[j * g.w + i];
                    canvas.text_pixel(px + g.dx + i as i32, y + g.dy + j as i32, l);
                }
            }
        }
    }

    /// Draw `text` turned a quarter anticlockwise (reading bottom to top), its
    /// baseline on the column `x` and centred on row `y`.
    pub fn draw_up(&mut self, canvas: &mut Canvas, text: &str, size: f32, x: i32, y: i32) {
        let (glyphs, width) = self.layout(text, size);
        // Along the text runs up the image: pen position p is row y0 - p.
        let y0 = y + anchor(width, Align::Centre);
        for (id, pen) in glyphs {
            let py = y0 - pen.round() as i32;
            let g = self.glyph(id, size);
            for j in 0..g.h {
                for i in 0..g.w {
                    let l = g.levels[j * g.w + i];
                    // Unrotated (u, v) = (dx + i, dy + j) → image (x + v, py - u).
                    canvas.text_pixel(x + g.dy + j as i32, py - g.dx - i as i32, l);
                }
            }
        }
    }
}

fn anchor(width: f32, align: Align) -> i32 {
    match align {
        Align::Left => 0,
        Align::Centre => (width / 2.0).round() as i32,
        Align::Right => width.round() as i32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_inked_where_it_is_placed() {
        let mut t = Typesetter::new();
        let mut c = Canvas::new(120, 40);
        let w = t.width("x1 (mm)", 14.0);
        assert!((30..80).contains(&w), "width {w}");
        t.draw(&mut c, "x1 (mm)", 14.0, 60, 25, Align::Centre);
        let inked: Vec<(usize, usize)> = (0..40)
            .flat_map(|y| (0..120).map(move |x| (x, y)))
            .filter(|&(x, y)| c.pixels[y * 120 + x] != 0)
            .collect();
        assert!(inked.len() > 40, "{} pixels", inked.len());
        let (xmin, xmax) = (
            inked.iter().map(|p| p.0).min().unwrap(),
            inked.iter().map(|p| p.0).max().unwrap(),
        );
        let (ymin, ymax) = (
            inked.iter().map(|p| p.1).min().unwrap(),
            inked.iter().map(|p| p.1).max().unwrap(),
        );
        // Centred on x = 60, on the baseline y = 25 (the parentheses descend below it).
        assert!((xmin as i32 - (60 - w / 2)).abs() <= 2 && (xmax as i32 - (60 + w / 2)).abs() <= 2);
        assert!(ymin >= 25 - 14 && ymax <= 25 + 5, "rows {ymin}..{ymax}");
    }

    #[test]
    fn turned_text_runs_up_its_column() {
        let mut t = Typesetter::new();
        let mut c = Canvas::new(40, 120);
        let w = t.width("x2 (mm)", 14.0);
        t.draw_up(&mut c, "x2 (mm)", 14.0, 20, 60);
        let inked: Vec<(usize, usize)> = (0..120)
            .flat_map(|y| (0..40).map(move |x| (x, y)))
            .filter(|&(x, y)| c.pixels[y * 40 + x] != 0)
            .collect();
        let (ymin, ymax) = (
            inked.iter().map(|p| p.1).min().unwrap(),
            inked.iter().map(|p| p.1).max().unwrap(),
        );
        let (xmin, xmax) = (
            inked.iter().map(|p| p.0).min().unwrap(),
            inked.iter().map(|p| p.0).max().unwrap(),
        );
        assert!(
            (ymax - ymin) as i32 >= w - 3,
            "{ymin}..{ymax} for width {w}"
        );
        assert!(xmin >= 20 - 14 && xmax <= 20 + 5, "columns {xmin}..{xmax}");
    }
}
