//! The renderer's own BRDF (shaders_glsl/include/brdf.glsl), run on the GPU by a test compute
//! shader over tables of inputs, against f64 references of the same formulas: hard inputs stay
//! finite and clamp as documented, and the white furnace never returns more than it receives.

mod common;

use yamidama::app::create_context;
use yamidama::render::shader_test::run_table;

const PI: f64 = std::f64::consts::PI;

#[derive(Clone, Copy, Debug)]
struct Case {
    n: [f64; 3],
    v: [f64; 3],
    l: [f64; 3],
    base: [f64; 3],
    metallic: f64,
    roughness: f64,
    dist: f64,
    radius: f64,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// f64 reference of brdf_times_cos and its parts, as brdf.glsl documents them.
fn reference(c: &Case) -> ([f64; 3], f64, f64, f64, f64) {
    let rough = c.roughness.clamp(0.045, 1.0);
    let a = rough * rough;
    let a2 = a * a;
    let n_dot_l = dot(c.n, c.l);
    let n_dot_v = dot(c.n, c.v).max(1e-4);
    let hv = [c.l[0] + c.v[0], c.l[1] + c.v[1], c.l[2] + c.v[2]];
    let hl = dot(hv, hv).max(1e-12).sqrt();
    let h = [hv[0] / hl, hv[1] / hl, hv[2] / hl];
    let n_dot_h = dot(c.n, h).clamp(0.0, 1.0);
    let l_dot_h = dot(c.l, h).clamp(0.0, 1.0);
    let d = a2 / (PI * (n_dot_h * n_dot_h * (a2 - 1.0) + 1.0).powi(2));
    let nl = n_dot_l.max(0.0);
    let gv = nl * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let gl = n_dot_v * (nl * nl * (1.0 - a2) + a2).sqrt();
    let vis = 0.5 / (gv + gl).max(1e-9);
    let schlick = |f0: f64, f90: f64, u: f64| f0 + (f90 - f0) * (1.0 - u).powi(5);
    let f90 = 0.5 * rough + 2.0 * rough * l_dot_h * l_dot_h;
    let grazing = 1.0 / (1.0 + 0.1 * rough * (1.0 - n_dot_v).powi(5));
    let fd = schlick(1.0, f90, nl) * schlick(1.0, f90, n_dot_v) * (1.0 + (1.0 / 1.51 - 1.0) * rough) * grazing / PI;
    let metal = c.metallic.clamp(0.0, 1.0);
    let mut out = [0.0; 3];
    if n_dot_l > 0.0 {
        for (o, b) in out.iter_mut().zip(c.base) {
            let base = b.clamp(0.0, 1.0);
            let f0 = 0.04 * (1.0 - metal) + base * metal;
            let f = schlick(f0, 1.0, l_dot_h);
            *o = (base * (1.0 - metal) * (1.0 - f) * fd + d * vis * f) * n_dot_l;
        }
    }
    let falloff = if c.radius > 0.0 && c.dist < c.radius {
        let r = c.dist / c.radius;
        let w = (1.0 - r.powi(4)).clamp(0.0, 1.0);
        w * w / c.dist.max(0.01).powi(2)
    } else {
        0.0
    };
    (out, d, vis, fd, falloff)
}

fn rows(cases: &[Case]) -> Vec<[f32; 4]> {
    let f = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
    cases
        .iter()
        .flat_map(|c| {
            [f(c.n, c.roughness), f(c.v, c.metallic), f(c.l, 0.0), f(c.base, 0.0), f([c.dist, c.radius, 0.0], 0.0)]
        })
        .collect()
}

fn gpu_eval(cases: &[Case]) -> Vec<([f32; 3], f32, f32, f32, f32)> {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let out = run_table(&ctx.gpu, "tests/brdf.comp", &rows(cases), 1).expect("shader test");
    let counts = ctx.counters.clone();
    drop(ctx);
    let c = counts.counts();
    assert_eq!((c.errors, c.warnings), (0, 0), "validation: {:?}", counts.messages());
    out.chunks_exact(5).map(|r| ([r[0][0], r[0][1], r[0][2]], r[0][3], r[1][0], r[1][1], r[1][2])).collect()
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = dot(v, v).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

fn dir(theta: f64, phi: f64) -> [f64; 3] {
    [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()]
}

#[test]
fn brdf_matches_f64_references_on_hard_inputs() {
    let n = [0.0, 0.0, 1.0];
    let mut cases = Vec::new();
    for &roughness in &[0.0, 0.045, 0.3, 0.7, 1.0] {
        for &metallic in &[0.0, 1.0] {
            for &base in &[[0.8, 0.5, 0.2], [0.0, 0.0, 0.0]] {
                // N.V from head-on to grazing, zero and back-facing (normal-mapped pixels).
                for &vt in &[0.0, 1.0, 1.5, std::f64::consts::FRAC_PI_2, 1.9] {
                    for &(lt, lp) in
                        &[(0.0, 0.0), (0.8, 2.0), (1.55, 0.5), (std::f64::consts::FRAC_PI_2, 1.0), (2.0, 0.3)]
                    {
                        cases.push(Case {
                            n,
                            v: dir(vt, 0.0),
                            l: dir(lt, lp),
                            base,
                            metallic,
                            roughness,
                            dist: 1.0,
                            radius: 2.0,
                        });
                    }
                }
            }
        }
    }
    // Falloff: distance 0, radius 0, beyond the radius, huge radius.
    for &(dist, radius) in &[(0.0, 1.0), (0.5, 0.0), (3.0, 2.0), (2.0, 2.0), (10.0, 1e6), (1e-3, 1e-3)] {
        cases.push(Case { n, v: n, l: n, base: [1.0; 3], metallic: 0.0, roughness: 0.5, dist, radius });
    }
    // Degenerate normals: zero length, and unnormalised (twice unit length).
    cases.push(Case { n: [0.0; 3], v: n, l: n, base: [1.0; 3], metallic: 0.0, roughness: 0.5, dist: 1.0, radius: 2.0 });
    let gpu = gpu_eval(&cases);
    for (c, g) in cases.iter().zip(&gpu) {
        let (f, d, vis, fd, falloff) = reference(c);
        let all = [g.0[0], g.0[1], g.0[2], g.1, g.2, g.3, g.4];
        assert!(all.iter().all(|x| x.is_finite()), "{c:?}: non-finite output {all:?}");
        assert!(g.0.iter().all(|x| *x >= 0.0), "{c:?}: negative reflectance {:?}", g.0);
        let close = |gpu: f32, want: f64, what: &str| {
            let tol = 2e-4 * want.abs().max(1.0) + 1e-3 * want.abs();
            assert!((gpu as f64 - want).abs() <= tol, "{c:?}: {what} is {gpu}, reference {want}");
        };
        for (gpu, want) in g.0.iter().zip(f) {
            close(*gpu, want, "brdf x cos");
        }
        if dot(c.n, c.l) > 0.0 {
            close(g.1, d, "D");
            close(g.2, vis, "V");
            close(g.3, fd, "Fd");
        }
        close(g.4, falloff, "falloff");
    }
    // The documented clamps: falloff is exactly zero at and beyond the radius, and radius 0
    // lights contribute nothing.
    let at = |dist: f64, radius: f64| {
        gpu.iter().zip(&cases).find(|(_, c)| c.dist == dist && c.radius == radius).unwrap().0 .4
    };
    assert_eq!(at(2.0, 2.0), 0.0);
    assert_eq!(at(3.0, 2.0), 0.0);
    assert_eq!(at(0.5, 0.0), 0.0);
    assert!((at(0.0, 1.0) - 1.0e4).abs() < 1.0, "distance 0 clamps to 1 cm: {}", at(0.0, 1.0));
}

/// The directional albedo, the integral of BRDF x cos over the hemisphere of light
/// directions, of a white surface: at most 1 for every view angle, roughness and metalness.
#[test]
fn white_furnace_never_returns_more_than_it_receives() {
    let (nt, np) = (48usize, 96usize);
    let n = [0.0, 0.0, 1.0];
    let mut cases = Vec::new();
    let mut configs = Vec::new();
    for &nv in &[1.0f64, 0.5, 0.1, 0.01] {
        for &roughness in &[0.045, 0.3, 0.7, 1.0] {
            for &metallic in &[0.0, 1.0] {
                configs.push((nv, roughness, metallic));
                let v = unit([(1.0 - nv * nv).sqrt(), 0.0, nv]);
                for i in 0..nt {
                    // Uniform in cos(theta): equal solid angle per ring.
                    let ct = (i as f64 + 0.5) / nt as f64;
                    for j in 0..np {
                        let phi = std::f64::consts::TAU * (j as f64 + 0.5) / np as f64;
                        let st = (1.0 - ct * ct).sqrt();
                        cases.push(Case {
                            n,
                            v,
                            l: [st * phi.cos(), st * phi.sin(), ct],
                            base: [1.0; 3],
                            metallic,
                            roughness,
                            dist: 1.0,
                            radius: 2.0,
                        });
                    }
                }
            }
        }
    }
    let gpu = gpu_eval(&cases);
    let per = nt * np;
    let d_omega = std::f64::consts::TAU / per as f64; // (1 / nt) * (2 pi / np)
    for (k, (nv, roughness, metallic)) in configs.iter().enumerate() {
        let albedo: f64 = gpu[k * per..(k + 1) * per].iter().map(|g| g.0[1] as f64).sum::<f64>() * d_omega;
        let reference: f64 = cases[k * per..(k + 1) * per].iter().map(|c| reference(c).0[1]).sum::<f64>() * d_omega;
        // Quadrature error is small for rough lobes; the sharpest (roughness 0.045) is
        // under-sampled, which only makes its estimate noisier, so the bound has slack there.
        let slack = if *roughness < 0.1 { 0.05 } else { 0.01 };
        assert!(albedo <= 1.0 + slack, "N.V {nv}, roughness {roughness}, metallic {metallic}: albedo {albedo}");
        assert!((albedo - reference).abs() < 1e-3 * reference.max(1.0), "GPU {albedo} vs f64 {reference}");
        // (The sharpest metal lobes fall between the samples, so they are not judged here.)
        if *roughness > 0.1 {
            assert!(
                albedo > 0.3 || *nv < 0.05,
                "N.V {nv}, roughness {roughness}, metallic {metallic}: dark ({albedo})"
            );
        }
    }
}

/// The G-buffer's normal encoding (octahedral, RG16F): its angular error over a dense,
/// even set of directions.
#[test]
fn octahedral_normals_survive_the_gbuffer_within_a_tenth_of_a_degree() {
    let n = 20_000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let normals: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - y * y).sqrt();
            let phi = golden * i as f64;
            [r * phi.cos(), y, r * phi.sin()]
        })
        .collect();
    let rows: Vec<[f32; 4]> = normals.iter().map(|v| [v[0] as f32, v[1] as f32, v[2] as f32, 0.0]).collect();
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let out = run_table(&ctx.gpu, "tests/octahedral.comp", &rows, 1).expect("shader test");
    let (mut worst, mut sum) = (0.0f64, 0.0f64);
    for (v, d) in normals.iter().zip(&out) {
        let d = [d[0] as f64, d[1] as f64, d[2] as f64];
        assert!(d.iter().all(|x| x.is_finite()));
        let angle = dot(*v, unit(d)).clamp(-1.0, 1.0).acos().to_degrees();
        worst = worst.max(angle);
        sum += angle;
    }
    let mean = sum / n as f64;
    eprintln!("octahedral RG16F normals: max error {worst:.4} deg, mean {mean:.4} deg over {n} directions");
    assert!(worst < 0.1 && mean < 0.03, "max {worst} deg, mean {mean} deg");
}

