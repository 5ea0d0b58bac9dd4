//! Image-based lighting against f64 references: the split-sum table (the real GLSL function in
//! a test shader) against a fine quadrature of our specular BRDF; the irradiance cube and the
//! prefiltered GGX levels the GPU makes, read back, against brute-force sums over every texel
//! of the sky level they were made from. And the sky cube itself: finite, its moon where the
//! scene's moonlight comes from, its mips the means of the level above.

mod common;

use common::f16_to_f32;
use glam::DVec3;
use yamidama::app::create_context;
use yamidama::render::environment::{EnvMap, Environment, PREFILTERED_LEVELS};
use yamidama::render::shader_test::run_table;
use yamidama::vk::pipeline::PipelineCache;

/// The GGX distribution and height-correlated Smith visibility, as brdf.glsl has them.
fn d_ggx(n_dot_h: f64, a: f64) -> f64 {
    let a2 = a * a;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (std::f64::consts::PI * d * d)
}

fn v_smith(n_dot_v: f64, n_dot_l: f64, a: f64) -> f64 {
    let a2 = a * a;
    let gv = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let gl = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    0.5 / (gv + gl).max(1e-12)
}

/// (A, B) by quadrature over half vectors: the integral of D V (n.l) over l, with the
/// Jacobian dl = 4 (v.h) dh, split by Schlick's (1 - v.h)^5.
fn split_sum_reference(n_dot_v: f64, roughness: f64) -> (f64, f64) {
    let a = roughness * roughness;
    let v = DVec3::new((1.0 - n_dot_v * n_dot_v).max(0.0).sqrt(), 0.0, n_dot_v);
    let (nt, np) = (600, 300);
    let (mut sa, mut sb) = (0.0, 0.0);
    for i in 0..nt {
        // Denser near the normal, where GGX is concentrated at low roughness: theta = (pi/2) u^2.
        let u = (i as f64 + 0.5) / nt as f64;
        let theta = std::f64::consts::FRAC_PI_2 * u * u;
        let dtheta = std::f64::consts::PI * u / nt as f64;
        for j in 0..np {
            let phi = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
            let dphi = std::f64::consts::TAU / np as f64;
            let h = DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            let v_dot_h = v.dot(h);
            if v_dot_h <= 0.0 {
                continue;
            }
            let l = 2.0 * v_dot_h * h - v;
            if l.z <= 0.0 {
                continue;
            }
            let f = d_ggx(h.z, a) * v_smith(n_dot_v, l.z, a) * l.z * 4.0 * v_dot_h * theta.sin() * dtheta * dphi;
            let fc = (1.0 - v_dot_h).powi(5);
            sa += (1.0 - fc) * f;
            sb += fc * f;
        }
    }
    (sa, sb)
}

#[test]
fn the_split_sum_table_matches_a_quadrature_of_the_brdf() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    // As many samples as the renderer's table takes (environment.rs, BRDF_LUT_SAMPLES).
    let mut rows = Vec::new();
    for &nv in &[0.05f32, 0.2, 0.5, 0.8, 1.0] {
        for &r in &[0.1f32, 0.25, 0.5, 0.75, 1.0] {
            rows.push([nv, r, 4096.0, 0.0]);
        }
    }
    let out = run_table(&ctx.gpu, "tests/ibl.comp", &rows, 1).expect("shader test");
    let mut worst = 0.0f64;
    for (r, o) in rows.iter().zip(&out) {
        let (a, b) = split_sum_reference(r[0] as f64, r[1] as f64);
        let (ga, gb) = (o[0] as f64, o[1] as f64);
        assert!(ga.is_finite() && gb.is_finite() && ga >= 0.0 && gb >= 0.0, "{r:?}: {o:?}");
        // A + B is the lobe's directional albedo (F0 = 1): never above 1.
        assert!(ga + gb <= 1.0 + 1e-3, "{r:?}: A + B = {}", ga + gb);
        let err = (ga - a).abs().max((gb - b).abs());
        worst = worst.max(err);
        assert!(err < 0.015, "n.v {} roughness {}: GPU ({ga:.4}, {gb:.4}), reference ({a:.4}, {b:.4})", r[0], r[1]);
    }
    eprintln!("split-sum table: worst absolute error {worst:.4} over {} points", rows.len());
    common::assert_context_clean(ctx);
}

/// A cube level as (size, texels in face order).
fn level(env: &mut Environment, map: EnvMap, lvl: u32) -> (usize, Vec<[f64; 3]>) {
    let size = ((env.size_of(map).0 >> lvl).max(1)) as usize;
    let bytes = env.read_level(map, lvl).expect("read back");
    let texels = bytes
        .chunks_exact(8)
        .map(|c| {
            let h = |i: usize| f16_to_f32(u16::from_le_bytes([c[i], c[i + 1]])) as f64;
            [h(0), h(2), h(4)]
        })
        .collect();
    (size, texels)
}

/// The direction through a texel's centre and its solid angle (the spec's face layout).
fn texel_direction(face: usize, x: usize, y: usize, size: usize) -> (DVec3, f64) {
    let u = (x as f64 + 0.5) / size as f64 * 2.0 - 1.0;
    let v = (y as f64 + 0.5) / size as f64 * 2.0 - 1.0;
    let d = match face {
        0 => DVec3::new(1.0, -v, -u),
        1 => DVec3::new(-1.0, -v, u),
        2 => DVec3::new(u, 1.0, v),
        3 => DVec3::new(u, -1.0, -v),
        4 => DVec3::new(u, -v, 1.0),
        _ => DVec3::new(-u, -v, -1.0),
    };
    let solid = 4.0 / (size * size) as f64 / (1.0 + u * u + v * v).powf(1.5);
    (d.normalize(), solid)
}

