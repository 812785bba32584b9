//! An indexed-colour raster: one byte per pixel naming a [`Palette`] entry.
//!
//! Charts use few colours (white, greys for text and grid, eight series colours), so
//! a byte per pixel is a third of RGB to fill, draw and compress, and the PNG is
//! written as an indexed image of the same palette.

/// Index of the background (white).
pub const WHITE: u8 = 0;
/// Indices `1..=TEXT_LEVELS` are black at coverage `k / TEXT_LEVELS` over white.
pub const TEXT_LEVELS: u8 = 15;
/// Solid black (axes, frames, full-coverage text).
pub const BLACK: u8 = TEXT_LEVELS;
/// The light lines between the tick values.
pub const MINOR_GRID: u8 = TEXT_LEVELS + 1;
/// The lines at the tick values.
pub const MAJOR_GRID: u8 = TEXT_LEVELS + 2;
/// Index of the first series colour; series `i` is `SERIES0 + i % SERIES_COLOURS.len()`.
pub const SERIES0: u8 = TEXT_LEVELS + 3;

/// The series colours (RGB), in the order series are given them.
pub const SERIES_COLOURS: [[u8; 3]; 8] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [255, 127, 14],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// The palette every chart uses: `(index → RGB)`.
pub fn palette() -> Vec<[u8; 3]> {
    let mut p = Vec::with_capacity(SERIES0 as usize + SERIES_COLOURS.len());
    for k in 0..=TEXT_LEVELS {
        let g = 255 - (255 * k as u32 / TEXT_LEVELS as u32) as u8;
        p.push([g, g, g]);
    }
    p.push([238, 238, 238]);
    p.push([214, 214, 214]);
    p.extend_from_slice(&SERIES_COLOURS);
    p
}

/// The colour index of series `i`.
pub fn series_colour(i: usize) -> u8 {
    SERIES0 + (i % SERIES_COLOURS.len()) as u8
}

/// A pixel rectangle, `x0 <= x < x1`, `y0 <= y < y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    /// First column.
    pub x0: i32,
    /// First row.
    pub y0: i32,
    /// One past the last column.
    pub x1: i32,
    /// One past the last row.
    pub y1: i32,
}

impl Rect {
    /// Width in pixels.
    pub fn width(&self) -> i32 {
        self.x1 - self.x0
    }
    /// Height in pixels.
    pub fn height(&self) -> i32 {
        self.y1 - self.y0
    }
    fn contains(&self, x: i32, y: i32) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }
}

/// The image: `width × height` palette indices, row by row from the top.
pub struct Canvas {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// Palette indices, `width` per row, top row first.
    pub pixels: Vec<u8>,
    /// Drawing outside this rectangle is dropped.
    clip: Rect,
}