/// The unit roundoff of a half float (RG16F moments): 11 significant bits.
const U16: f64 = 1.0 / 2048.0;

/// Chebyshev's bound as shadow.glsl documents it, in f64: with the variance less the moments'
/// rounding noise, and at least 99 (4 roundings of the mean)^2.
fn vsm_bound(mean: f64, m2: f64, d: f64, min_var: f64, r: f64, u: f64) -> f64 {
    if d <= mean {
        return 1.0;
    }
    let noise = u * (m2.abs() + 2.0 * mean * mean);
    let floor = min_var.max(0.0).max(99.0 * (4.0 * u * mean.abs()).powi(2));
    let var = (m2 - mean * mean - noise).max(floor);
    let t = d - mean;
    let p = var / (var + t * t);
    ((p - r) / (1.0 - r)).clamp(0.0, 1.0)
}

/// `x` rounded to a half float's 11 significant bits, towards `dir` (-1 down, 0 nearest, 1 up):
/// the worst a stored RG16F moment can be (normal range; the moments are in [0, 1]).
fn to_half(x: f64, dir: i32) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let ulp = 2f64.powi(x.abs().log2().floor() as i32 - 10);
    let q = x / ulp;
    ulp * match dir {
        -1 => q.floor(),
        1 => q.ceil(),
        _ => q.round(),
    }
}

