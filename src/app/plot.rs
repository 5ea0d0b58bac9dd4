//! Plots drawn by the project into PNGs: a small raster canvas (lines, points, rectangles, and
//! text in the 8x8 bitmap font the `font8x8` crate ships), axes with their grid and labels, and
//! a line plot (the soak's memory over time). The bench's own figures are `bench/plots.rs`.

use std::path::Path;

use anyhow::{Context as _, Result};
use image::{Rgb, RgbImage};

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
pub(super) const INK: Rgb<u8> = Rgb([30, 30, 35]);
const GRID: Rgb<u8> = Rgb([225, 225, 230]);
pub(super) const FRONT: Rgb<u8> = Rgb([200, 40, 40]);
pub(super) const POINT: Rgb<u8> = Rgb([40, 90, 200]);
/// Colours of series and bars, cycled.
pub(super) const PALETTE: [Rgb<u8>; 10] = [
    Rgb([66, 133, 244]),
    Rgb([219, 68, 55]),
    Rgb([244, 180, 0]),
    Rgb([15, 157, 88]),
    Rgb([171, 71, 188]),
    Rgb([0, 172, 193]),
    Rgb([255, 112, 67]),
    Rgb([158, 157, 36]),
    Rgb([92, 107, 192]),
    Rgb([120, 144, 156]),
];

pub(super) struct Canvas {
    img: RgbImage,
}

impl Canvas {
    pub(super) fn new(w: u32, h: u32) -> Canvas {
        Canvas { img: RgbImage::from_pixel(w, h, WHITE) }
    }

    fn put(&mut self, x: i32, y: i32, c: Rgb<u8>) {
        if x >= 0 && y >= 0 && (x as u32) < self.img.width() && (y as u32) < self.img.height() {
            self.img.put_pixel(x as u32, y as u32, c);
        }
    }

    pub(super) fn rect(&mut self, x0: i32, y0: i32, x1: i32, y1: i32, c: Rgb<u8>) {
        for y in y0.min(y1)..y0.max(y1) {
            for x in x0.min(x1)..x0.max(x1) {
                self.put(x, y, c);
            }
        }
    }

    pub(super) fn line(&mut self, (x0, y0): (i32, i32), (x1, y1): (i32, i32), c: Rgb<u8>, width: i32) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        loop {
            self.rect(x - width / 2, y - width / 2, x - width / 2 + width, y - width / 2 + width, c);
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    pub(super) fn dot(&mut self, x: i32, y: i32, r: i32, c: Rgb<u8>) {
        for j in -r..=r {
            for i in -r..=r {
                if i * i + j * j <= r * r {
                    self.put(x + i, y + j, c);
                }
            }
        }
    }

    /// Text with its top-left at (x, y), `scale` pixels per font pixel.
    pub(super) fn text(&mut self, x: i32, y: i32, s: &str, scale: i32, c: Rgb<u8>) {
        for (k, ch) in s.chars().enumerate() {
            let glyph = font8x8::legacy::BASIC_LEGACY.get(ch as usize).copied().unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        let (px, py) = (x + (k as i32 * 8 + col) * scale, y + row as i32 * scale);
                        self.rect(px, py, px + scale, py + scale, c);
                    }
                }
            }
        }
    }

    pub(super) fn save(&self, path: &Path) -> Result<()> {
        self.img.save(path).with_context(|| format!("writing {}", path.display()))
    }
}

/// Maps data to a plot area with "nice" axis limits and draws the axes, grid and labels.
pub(super) struct Axes {
    pub x0: i32,
    pub y0: i32,
    pub w: i32,
    pub h: i32,
    pub xr: (f64, f64),
    pub yr: (f64, f64),
    pub log_x: bool,
    pub log_y: bool,
}

/// Axis limits padded 8% around `lo..hi` (not below zero when the data is not).
pub(super) fn nice_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5 * lo.abs().max(1e-3), hi + 0.5 * hi.abs().max(1e-3));
    }
    let pad = (hi - lo) * 0.08;
    ((lo - pad).max(if lo >= 0.0 { 0.0 } else { f64::MIN }), hi + pad)
}

