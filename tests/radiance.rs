//! The lighting pass's sum and the lit view's tonemapping (shaders_glsl/include/radiance.glsl
//! and tonemap.glsl), run on the GPU by a test shader over the worst finite and non-finite
//! inputs, against f64: the sum never exceeds what a half float holds, so no finite light
//! turns into infinity in the HDR target, and a pixel that should be white is never black.

mod common;

use yamidama::app::create_context;
use yamidama::render::shader_test::run_table;
use yamidama::render::shared_constants::{HDR_MAX, TONEMAP_ACES, TONEMAP_NEUTRAL};

/// Half float's largest finite value.
const HALF_MAX: f32 = 65504.0;

#[test]
fn sums_stay_storable_and_bright_light_tonemaps_to_white() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let (nan, inf) = (f32::NAN, f32::INFINITY);
    // Terms from nothing to f32's largest: sums of several near-maximum terms are the cases
    // that used to overflow (direct clamped to 65000, then ambient and emission added).
    let terms = [0.0, 1e-3, 0.5, 1.0, 40.0, 3.0e4, 6.5e4, 65504.0, 1e5, 1e20, f32::MAX];
    let mut cases: Vec<([f32; 3], [f32; 3], [f32; 3])> = Vec::new();
    for &d in &terms {
        for &a in &[0.0, 0.5, 6.5e4, f32::MAX] {
            for &e in &terms {
                cases.push(([d, d * 0.5, 0.0], [a, a, a], [e, e, e * 0.25]));
            }
        }
    }
    // Non-finite terms: NaN is no light, +Inf the brightest, -Inf none.
    cases.push(([nan, 1.0, 2.0], [0.0; 3], [0.0; 3]));
    cases.push(([inf, 0.0, 0.0], [nan; 3], [1.0; 3]));
    cases.push(([-inf, -5.0, 0.0], [0.1; 3], [-1.0; 3]));
    let mut rows = Vec::new();
    for (k, (d, a, e)) in cases.iter().enumerate() {
        let exposure = [1.0, 0.05, 4.0][k % 3];
        let curve = if k % 2 == 0 { TONEMAP_ACES } else { TONEMAP_NEUTRAL } as f32;
        rows.push([d[0], d[1], d[2], exposure]);
        rows.push([a[0], a[1], a[2], curve]);
        rows.push([e[0], e[1], e[2], inf]);
    }
    let out = run_table(&ctx.gpu, "tests/radiance.comp", &rows, 3).expect("shader test");
    let finite = |x: f32| if x.is_nan() { 0.0 } else { f64::from(x).clamp(0.0, f64::from(HDR_MAX)) };
    for (k, (d, a, e)) in cases.iter().enumerate() {
        let [sum, stored, shown, inf_shown] = [out[9 * k], out[9 * k + 1], out[9 * k + 2], out[9 * k + 3]];
        let exposure = rows[3 * k][3];
        for c in 0..3 {
            let want = (finite(d[c]) + finite(a[c]) + finite(e[c])).min(f64::from(HDR_MAX));
            let got = f64::from(sum[c]);
            assert!((got - want).abs() <= 1e-6 * want.max(1.0), "case {k} {:?}: sum {got}, want {want}", cases[k]);
            assert!(stored[c].is_finite() && stored[c] <= HALF_MAX, "case {k}: stored as {stored:?}");
            assert!(shown[c].is_finite() && (0.0..=1.0).contains(&shown[c]), "case {k}: shown as {shown:?}");
            // Light bright enough to saturate after exposure shows as (near) white: never
            // black, whatever the terms were.
            if want * f64::from(exposure) >= 1000.0 {
                assert!(shown[c] >= 0.99, "case {k} {:?}: radiance {want} shows as {}", cases[k], shown[c]);
            }
        }
        assert!(inf_shown.iter().take(3).all(|x| *x >= 0.99), "an infinity (an overflowed blend) shows {inf_shown:?}");
    }
}
