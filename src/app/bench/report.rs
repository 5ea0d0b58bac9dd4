//! The bench's results: the rows of bench.json, each knob's Pareto front, and the tables of
//! bench.md.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context as _, Result};
use serde::{Deserialize, Serialize};

use super::measure::{WARM_UP, WARM_UP_MAX, WARM_UP_SECONDS};

/// One setting of one knob on one scene, against its reference.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    pub scene: String,
    pub knob: String,
    pub setting: String,
    /// Median GPU ms per pass over every measured frame of every viewpoint.
    pub passes: BTreeMap<String, f64>,
    pub gpu_frame_ms: f64,
    /// 10th and 90th percentiles of the frame's GPU time.
    pub gpu_frame_p10_ms: f64,
    pub gpu_frame_p90_ms: f64,
    pub cpu_frame_ms: f64,
    /// Mean FLIP over the viewpoints (0 = identical to the reference, 1 = as different as can be).
    pub flip: f64,
    pub psnr_db: f64,
    /// The worst 32x32 tile's mean FLIP, over every viewpoint.
    pub worst_tile_flip: f64,
    /// GPU memory of targets and maps (render_targets, shadow_maps, bloom, environment).
    pub memory_bytes: u64,
    /// 10th percentile GPU ms per pass (the least disturbed frames).
    pub passes_p10: BTreeMap<String, f64>,
}

/// A whole run: bench.json.
#[derive(Serialize, Deserialize)]
pub struct Report {
    pub device: String,
    pub driver: String,
    pub date: String,
    pub size: [u32; 2],
    pub frames: u32,
    pub supersample: u32,
    pub quick: bool,
    /// Validation messages over the whole run (0 when validation was off).
    pub validation_errors: u32,
    pub validation_warnings: u32,
    pub rows: Vec<Row>,
}

/// The settings on the Pareto front of (time, error) among `rows`: none faster and more
/// accurate at once.
pub fn pareto(rows: &[&Row]) -> Vec<bool> {
    rows.iter()
        .map(|a| {
            !rows.iter().any(|b| {
                b.gpu_frame_ms <= a.gpu_frame_ms
                    && b.flip <= a.flip
                    && (b.gpu_frame_ms < a.gpu_frame_ms || b.flip < a.flip)
            })
        })
        .collect()
}

/// A run's bench.json.
pub(super) fn read(json: &Path) -> Result<Report> {
    let text = std::fs::read_to_string(json).with_context(|| format!("reading {}", json.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{} is not a bench.json", json.display()))
}

/// Writes `dir/bench.json` and `dir/bench.md` (the tables, each knob's Pareto front marked).
pub(super) fn write(dir: &Path, report: &Report) -> Result<()> {
    let json = serde_json::to_string_pretty(report)?;
    std::fs::write(dir.join("bench.json"), json).with_context(|| format!("writing {}/bench.json", dir.display()))?;
    let mut md = String::new();
    md.push_str(&format!(
        "# Bench: {} ({})\n\n{}; {}x{}, {} measured frames per viewpoint after a warm-up of {WARM_UP_SECONDS} s (at least {WARM_UP}, at most {WARM_UP_MAX} frames); reference \
         supersampled {}x in each direction. Time: median GPU frame (p10-p90). Error against the reference: FLIP \
         (mean; worst 32x32 tile) and PSNR. Memory: targets and maps. Rows marked * are on the knob's Pareto \
         front of time and FLIP.\n",
        report.device, report.driver, report.date, report.size[0], report.size[1], report.frames, report.supersample
    ));
    let mut scenes: Vec<&str> = report.rows.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    for scene in scenes {
        md.push_str(&format!("\n## {scene}\n"));
        let mut knobs: Vec<&str> = report.rows.iter().filter(|r| r.scene == scene).map(|r| r.knob.as_str()).collect();
        knobs.dedup();
        for knob in knobs {
            let rows: Vec<&Row> = report.rows.iter().filter(|r| r.scene == scene && r.knob == knob).collect();
            let front = pareto(&rows);
            md.push_str(&format!(
                "\n### {knob}\n\n| setting | GPU ms (p10-p90) | CPU ms | FLIP | worst tile | PSNR dB | memory MiB |\n| --- | --- | --- | --- | --- | --- | --- |\n"
            ));
            for (r, f) in rows.iter().zip(front) {
                md.push_str(&format!(
                    "| {}{} | {:.3} ({:.3}-{:.3}) | {:.2} | {:.4} | {:.4} | {:.1} | {:.1} |\n",
                    r.setting,
                    if f { " *" } else { "" },
                    r.gpu_frame_ms,
                    r.gpu_frame_p10_ms,
                    r.gpu_frame_p90_ms,
                    r.cpu_frame_ms,
                    r.flip,
                    r.worst_tile_flip,
                    r.psnr_db,
                    r.memory_bytes as f64 / (1024.0 * 1024.0)
                ));
            }
        }
    }
    std::fs::write(dir.join("bench.md"), md).with_context(|| format!("writing {}/bench.md", dir.display()))
}

/// The date (UTC) from the system clock, as YYYY-MM-DD.
pub(super) fn today() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let days = (secs / 86_400) as i64;
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}