impl Axes {
    /// The plot area of a 900x560 single-panel figure.
    pub(super) fn single_panel(xr: (f64, f64), yr: (f64, f64), log_x: bool, log_y: bool) -> Axes {
        Axes { x0: 90, y0: 70, w: 760, h: 400, xr, yr, log_x, log_y }
    }

    pub(super) fn tx(&self, v: f64) -> i32 {
        self.x0 + (unit(self.xr, self.log_x, v) * self.w as f64) as i32
    }

    pub(super) fn ty(&self, v: f64) -> i32 {
        self.y0 + self.h - (unit(self.yr, self.log_y, v) * self.h as f64) as i32
    }

    pub(super) fn draw(&self, c: &mut Canvas, title: &str, x_label: &str, y_label: &str) {
        for k in 0..=4 {
            let fx = k as f64 / 4.0;
            let (xv, yv) = (at(self.xr, self.log_x, fx), at(self.yr, self.log_y, fx));
            let (px, py) = (self.tx(xv), self.ty(yv));
            c.line((px, self.y0), (px, self.y0 + self.h), GRID, 1);
            c.line((self.x0, py), (self.x0 + self.w, py), GRID, 1);
            c.text(px - 16, self.y0 + self.h + 6, &short(xv), 1, INK);
            c.text(self.x0 - 50, py - 4, &short(yv), 1, INK);
        }
        c.line((self.x0, self.y0 + self.h), (self.x0 + self.w, self.y0 + self.h), INK, 1);
        c.line((self.x0, self.y0), (self.x0, self.y0 + self.h), INK, 1);
        c.text(self.x0, self.y0 - 22, title, 2, INK);
        c.text(self.x0 + self.w / 2 - x_label.len() as i32 * 4, self.y0 + self.h + 20, x_label, 1, INK);
        c.text(self.x0 - 50, self.y0 - 10, y_label, 1, INK);
    }
}

/// Where `v` falls in `range`, from 0 to 1 (on a log scale with `log`).
fn unit(range: (f64, f64), log: bool, v: f64) -> f64 {
    let (a, b, v) = if log { (range.0.ln(), range.1.ln(), v.max(1e-12).ln()) } else { (range.0, range.1, v) };
    (v - a) / (b - a)
}

/// The value at `f` (0 to 1) of `range` (on a log scale with `log`).
fn at(range: (f64, f64), log: bool, f: f64) -> f64 {
    if log {
        (range.0.ln() + f * (range.1.ln() - range.0.ln())).exp()
    } else {
        range.0 + f * (range.1 - range.0)
    }
}

/// A tick label: fewer decimals the larger the value.
pub(super) fn short(v: f64) -> String {
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

/// Lines of (x, y) points on linear axes from zero, with a legend; for the soak's memory over
/// time. Points that are not finite are skipped.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<()> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let all: Vec<(f64, f64)> = series.iter().flat_map(|(_, s)| s.iter().filter(finite).copied()).collect();
    let xmax = all.iter().map(|p| p.0).fold(0.0, f64::max);
    let ymax = all.iter().map(|p| p.1).fold(0.0, f64::max);
    let mut c = Canvas::new(900, 560);
    let ax = Axes::single_panel(nice_range(0.0, xmax), nice_range(0.0, ymax), false, false);
    ax.draw(&mut c, title, x_label, y_label);
    for (k, (name, s)) in series.iter().enumerate() {
        let col = PALETTE[k % PALETTE.len()];
        let points: Vec<(i32, i32)> = s.iter().filter(finite).map(|p| (ax.tx(p.0), ax.ty(p.1))).collect();
        for w in points.windows(2) {
            c.line(w[0], w[1], col, 2);
        }
        let y = ax.y0 + 10 + 14 * k as i32;
        c.rect(ax.x0 + 12, y, ax.x0 + 28, y + 8, col);
        c.text(ax.x0 + 34, y, name, 1, INK);
    }
    c.save(path)
}