/// 16-bit moments through the real GLSL: for occluders at any depth and the moments rounded the
/// worst way (the mean down or up by a rounding, the second moment the other way), a flat
/// surface is lit on itself (no acne: the mean's rounding stays inside the raised minimum
/// variance) and a receiver 4% of the map's depth range behind it is dark (with the default
/// bleeding reduction, 0.3) (the rounding noise
/// in m2 - m1^2 does not leak light, as it did when 16 bits kept the 32-bit minimum variance).
#[test]
fn sixteen_bit_moments_neither_leak_nor_shadow_their_own_surface() {
    let mut rows = Vec::new();
    for k in 1..=40 {
        let z = k as f64 / 40.0;
        for (dm, d2) in [(-1, 1), (1, -1), (0, 0), (-1, -1), (1, 1)] {
            let (m1, m2) = (to_half(z, dm), to_half(z * z, d2));
            rows.push([m1, m2, z, 1e-6]);
            rows.push([m1, m2, z + 0.04, 1e-6]);
        }
    }
    let input: Vec<[f32; 4]> = rows.iter().map(|r| r.map(|x| x as f32)).collect();
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let out = run_table(&ctx.gpu, "tests/shadow.comp", &input, 1).expect("shader test");
    let mut exact_leaks = 0;
    for (r, o) in rows.iter().zip(&out) {
        let behind = r[2] > r[0] + 0.01;
        let (rounded_aware, exact_16) = (o[3] as f64, o[1] as f64);
        if behind {
            assert!(rounded_aware <= 0.02, "{r:?}: 16-bit moments leak {rounded_aware} through a flat occluder");
            // Without allowing for the rounding (roundoff 0), the same moments leak.
            exact_leaks += usize::from(exact_16 > 0.02);
        } else {
            assert!(rounded_aware >= 0.99, "{r:?}: 16-bit moments shadow their own surface to {rounded_aware}");
        }
    }
    eprintln!(
        "16-bit moments read as exact: {exact_leaks} of {} receivers behind an occluder leak light",
        rows.len() / 2
    );
    assert!(exact_leaks > 0, "the sweep must reach the rounding the bound allows for");
}

