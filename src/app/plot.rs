//! The bench's plots, drawn by the project into PNGs (a small raster canvas: lines, points,
//! rectangles, and text in the 8x8 bitmap font the `font8x8` crate ships):
//! - `tradeoff-<scene>.png`: FLIP against GPU frame time, one panel per knob, the Pareto front
//!   joined;
//! - `light-scaling.png`: GPU frame time against light count, tiled and brute force;
//! - `passes-<scene>.png`: each setting's frame split into its passes.

use std::path::Path;

use anyhow::{Context as _, Result};
use image::{Rgb, RgbImage};

use super::bench::{pareto, Report, Row};

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const INK: Rgb<u8> = Rgb([30, 30, 35]);
const GRID: Rgb<u8> = Rgb([225, 225, 230]);
const FRONT: Rgb<u8> = Rgb([200, 40, 40]);
const POINT: Rgb<u8> = Rgb([40, 90, 200]);
/// Colours of the passes in the breakdown bars, cycled.
const PALETTE: [Rgb<u8>; 10] = [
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

struct Canvas {
    img: RgbImage,
}

impl Canvas {
    fn new(w: u32, h: u32) -> Canvas {
        Canvas { img: RgbImage::from_pixel(w, h, WHITE) }
    }

    fn put(&mut self, x: i32, y: i32, c: Rgb<u8>) {
        if x >= 0 && y >= 0 && (x as u32) < self.img.width() && (y as u32) < self.img.height() {
            self.img.put_pixel(x as u32, y as u32, c);
        }
    }

    fn rect(&mut self, x0: i32, y0: i32, x1: i32, y1: i32, c: Rgb<u8>) {
        for y in y0.min(y1)..y0.max(y1) {
            for x in x0.min(x1)..x0.max(x1) {
                self.put(x, y, c);
            }
        }
    }

    fn line(&mut self, (x0, y0): (i32, i32), (x1, y1): (i32, i32), c: Rgb<u8>, width: i32) {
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

    fn dot(&mut self, x: i32, y: i32, r: i32, c: Rgb<u8>) {
        for j in -r..=r {
            for i in -r..=r {
                if i * i + j * j <= r * r {
                    self.put(x + i, y + j, c);
                }
            }
        }
    }

    /// Text with its top-left at (x, y), `scale` pixels per font pixel.
    fn text(&mut self, x: i32, y: i32, s: &str, scale: i32, c: Rgb<u8>) {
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

    fn save(&self, path: &Path) -> Result<()> {
        self.img.save(path).with_context(|| format!("writing {}", path.display()))
    }
}

/// Maps data to a plot area with "nice" axis limits and draws the axes, grid and labels.
struct Axes {
    x0: i32,
    y0: i32,
    w: i32,
    h: i32,
    xr: (f64, f64),
    yr: (f64, f64),
    log_x: bool,
    log_y: bool,
}

fn nice_range(lo: f64, hi: f64) -> (f64, f64) {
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
    fn single_panel(xr: (f64, f64), yr: (f64, f64), log_x: bool, log_y: bool) -> Axes {
        Axes { x0: 90, y0: 70, w: 760, h: 400, xr, yr, log_x, log_y }
    }

    fn tx(&self, v: f64) -> i32 {
        let (a, b, v) =
            if self.log_x { (self.xr.0.ln(), self.xr.1.ln(), v.max(1e-12).ln()) } else { (self.xr.0, self.xr.1, v) };
        self.x0 + ((v - a) / (b - a) * self.w as f64) as i32
    }

    fn ty(&self, v: f64) -> i32 {
        let (a, b, v) =
            if self.log_y { (self.yr.0.ln(), self.yr.1.ln(), v.max(1e-12).ln()) } else { (self.yr.0, self.yr.1, v) };
        self.y0 + self.h - ((v - a) / (b - a) * self.h as f64) as i32
    }

    fn draw(&self, c: &mut Canvas, title: &str, x_label: &str, y_label: &str) {
        for k in 0..=4 {
            let fx = k as f64 / 4.0;
            let xv = if self.log_x {
                (self.xr.0.ln() + fx * (self.xr.1.ln() - self.xr.0.ln())).exp()
            } else {
                self.xr.0 + fx * (self.xr.1 - self.xr.0)
            };
            let yv = if self.log_y {
                (self.yr.0.ln() + fx * (self.yr.1.ln() - self.yr.0.ln())).exp()
            } else {
                self.yr.0 + fx * (self.yr.1 - self.yr.0)
            };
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

fn short(v: f64) -> String {
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

fn file_name(scene: &str) -> String {
    scene.chars().take_while(|c| *c != ' ').map(|c| if c.is_ascii_alphanumeric() { c } else { '-' }).collect()
}

pub fn write_plots(dir: &Path, report: &Report) -> Result<()> {
    let mut scenes: Vec<&str> = report.rows.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    for scene in &scenes {
        let rows: Vec<&Row> = report.rows.iter().filter(|r| r.scene == *scene).collect();
        tradeoff(dir, scene, &rows)?;
        passes(dir, scene, &rows)?;
    }
    light_scaling(dir, report)
}

/// One panel per knob: FLIP against GPU frame time, the Pareto front joined in red.
fn tradeoff(dir: &Path, scene: &str, rows: &[&Row]) -> Result<()> {
    // The reference has nothing to trade: it is the zero of every panel.
    let mut knobs: Vec<&str> = rows.iter().map(|r| r.knob.as_str()).filter(|k| *k != "reference").collect();
    knobs.dedup();
    let cols = 3;
    let (pw, ph) = (420, 300);
    let mut c = Canvas::new(cols * pw, knobs.len().div_ceil(cols as usize) as u32 * ph + 40);
    c.text(10, 8, &format!("{scene}: FLIP against GPU frame ms (red: the Pareto front)"), 1, INK);
    for (k, knob) in knobs.iter().enumerate() {
        let kr: Vec<&Row> = rows.iter().copied().filter(|r| r.knob == *knob).collect();
        let (col, row) = ((k as u32 % cols) as i32, (k as u32 / cols) as i32);
        let xs: Vec<f64> = kr.iter().map(|r| r.gpu_frame_ms).collect();
        let ys: Vec<f64> = kr.iter().map(|r| r.flip).collect();
        let ax = Axes {
            x0: col * pw as i32 + 70,
            y0: row * ph as i32 + 70,
            w: pw as i32 - 100,
            h: ph as i32 - 120,
            xr: nice_range(xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(0.0, f64::max)),
            yr: nice_range(0.0, ys.iter().copied().fold(0.0, f64::max)),
            log_x: false,
            log_y: false,
        };
        ax.draw(&mut c, knob, "GPU frame ms", "FLIP");
        let front = pareto(&kr);
        let mut on: Vec<(f64, f64)> =
            kr.iter().zip(&front).filter(|(_, f)| **f).map(|(r, _)| (r.gpu_frame_ms, r.flip)).collect();
        on.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in on.windows(2) {
            c.line((ax.tx(w[0].0), ax.ty(w[0].1)), (ax.tx(w[1].0), ax.ty(w[1].1)), FRONT, 2);
        }
        for (r, f) in kr.iter().zip(&front) {
            let (x, y) = (ax.tx(r.gpu_frame_ms), ax.ty(r.flip));
            c.dot(x, y, 4, if *f { FRONT } else { POINT });
            c.text(x + 6, y - 10, &r.setting, 1, INK);
        }
    }
    c.save(&dir.join(format!("tradeoff-{}.png", file_name(scene))))
}

/// Horizontal bars: each setting's GPU frame split into its passes.
fn passes(dir: &Path, scene: &str, rows: &[&Row]) -> Result<()> {
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        for p in r.passes.keys() {
            if !names.contains(p) && p != "readback" {
                names.push(p.clone());
            }
        }
    }
    let bar = 14;
    let (left, top) = (260, 60);
    let width = 1100;
    let h = top + rows.len() as i32 * (bar + 4) + 60 + 16 * names.len().div_ceil(5) as i32;
    let mut c = Canvas::new(width as u32 + left as u32 + 40, h as u32);
    c.text(10, 8, &format!("{scene}: GPU time per pass (ms)"), 2, INK);
    let max = rows
        .iter()
        .map(|r| r.passes.iter().filter(|(k, _)| *k != "readback").map(|(_, v)| v).sum::<f64>())
        .fold(0.0, f64::max);
    let scale = width as f64 / max.max(1e-9);
    for (i, r) in rows.iter().enumerate() {
        let y = top + i as i32 * (bar + 4);
        c.text(10, y + 3, &format!("{} {}", r.knob, r.setting), 1, INK);
        let mut x = left as f64;
        for (k, name) in names.iter().enumerate() {
            let ms = r.passes.get(name).copied().unwrap_or(0.0);
            let x1 = x + ms * scale;
            c.rect(x as i32, y, x1 as i32, y + bar, PALETTE[k % PALETTE.len()]);
            x = x1;
        }
        c.text(x as i32 + 4, y + 3, &short(r.gpu_frame_ms), 1, INK);
    }
    let ly = top + rows.len() as i32 * (bar + 4) + 20;
    for (k, name) in names.iter().enumerate() {
        let (lx, ry) = (10 + (k as i32 % 5) * 220, ly + (k as i32 / 5) * 16);
        c.rect(lx, ry, lx + 12, ry + 10, PALETTE[k % PALETTE.len()]);
        c.text(lx + 16, ry + 1, name, 1, INK);
    }
    c.save(&dir.join(format!("passes-{}.png", file_name(scene))))
}

/// GPU frame time against light count (log-log), tiled and brute force, for the first scene
/// that measured both.
fn light_scaling(dir: &Path, report: &Report) -> Result<()> {
    let series = |knob: &str| -> Vec<(f64, f64)> {
        let scene = report.rows.iter().find(|r| r.knob == knob).map(|r| r.scene.clone());
        let mut v: Vec<(f64, f64)> = report
            .rows
            .iter()
            .filter(|r| r.knob == knob && Some(&r.scene) == scene.as_ref())
            .filter_map(|r| r.setting.parse::<f64>().ok().map(|n| (n, r.gpu_frame_ms)))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let (tiled, brute) = (series("lights"), series("lights (brute force)"));
    if tiled.is_empty() && brute.is_empty() {
        return Ok(());
    }
    let all: Vec<(f64, f64)> = tiled.iter().chain(&brute).copied().collect();
    let xmin = all.iter().map(|p| p.0).fold(f64::INFINITY, f64::min).max(1.0);
    let xmax = all.iter().map(|p| p.0).fold(0.0, f64::max);
    let ymin = all.iter().map(|p| p.1).fold(f64::INFINITY, f64::min).max(1e-3);
    let ymax = all.iter().map(|p| p.1).fold(0.0, f64::max);
    let mut c = Canvas::new(900, 560);
    let ax = Axes::single_panel((xmin * 0.8, xmax * 1.25), (ymin * 0.8, ymax * 1.25), true, true);
    ax.draw(&mut c, &format!("GPU frame time against light count ({})", report.device), "lights", "ms");
    for (s, col, name) in [(&tiled, POINT, "tiled"), (&brute, FRONT, "brute force (culling=none)")] {
        for w in s.windows(2) {
            c.line((ax.tx(w[0].0), ax.ty(w[0].1)), (ax.tx(w[1].0), ax.ty(w[1].1)), col, 2);
        }
        for p in s.iter() {
            c.dot(ax.tx(p.0), ax.ty(p.1), 4, col);
        }
        if let Some(last) = s.last() {
            c.text(ax.tx(last.0) - 200, ax.ty(last.1) - 14, name, 1, col);
        }
    }
    c.save(&dir.join("light-scaling.png"))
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