impl Canvas {
    /// A white canvas.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            pixels: vec![WHITE; width * height],
            clip: Rect {
                x0: 0,
                y0: 0,
                x1: width as i32,
                y1: height as i32,
            },
        }
    }

    /// Restrict drawing to `r` (within the image); [`Canvas::unclip`] lifts it.
    pub fn clip_to(&mut self, r: Rect) {
        self.clip = Rect {
            x0: r.x0.max(0),
            y0: r.y0.max(0),
            x1: r.x1.min(self.width as i32),
            y1: r.y1.min(self.height as i32),
        };
    }

    /// Drawing anywhere in the image again.
    pub fn unclip(&mut self) {
        self.clip = Rect {
            x0: 0,
            y0: 0,
            x1: self.width as i32,
            y1: self.height as i32,
        };
    }

    /// Set one pixel (dropped outside the clip rectangle).
    #[inline]
    pub fn set(&mut self, x: i32, y: i32, c: u8) {
        if self.clip.contains(x, y) {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// Black text at coverage `level` (1..=[`TEXT_LEVELS`]): darkens what is there if
    /// that is text already, else replaces it.
    #[inline]
    pub fn text_pixel(&mut self, x: i32, y: i32, level: u8) {
        if level == 0 || !self.clip.contains(x, y) {
            return;
        }
        let p = &mut self.pixels[y as usize * self.width + x as usize];
        if *p == WHITE || *p > TEXT_LEVELS || level > *p {
            *p = level;
        }
    }

    /// Fill a rectangle.
    pub fn fill(&mut self, r: Rect, c: u8) {
        let x0 = r.x0.max(self.clip.x0);
        let x1 = r.x1.min(self.clip.x1);
        if x0 >= x1 {
            return;
        }
        for y in r.y0.max(self.clip.y0)..r.y1.min(self.clip.y1) {
            let row = y as usize * self.width;
            self.pixels[row + x0 as usize..row + x1 as usize].fill(c);
        }
    }

    /// A horizontal run from `x0` to `x1` inclusive.
    pub fn hline(&mut self, x0: i32, x1: i32, y: i32, c: u8) {
        self.fill(
            Rect {
                x0: x0.min(x1),
                y0: y,
                x1: x0.max(x1) + 1,
                y1: y + 1,
            },
            c,
        );
    }

    /// A vertical run from `y0` to `y1` inclusive.
    pub fn vline(&mut self, x: i32, y0: i32, y1: i32, c: u8) {
        self.fill(
            Rect {
                x0: x,
                y0: y0.min(y1),
                x1: x + 1,
                y1: y0.max(y1) + 1,
            },
            c,
        );
    }

    /// The 1-px outline of `r`.
    pub fn frame(&mut self, r: Rect, c: u8) {
        self.hline(r.x0, r.x1 - 1, r.y0, c);
        self.hline(r.x0, r.x1 - 1, r.y1 - 1, c);
        self.vline(r.x0, r.y0, r.y1 - 1, c);
        self.vline(r.x1 - 1, r.y0, r.y1 - 1, c);
    }

    /// A line from `a` to `b` (pixel centres) drawn with a `pen × pen` square pen:
    /// every pixel the Bresenham line visits, grown `pen - 1` pixels right and down.
    pub fn line(&mut self, a: (i32, i32), b: (i32, i32), pen: i32, c: u8) {
        // The common case: the whole stamped box inside the clip, so no pixel needs its
        // own test (the same pixels as `dot`, a fraction of the work).
        let inside = pen >= 1
            && self.clip.contains(a.0.min(b.0), a.1.min(b.1))
            && self
                .clip
                .contains(a.0.max(b.0) + pen - 1, a.1.max(b.1) + pen - 1);
        if !inside {
            for (x, y) in Bresenham::new(a, b) {
                self.dot(x, y, pen, c);
            }
            return;
        }
        let (w, pen) = (self.width, pen as usize);
        for (x, y) in Bresenham::new(a, b) {
            let at = y as usize * w + x as usize;
            if pen == 2 {
                // The charts' pen: four stores (a loop over `pen` becomes a call to
                // memset per row).
                self.pixels[at] = c;
                self.pixels[at + 1] = c;
                self.pixels[at + w] = c;
                self.pixels[at + w + 1] = c;
            } else {
                for j in 0..pen {
                    self.pixels[at + j * w..at + j * w + pen].fill(c);
                }
            }
        }
    }

    #[inline]
    fn dot(&mut self, x: i32, y: i32, pen: i32, c: u8) {
        if pen <= 1 {
            self.set(x, y, c);
        } else {
            for j in 0..pen {
                for i in 0..pen {
                    self.set(x + i, y + j, c);
                }
            }
        }
    }

    /// A filled disc of radius `r` pixels about `(x, y)`.
    pub fn disc(&mut self, x: i32, y: i32, r: i32, c: u8) {
        let r2 = r * r + r; // a rounder edge than r² at small radii
        for j in -r..=r {
            for i in -r..=r {
                if i * i + j * j <= r2 {
                    self.set(x + i, y + j, c);
                }
            }
        }
    }
}

/// The pixels of the Bresenham line from `a` to `b`, both ends included.
struct Bresenham {
    at: (i32, i32),
    end: (i32, i32),
    d: (i32, i32),
    step: (i32, i32),
    err: i32,
    done: bool,
}

impl Bresenham {
    fn new(a: (i32, i32), b: (i32, i32)) -> Self {
        let d = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
        Self {
            at: a,
            end: b,
            d,
            step: (
                if a.0 < b.0 { 1 } else { -1 },
                if a.1 < b.1 { 1 } else { -1 },
            ),
            err: d.0 + d.1,
            done: false,
        }
    }
}

impl Iterator for Bresenham {
    type Item = (i32, i32);

    #[inline]
    fn next(&mut self) -> Option<(i32, i32)> {
        if self.done {
            return None;
        }
        let here = self.at;
        if here == self.end {
            self.done = true;
            return Some(here);
        }
        let e2 = 2 * self.err;
        if e2 >= self.d.1 {
            self.err += self.d.1;
            self.at.0 += self.step.0;
        }
        if e2 <= self.d.0 {
            self.err += self.d.0;
            self.at.1 += self.step.1;
        }
        Some(here)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: a `pen × pen` stamp at every pixel of the Bresenham line, each pixel
    /// clipped on its own.
    fn stamped(w: usize, h: usize, a: (i32, i32), b: (i32, i32), pen: i32) -> Vec<u8> {
        let mut c = Canvas::new(w, h);
        for (x, y) in Bresenham::new(a, b) {
            for j in 0..pen.max(1) {
                for i in 0..pen.max(1) {
                    c.set(x + i, y + j, BLACK);
                }
            }
        }
        c.pixels
    }

    #[test]
    fn lines_inside_and_across_the_edge_are_the_stamped_bresenham_line() {
        // Segments wholly inside (the fast path), touching the last column and row, and
        // leaving the canvas (the per-pixel path), in all eight octants.
        let ends = [
            (3, 4),
            (30, 9),
            (5, 27),
            (29, 28),
            (31, 15),
            (16, 31),
            (-4, 12),
            (12, 40),
        ];
        for &a in &ends {
            for &b in &ends {
                for pen in 1..=3 {
                    let mut c = Canvas::new(32, 32);
                    c.line(a, b, pen, BLACK);
                    assert!(
                        c.pixels == stamped(32, 32, a, b, pen),
                        "{a:?} {b:?} pen {pen}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_line_visits_both_ends_and_stays_in_its_box() {
        let mut c = Canvas::new(20, 10);
        c.line((2, 8), (17, 1), 1, BLACK);
        assert_eq!(c.pixels[8 * 20 + 2], BLACK);
        assert_eq!(c.pixels[20 + 17], BLACK);
        for y in 0..10 {
            for x in 0..20 {
                if c.pixels[y * 20 + x] == BLACK {
                    assert!((2..=17).contains(&x) && (1..=8).contains(&y), "({x}, {y})");
                }
            }
        }
        // One pixel per column for a shallow line.
        for x in 2..=17 {
            let n = (0..10).filter(|&y| c.pixels[y * 20 + x] == BLACK).count();
            assert!((1..=2).contains(&n), "column {x}: {n}");
        }
    }

    #[test]
    fn clipping_drops_what_is_outside() {
        let mut c = Canvas::new(10, 10);
        c.clip_to(Rect {
            x0: 2,
            y0: 2,
            x1: 5,
            y1: 5,
        });
        c.fill(
            Rect {
                x0: -5,
                y0: -5,
                x1: 50,
                y1: 50,
            },
            BLACK,
        );
        assert_eq!(c.pixels.iter().filter(|&&p| p == BLACK).count(), 9);
        c.unclip();
        c.set(0, 0, MAJOR_GRID);
        assert_eq!(c.pixels[0], MAJOR_GRID);
    }

    #[test]
    fn text_darkens_text_and_covers_the_rest() {
        let mut c = Canvas::new(2, 1);
        c.set(1, 0, series_colour(0));
        c.text_pixel(0, 0, 5);
        c.text_pixel(0, 0, 3);
        c.text_pixel(1, 0, 2);
        assert_eq!(c.pixels, vec![5, 2]);
        assert_eq!(palette().len(), SERIES0 as usize + SERIES_COLOURS.len());
        assert_eq!(palette()[BLACK as usize], [0, 0, 0]);
    }
}