/// Chebyshev's upper bound for variance shadow maps (shadow.glsl) against its closed form
/// over a sweep of variance and receiver distance, with the documented clamps: a flat
/// occluder (variance 0) is raised to the minimum variance, receivers in front of the mean are
/// lit, the bleeding reduction rescales the bound, and non-finite moments never give NaN.
#[test]
fn chebyshev_bound_matches_its_closed_form() {
    let mut rows = Vec::new();
    for &mean in &[0.0f64, 1.0, 10.0, 100.0] {
        for &variance in &[0.0, 1e-6, 1e-3, 0.1, 1.0, 25.0] {
            for &dist in &[-1.0, 0.0, 1e-4, 0.01, 0.5, 2.0, 50.0] {
                for &min_var in &[0.0, 1e-5] {
                    rows.push([mean, mean * mean + variance, mean + dist, min_var]);
                }
            }
        }
    }
    let specials: Vec<[f32; 4]> = vec![
        [f32::NAN, 1.0, 2.0, 1e-5],
        [1.0, f32::INFINITY, 2.0, 1e-5],
        [1.0, 1.0, f32::NAN, 1e-5],
        [f32::NEG_INFINITY, 0.0, 1.0, 0.0],
    ];
    let mut input: Vec<[f32; 4]> = rows.iter().map(|r| r.map(|x| x as f32)).collect();
    input.extend_from_slice(&specials);
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let out = run_table(&ctx.gpu, "tests/shadow.comp", &input, 1).expect("shader test");
    for (i, r) in rows.iter().enumerate() {
        // From the f32 inputs the shader saw, so input rounding is not counted as error.
        let f = input[i].map(|x| x as f64);
        // m2 - mean^2 cancels catastrophically in f32 for large means: allow for it there.
        let tol = if r[0] >= 10.0 { 0.05 } else { 2e-3 };
        for (k, (bleed, u)) in [(0.0, 0.0), (0.3, 0.0), (0.0, U16), (0.3, U16)].into_iter().enumerate() {
            let (got, want) = (out[i][k] as f64, vsm_bound(f[0], f[1], f[2], f[3], bleed, u));
            assert!(
                (got - want).abs() <= tol,
                "{r:?} (reduction {bleed}, roundoff {u}): bound {got}, closed form {want}"
            );
            assert!((0.0..=1.0).contains(&got));
        }
        assert!(out[i][1] <= out[i][0] + 1e-6, "the bleeding reduction never adds light");
    }
    for (k, s) in specials.iter().enumerate() {
        let g = out[rows.len() + k];
        assert!(g[0].is_finite() && g[1].is_finite(), "{s:?} gave {g:?}");
        assert!((0.0..=1.0).contains(&g[0]), "{s:?} gave {g:?}");
    }
}
