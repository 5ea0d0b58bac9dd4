//! Shared by the integration tests: validated device options and message checks.
#![allow(dead_code)]

use yamidama::app::headless::RenderArgs;
use yamidama::app::DeviceOptions;
use yamidama::render::stats::Stats;

/// Validation on (with synchronization validation), and required: a machine without the
/// layer fails the test instead of silently skipping the checks.
pub fn validated() -> DeviceOptions {
    DeviceOptions { validation: true, require_validation: true, ..Default::default() }
}

pub fn small_render(width: u32, height: u32) -> RenderArgs {
    RenderArgs { width, height, frames: 3, device: validated(), ..Default::default() }
}

pub fn assert_no_validation_messages(stats: &Stats, messages: &[String]) {
    assert!(stats.validation.enabled, "validation must be on in tests");
    assert_eq!(
        (stats.validation.errors, stats.validation.warnings),
        (0, 0),
        "validation messages:\n{}",
        messages.join("\n---\n")
    );
}
