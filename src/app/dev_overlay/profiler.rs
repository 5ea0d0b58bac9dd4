//! The frame profiler (F1), laid out at the top left: a bar per pass (its median GPU time over
//! the last seconds, a mark at the worst), the CPU rows (the renderer's wait, record and
//! submit; the game's input, scripts, physics and the rest of its ticks; this overlay's own
//! layout), GPU memory by category, and the lights and draws of the last frame.

use crate::render::profile::{Snapshot, Summary};
use crate::ui::{Align, Canvas, FontFace};

/// The CPU rows after the renderer's: name and figures (None: not measured this window, e.g.
/// the game's rows in the viewer).
pub type CpuRow = (&'static str, Option<Summary>);

/// The smallest of 1, 2 and 5 times a power of ten at or above `ms`: the bars' full scale,
/// steady while the figures wobble.
fn scale_for(ms: f64) -> f64 {
    let ms = ms.max(0.01);
    let decade = 10f64.powf(ms.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * decade).find(|s| *s >= ms * 0.999_999).unwrap_or(10.0 * decade)
}

/// Memory categories on one line of the panel (a dozen, one a line, would make it tall).
const MEMORY_PER_LINE: usize = 3;

fn mib(bytes: u64) -> String {
    format!("{:.2} MiB", bytes as f64 / (1024.0 * 1024.0))
}

/// Where the next line goes and the sizes every line shares.
struct Lines {
    x: f32,
    y: f32,
    size: f32,
    line: f32,
    scale: f32,
}

impl Lines {
    fn text(&mut self, c: &mut Canvas<'_>, color: [f32; 4], text: &str) {
        c.text(FontFace::Sans, self.size, self.x, self.y, Align::Left, color, text);
        self.y += self.line;
    }

    /// A row: its name, a bar of `median` against `full` with a mark at `worst`, the numbers.
    fn bar(&mut self, c: &mut Canvas<'_>, name: &str, figures: Option<Summary>, full: f64, color: [f32; 4]) {
        let s = self.scale;
        let (bar_x, bar_w, h) = (self.x + 90.0 * s, 170.0 * s, self.line * 0.6);
        let y = self.y + self.line * 0.15;
        c.text(FontFace::Sans, self.size, self.x, self.y, Align::Left, [0.85, 0.85, 0.85, 1.0], name);
        c.rect(bar_x, y, bar_w, h, [0.12, 0.12, 0.12, 0.9]);
        let numbers = match figures {
            Some(f) => {
                let at = |ms: f64| bar_w * (ms / full).clamp(0.0, 1.0) as f32;
                c.rect(bar_x, y, at(f.median_ms), h, color);
                c.rect(bar_x + at(f.worst_ms) - 1.0 * s, y - 1.0 * s, 2.0 * s, h + 2.0 * s, [1.0, 1.0, 1.0, 0.9]);
                format!("{:.3} / {:.3}", f.median_ms, f.worst_ms)
            }
            None => "-".to_string(),
        };
        let white = [0.9, 0.9, 0.9, 1.0];
        c.text(FontFace::Sans, self.size, bar_x + bar_w + 8.0 * s, self.y, Align::Left, white, &numbers);
        self.y += self.line;
    }
}

/// Lays the profiler out from the renderer's `snap` and the app's `cpu` rows, `top` pixels
/// down.
pub fn draw(c: &mut Canvas<'_>, top: f32, snap: &Snapshot, cpu: &[CpuRow]) {
    let s = c.scale;
    let memory: Vec<String> = snap.gpu_memory_bytes.iter().map(|(k, b)| format!("{k} {}", mib(*b))).collect();
    let memory_lines: Vec<String> = memory.chunks(MEMORY_PER_LINE).map(|c| format!("  {}", c.join(", "))).collect();
    let rows = snap.passes.len() + snap.cpu.len() + cpu.len() + memory_lines.len() + 7;
    let mut l = Lines { x: 16.0 * s, y: top + 12.0 * s, size: 12.0 * s, line: 15.0 * s, scale: s };
    c.rect(8.0 * s, top + 8.0 * s, 420.0 * s, l.line * rows as f32 + 8.0 * s, [0.0, 0.0, 0.0, 0.72]);
    let (title, dim) = ([1.0, 0.85, 0.4, 1.0], [0.6, 0.6, 0.6, 1.0]);
    let frames = snap.passes.iter().filter_map(|(_, f)| f.map(|f| f.frames)).max().unwrap_or(0);
    let gpu_sum: f64 = snap.passes.iter().filter_map(|(_, f)| f.map(|f| f.median_ms)).sum();
    let window = crate::render::profile::WINDOW.as_secs_f32();
    l.text(c, title, &format!("profiler (F1): last {window:.0} s, {frames} frames, GPU {gpu_sum:.3} ms"));
    l.text(c, dim, "GPU ms per pass: median / worst");
    let gpu_full = scale_for(snap.passes.iter().filter_map(|(_, f)| f.map(|f| f.worst_ms)).fold(0.0, f64::max));
    for (name, figures) in &snap.passes {
        l.bar(c, name, *figures, gpu_full, [0.3, 0.75, 0.45, 1.0]);
    }
    l.text(c, dim, "CPU ms: renderer, then the game's ticks and this overlay");
    let renderer = snap.cpu.iter().map(|(n, f)| (*n, Some(*f)));
    let all: Vec<CpuRow> = renderer.chain(cpu.iter().copied()).collect();
    let cpu_full = scale_for(all.iter().filter_map(|(_, f)| f.map(|f| f.worst_ms)).fold(0.0, f64::max));
    for (name, figures) in &all {
        l.bar(c, name, *figures, cpu_full, [0.35, 0.55, 0.9, 1.0]);
    }
    let total: u64 = snap.gpu_memory_bytes.values().sum();
    l.text(c, dim, &format!("GPU memory: {} allocated", mib(total)));
    let white = [0.85, 0.85, 0.85, 1.0];
    for line in &memory_lines {
        l.text(c, white, line);
    }
    let lights = &snap.lights;
    let evaluations = lights.light_evaluations as f64 / 1e6;
    l.text(c, white, &format!("lights {} ({}): {evaluations:.2} M evaluated", lights.count, lights.culling));
    l.text(
        c,
        white,
        &format!("  per tile: at most {}, mean {:.1}", lights.lights_per_tile_max, lights.lights_per_tile_mean),
    );
    l.text(
        c,
        white,
        &format!(
            "draws {}: {} drawn, {} shadow casters; {} triangles",
            snap.draws, snap.draws_drawn, snap.shadow_casters_drawn, snap.triangles
        ),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bars_scale_is_a_round_number_at_or_above_the_worst() {
        for (worst, full) in [(0.7, 1.0), (1.0, 1.0), (1.2, 2.0), (3.0, 5.0), (0.031, 0.05), (70.0, 100.0), (0.0, 0.01)]
        {
            let got = scale_for(worst);
            assert!((got - full).abs() < full * 1e-9, "{worst}: {got}, not {full}");
        }
    }

    #[test]
    fn every_pass_gets_a_bar_and_unmeasured_rows_a_dash() {
        let atlas = crate::ui::Atlas::build();
        let mut c = Canvas::new(&atlas, 1280.0, 720.0, 1.0);
        let f = Summary { median_ms: 1.0, worst_ms: 2.0, frames: 10 };
        let snap = Snapshot { passes: vec![("gbuffer", Some(f)), ("bloom", None)], ..Default::default() };
        draw(&mut c, 0.0, &snap, &[("scripts", None)]);
        assert!(c.quads.len() > 100 && c.dropped == 0, "{} quads", c.quads.len());
        assert!(c.quads.iter().all(|q| q.rect.iter().all(|v| v.is_finite())));
    }
}