fn luminance(c: [f64; 3]) -> f64 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

#[test]
fn environment_maps_match_brute_force_sums_over_the_sky() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let cache = PipelineCache::load(&ctx.gpu).expect("pipeline cache");
    let moon = DVec3::new(-0.35, 0.55, 0.75).normalize();
    let mut env = Environment::new(&ctx.gpu, &cache, moon.as_vec3(), 64, true, true).expect("environment");
    let (sky_size, sky_levels) = env.size_of(EnvMap::Sky);
    assert_eq!((sky_size, sky_levels), (64, 7));

    // The sky: finite, brightest towards the moon, each level the mean of the one above.
    let (s0, sky0) = level(&mut env, EnvMap::Sky, 0);
    assert!(sky0.iter().flatten().all(|x| x.is_finite() && *x >= 0.0));
    let brightest = (0..sky0.len()).max_by(|a, b| luminance(sky0[*a]).total_cmp(&luminance(sky0[*b]))).unwrap();
    let (f, y, x) = (brightest / (s0 * s0), brightest / s0 % s0, brightest % s0);
    let (dir, _) = texel_direction(f, x, y, s0);
    assert!(dir.dot(moon) > 0.99, "the brightest texel looks along {dir}, the moon is at {moon}");
    let (s1, sky1) = level(&mut env, EnvMap::Sky, 1);
    for face in 0..6 {
        for (y, x) in [(0, 0), (5, 9), (s1 - 1, s1 - 1), (13, 2)] {
            let t = |f: usize, yy: usize, xx: usize| sky0[f * s0 * s0 + yy * s0 + xx];
            let mean: Vec<f64> = (0..3)
                .map(|c| {
                    (t(face, 2 * y, 2 * x)[c]
                        + t(face, 2 * y + 1, 2 * x)[c]
                        + t(face, 2 * y, 2 * x + 1)[c]
                        + t(face, 2 * y + 1, 2 * x + 1)[c])
                        / 4.0
                })
                .collect();
            let got = sky1[face * s1 * s1 + y * s1 + x];
            for c in 0..3 {
                assert!(
                    (got[c] - mean[c]).abs() <= 2e-3 * mean[c].max(0.05),
                    "level 1 {face} ({x},{y}): {got:?} vs {mean:?}"
                );
            }
        }
    }

    // Irradiance (E / pi) against the exact cosine-weighted sum over the level it was made from.
    let low = sky_levels - 5;
    let (sl, sky_low) = level(&mut env, EnvMap::Irradiance, 0);
    let (ss, source) = level(&mut env, EnvMap::Sky, low);
    let mut worst_irr = 0.0f64;
    for face in 0..6 {
        for (y, x) in [(3, 3), (16, 16), (28, 7), (0, 31)] {
            let (n, _) = texel_direction(face, x, y, sl);
            let mut sum = [0.0; 3];
            let mut weight = 0.0;
            for (i, t) in source.iter().enumerate() {
                let (d, dw) = texel_direction(i / (ss * ss), i % ss, i / ss % ss, ss);
                let c = n.dot(d);
                if c > 0.0 {
                    for k in 0..3 {
                        sum[k] += t[k] * c * dw;
                    }
                    weight += c * dw;
                }
            }
            let want: Vec<f64> = sum.iter().map(|s| s / weight).collect();
            let got = sky_low[face * sl * sl + y * sl + x];
            for k in 0..3 {
                let err = (got[k] - want[k]).abs() / want[k].max(0.01);
                worst_irr = worst_irr.max(err);
                assert!(err < 0.05, "irradiance face {face} ({x},{y}) channel {k}: {} vs {}", got[k], want[k]);
            }
        }
    }

    // Prefiltered levels (n = v = r) against the GGX-weighted sum over the sky's level 0.
    let mut worst_pre = 0.0f64;
    for lvl in 1..PREFILTERED_LEVELS {
        let roughness = lvl as f64 / (PREFILTERED_LEVELS - 1) as f64;
        let a = roughness * roughness;
        let (sp, pre) = level(&mut env, EnvMap::Prefiltered, lvl);
        for face in [0, 2, 4, 5] {
            for (fy, fx) in [(0.5, 0.5), (0.2, 0.7), (0.9, 0.1)] {
                let (x, y) = (((fx * sp as f64) as usize).min(sp - 1), ((fy * sp as f64) as usize).min(sp - 1));
                let (n, _) = texel_direction(face, x, y, sp);
                let mut sum = [0.0; 3];
                let mut weight = 0.0;
                for (i, t) in sky0.iter().enumerate() {
                    let (l, dw) = texel_direction(i / (s0 * s0), i % s0, i / s0 % s0, s0);
                    let n_dot_l = n.dot(l);
                    if n_dot_l <= 0.0 {
                        continue;
                    }
                    let h = (n + l).normalize();
                    // pdf of l for v = n is D(h) / 4; weighted by n.l as the shader does.
                    let w = d_ggx(n.dot(h), a) * 0.25 * n_dot_l * dw;
                    for k in 0..3 {
                        sum[k] += t[k] * w;
                    }
                    weight += w;
                }
                let want = luminance([sum[0] / weight, sum[1] / weight, sum[2] / weight]);
                let got = luminance(pre[face * sp * sp + y * sp + x]);
                let err = (got - want).abs() / want.max(0.02);
                worst_pre = worst_pre.max(err);
                assert!(err < 0.15, "prefiltered level {lvl} (roughness {roughness}) face {face}: {got} vs {want}");
            }
        }
    }
    eprintln!("irradiance: worst relative error {worst_irr:.4}; prefiltered: worst relative error {worst_pre:.4}");
    drop(env);
    drop(cache);
    common::assert_context_clean(ctx);
}
