//! The bench's plots, drawn with `app/plot.rs`'s canvas:
//! - `tradeoff-<scene>.png`: FLIP against GPU frame time, one panel per knob, the Pareto front
//!   joined;
//! - `light-scaling.png`: GPU frame time against light count, tiled and brute force;
//! - `passes-<scene>.png`: each setting's frame split into its passes.

use std::path::Path;

use anyhow::Result;

use super::report::{pareto, Report, Row};
use crate::app::plot::{nice_range, short, Axes, Canvas, FRONT, INK, PALETTE, POINT};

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
