//! Headless renders of the built-in scene on whatever Vulkan device exists (lavapipe in CI),
//! checked by properties, with validation counting.

mod common;

use common::{assert_no_validation_messages, f16_to_f32, small_render};
use yamidama::app::headless::{render, render_scene};
use yamidama::render::frame_data::View;

fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

#[test]
fn demo_frame_is_plausible_and_validation_clean() {
    let (w, h) = (96u32, 64u32);
    let args = small_render(w, h);
    let targets = ["depth", "gbuffer.normal", "gbuffer.albedo", "hdr"];
    let out = render(&args, &targets).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);

    // The image is not uniform: geometry, sky and shading differ.
    let px: Vec<[u8; 4]> = out.image.pixels().map(|p| p.0).collect();
    let distinct: std::collections::HashSet<_> = px.iter().collect();
    assert!(distinct.len() > 50, "only {} distinct colours", distinct.len());
    assert!(px.iter().all(|p| p[3] == 255), "output must be opaque");

    let get = |id| &out.targets.iter().find(|(t, _)| *t == id).expect("target read").1;
    let depth = f32s(get("depth"));
    assert_eq!(depth.len(), (w * h) as usize);
    // The camera looks slightly down at a floor under an open sky: the top row is sky (far
    // plane, depth exactly 0 with reversed Z), the bottom row is floor (0 < depth <= 1).
    let row = |y: u32| &depth[(y * w) as usize..((y + 1) * w) as usize];
    assert!(row(0).iter().all(|d| *d == 0.0), "top row should be sky: {:?}", row(0));
    assert!(row(h - 1).iter().all(|d| *d > 0.0 && *d <= 1.0), "bottom row should be floor: {:?}", row(h - 1));
    assert!(depth.iter().all(|d| d.is_finite() && (0.0..=1.0).contains(d)));

    // Floor normals (bottom row) decode to +Y; the octahedral encoding of +Y is (0, 1)
    // in the xy of the map... (for n.z >= 0 the encoding is n.xy / |n|_1).
    let normals: Vec<u16> = get("gbuffer.normal").chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]])).collect();
    let centre_bottom = ((h - 1) * w + w / 2) as usize;
    let (nx, ny) = (f16_to_f32(normals[2 * centre_bottom]), f16_to_f32(normals[2 * centre_bottom + 1]));
    assert!(nx.abs() < 0.01 && (ny - 1.0).abs() < 0.01, "floor normal encodes as ({nx}, {ny})");

    // Albedo of the floor is the stone colour, written as sRGB: about (0.20, 0.19, 0.18) linear.
    let albedo = get("gbuffer.albedo");
    let a = &albedo[4 * centre_bottom..4 * centre_bottom + 4];
    let lin = |b: u8| {
        let c = b as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    assert!((lin(a[0]) - 0.20).abs() < 0.02 && (lin(a[2]) - 0.18).abs() < 0.02, "floor albedo {a:?}");

    // No NaN or Inf anywhere in the HDR target.
    let hdr: Vec<f32> = get("hdr").chunks_exact(2).map(|c| f16_to_f32(u16::from_le_bytes([c[0], c[1]]))).collect();
    assert!(hdr.iter().all(|v| v.is_finite()), "HDR target holds NaN/Inf");

    // Every pass has a GPU time, measured over the frames.
    let names: Vec<_> = out.stats.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["gbuffer", "lighting", "forward", "post", "post_copy", "readback"]);
    for p in &out.stats.passes {
        let ms = p.gpu_ms.unwrap_or_else(|| panic!("pass {} has no GPU time", p.name));
        assert!(ms.is_finite() && ms >= 0.0 && p.samples >= 1, "{}: {ms} ms over {} frames", p.name, p.samples);
    }
    assert!(out.stats.gpu_memory_bytes.get("render_targets").copied().unwrap_or(0) > 0);
    assert_eq!(out.stats.frames, 3);
}

#[test]
fn debug_views_show_gbuffer_channels() {
    let mut images = Vec::new();
    for view in [View::Lit, View::Albedo, View::Normal, View::Depth] {
        let mut args = small_render(48, 32);
        args.frames = 1;
        args.view = view;
        let out = render(&args, &[]).expect("render");
        assert_no_validation_messages(&out.stats, &out.validation_messages);
        images.push((view, out.image));
    }
    for i in 0..images.len() {
        for j in i + 1..images.len() {
            assert_ne!(images[i].1, images[j].1, "{:?} and {:?} look the same", images[i].0, images[j].0);
        }
    }
    // In the normal view the floor (bottom centre) faces +Y: n * 0.5 + 0.5 = (0.5, 1.0, 0.5),
    // shown as the bytes (128, 255, 128): data views show the stored value, not sRGB-encoded.
    let (_, normal) = &images[2];
    let p = normal.get_pixel(24, 31).0;
    assert!(p[1] >= 253 && (126..=130).contains(&p[0]) && (126..=130).contains(&p[2]), "floor normal colour {p:?}");
    // In the depth view the sky is black.
    let (_, depth) = &images[3];
    assert_eq!(depth.get_pixel(24, 0).0, [0, 0, 0, 255]);
}

#[test]
fn a_scene_without_sky_never_creates_the_sky_pass() {
    let mut scene = yamidama::scene::demo::demo();
    scene.effects.clear();
    let mut args = small_render(48, 32);
    args.frames = 1;
    let out = render_scene(&scene, &args, &[]).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    let names: Vec<_> = out.stats.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["gbuffer", "lighting", "post", "post_copy", "readback"]);
    assert!(out.stats.effects.is_empty());
    // With no sky the empty pixels stay black; with it they are not.
    assert_eq!(out.image.get_pixel(24, 0).0, [0, 0, 0, 255]);
    let with_sky = render(&args, &[]).expect("render");
    assert_ne!(with_sky.image.get_pixel(24, 0).0, [0, 0, 0, 255]);
}

/// Resizing while frames are in flight replaces every target; the old ones must stay alive
/// until the frames using them finish (deferred release), or validation reports use-after-free.
#[test]
fn resizing_mid_flight_releases_old_targets_safely() {
    use yamidama::app::create_context;
    use yamidama::render::frame_data::Camera;
    use yamidama::render::{OutputKind, Renderer, RendererOptions};

    let ctx = create_context(&common::validated(), Vec::new(), false).expect("device");
    let counters = ctx.counters.clone();
    let scene = yamidama::scene::demo::demo();
    let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    let sizes = [(40, 30), (64, 20), (17, 33), (40, 30)];
    {
        let mut r = Renderer::new(
            &ctx.gpu,
            &scene,
            RendererOptions {
                width: sizes[0].0,
                height: sizes[0].1,
                output: OutputKind::Offscreen,
                view: View::Lit,
                settings: Default::default(),
                overlay: None,
            },
        )
        .expect("renderer");
        let memory_before = r.stats().gpu_memory_bytes.get("render_targets").copied();
        for (w, h) in sizes.iter().skip(1).copied() {
            r.render_offscreen(&camera).expect("frame");
            r.render_offscreen(&camera).expect("frame");
            // No wait: the two frames above may still be running.
            r.resize(w, h, &[]).expect("resize");
            r.render_offscreen(&camera).expect("frame");
            let img = r.read_output().expect("read");
            assert_eq!(img.dimensions(), (w, h));
        }
        // Back at the first size with everything finished: the old targets were freed.
        assert_eq!(r.stats().gpu_memory_bytes.get("render_targets").copied(), memory_before);
    }
    drop(ctx);
    let c = counters.counts();
    assert_eq!((c.errors, c.warnings), (0, 0), "{}", counters.messages().join("\n---\n"));
}

/// The shading tests' stage: a 50 m floor seen from 3 m straight above, under an overhead sun.
fn floor_scene(
    material: yamidama::scene::Material,
    images: Vec<yamidama::scene::ImageData>,
    ambient: f32,
) -> yamidama::scene::Scene {
    use glam::{Mat4, Vec3};
    use yamidama::scene::{meshgen, CameraStart, Draw, Scene, Sun};
    Scene {
        name: "floor test".into(),
        meshes: vec![meshgen::plane()],
        draws: vec![Draw {
            anim: None,
            morph_weights: Vec::new(),
            mesh: 0,
            transform: Mat4::from_scale(Vec3::splat(50.0)),
            material,
        }],
        images,
        sun: Sun { direction: Vec3::Y, color: Vec3::ONE, ambient },
        camera: CameraStart { position: Vec3::new(0.0, 3.0, 0.01), target: Vec3::ZERO, fov_y_degrees: 60.0 },
        effects: Default::default(),
        lights: Vec::new(),
        spawns: Vec::new(),
        collision_draws: Vec::new(),
        triggers: Vec::new(),
        models: Vec::new(),
        rigs: Vec::new(),
    }
}

/// A uniform 1x1 linear texture and the reference to it as image 0.
fn solid_texture(px: [u8; 4]) -> (Vec<yamidama::scene::ImageData>, Option<yamidama::scene::TextureRef>) {
    use yamidama::scene::{ImageData, SamplerDesc, TextureRef, UvTransform};
    let image = ImageData { name: "solid".into(), width: 1, height: 1, rgba8: px.to_vec(), srgb: false };
    (
        vec![image],
        Some(TextureRef { image: 0, sampler: SamplerDesc::default(), tex_coord: 0, transform: UvTransform::IDENTITY }),
    )
}

/// The centre pixel of a one-frame 16x16 render, with zero validation messages.
fn centre_pixel(
    scene: &yamidama::scene::Scene,
    configure: impl FnOnce(&mut yamidama::app::headless::RenderArgs),
) -> [u8; 4] {
    let mut args = small_render(16, 16);
    args.frames = 1;
    configure(&mut args);
    let out = render_scene(scene, &args, &[]).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    out.image.get_pixel(8, 8).0
}

/// Unlit materials show their base colour whatever the lights do; emission adds to lit ones.
#[test]
fn unlit_and_emissive_materials() {
    use glam::Vec3;
    use yamidama::scene::Material;
    let scene_with = |material: Material| floor_scene(material, Vec::new(), 1.0);
    let centre = |scene: &yamidama::scene::Scene, sun: f32| centre_pixel(scene, |a| a.settings.sun_intensity = sun);
    let unlit = scene_with(Material { unlit: true, ..Material::dielectric(Vec3::new(0.5, 0.2, 0.1), 0.5) });
    let (dark, bright) = (centre(&unlit, 0.0), centre(&unlit, 8.0));
    assert_eq!(dark, bright, "an unlit material must not change with the sun");
    let lit = scene_with(Material::dielectric(Vec3::new(0.5, 0.2, 0.1), 0.5));
    assert_ne!(centre(&lit, 0.0), centre(&lit, 8.0), "a lit one does");
    let glowing =
        scene_with(Material { emissive: Vec3::new(0.0, 2.0, 0.0), ..Material::dielectric(Vec3::splat(0.1), 0.5) });
    let (g, l) = (centre(&glowing, 0.0), centre(&scene_with(Material::dielectric(Vec3::splat(0.1), 0.5)), 0.0));
    assert!(g[1] > l[1] + 100 && g[0] < g[1], "emission adds green: {g:?} vs {l:?}");
}

/// Normal mapping through the real pipeline, on a floor whose tangent (MikkTSpace) is +X: a
/// flat normal map changes nothing, and a map pointing along tangent space +X turns the
/// shaded normal to world +X (the normal view shows (1, 0.5, 0.5)).
#[test]
fn normal_maps_follow_the_tangent_frame() {
    use glam::Vec3;
    use yamidama::scene::{meshgen, Material};
    let t = meshgen::plane().vertices[0].tangent;
    assert!((Vec3::from_slice(&t[..3]) - Vec3::X).length() < 1e-4, "MikkTSpace tangent of the floor: {t:?}");
    let floor = |map: Option<[u8; 4]>| {
        let (images, normal_texture) = map.map(solid_texture).unwrap_or_default();
        floor_scene(Material { normal_texture, ..Material::dielectric(Vec3::splat(0.5), 0.5) }, images, 1.0)
    };
    let normal_at_centre = |scene: &yamidama::scene::Scene| centre_pixel(scene, |a| a.view = View::Normal);
    let plain = normal_at_centre(&floor(None));
    assert!(plain[1] >= 250 && (120..=136).contains(&plain[0]), "floor faces +Y: {plain:?}");
    let flat = normal_at_centre(&floor(Some([128, 128, 255, 255])));
    for c in 0..3 {
        assert!((flat[c] as i32 - plain[c] as i32).abs() <= 2, "a flat map changes nothing: {flat:?} vs {plain:?}");
    }
    let along_x = normal_at_centre(&floor(Some([255, 128, 128, 255])));
    assert!(along_x[0] >= 250 && (120..=136).contains(&along_x[1]) && (120..=136).contains(&along_x[2]), "{along_x:?}");
    // Tangent-space +Y is "up" in the image, towards smaller v: on this floor v grows towards
    // +Z, so the normal turns to world -Z, shown as (0.5, 0.5, 0).
    let along_y = normal_at_centre(&floor(Some([128, 255, 128, 255])));
    assert!(along_y[2] <= 5 && (120..=136).contains(&along_y[0]) && (120..=136).contains(&along_y[1]), "{along_y:?}");
}

/// Occlusion maps darken the ambient light by their strength: full strength with a black map
/// leaves a sunless floor black, strength 0 leaves it as if there were no map.
#[test]
fn occlusion_maps_scale_ambient_by_their_strength() {
    use glam::Vec3;
    use yamidama::scene::Material;
    let floor = |strength: Option<f32>| {
        let (images, occlusion_texture) = strength.map(|_| solid_texture([0, 0, 0, 255])).unwrap_or_default();
        let material = Material {
            occlusion_texture,
            occlusion: strength.unwrap_or(1.0),
            ..Material::dielectric(Vec3::splat(0.8), 0.9)
        };
        floor_scene(material, images, 4.0)
    };
    let centre = |scene: &yamidama::scene::Scene| centre_pixel(scene, |a| a.settings.sun_intensity = 0.0);
    let (none, full, zero) = (centre(&floor(None)), centre(&floor(Some(1.0))), centre(&floor(Some(0.0))));
    assert!(none[0] > 40, "ambient alone lights the floor: {none:?}");
    assert_eq!(full, [0, 0, 0, 255], "fully occluded");
    assert_eq!(zero, none, "strength 0 ignores the map");
}

/// A texture sampled with TEXCOORD_1 reads the second UV set: the floor's first set points
/// at the texture's red top-left quadrant, its second at the green bottom-right one.
#[test]
fn textures_sample_the_uv_set_they_name() {
    use yamidama::render::frame_data::View;
    use yamidama::scene::{ImageData, Material, SamplerDesc, TextureRef, UvTransform};
    let mut rgba8 = Vec::new();
    for y in 0..2 {
        for x in 0..2 {
            rgba8.extend_from_slice(match (x, y) {
                (0, 0) => &[255, 0, 0, 255],
                (1, 1) => &[0, 255, 0, 255],
                _ => &[0, 0, 255, 255],
            });
        }
    }
    let image = ImageData { name: "quadrants".into(), width: 2, height: 2, rgba8, srgb: true };
    let nearest = SamplerDesc { mag_linear: false, min_linear: false, mip_linear: None, ..SamplerDesc::default() };
    let albedo_with = |tex_coord: u8| {
        let material = Material {
            base_color_texture: Some(TextureRef {
                image: 0,
                sampler: nearest,
                tex_coord,
                transform: UvTransform::IDENTITY,
            }),
            ..Material::dielectric(glam::Vec3::ONE, 0.5)
        };
        let mut scene = floor_scene(material, vec![image.clone()], 1.0);
        for v in &mut scene.meshes[0].vertices {
            v.uv = [0.25, 0.25];
            v.uv1 = [0.75, 0.75];
        }
        centre_pixel(&scene, |a| a.view = View::Albedo)
    };
    let (first, second) = (albedo_with(0), albedo_with(1));
    assert!(first[0] > 200 && first[1] < 50, "TEXCOORD_0 should read red: {first:?}");
    assert!(second[1] > 200 && second[0] < 50, "TEXCOORD_1 should read green: {second:?}");
}

/// Alpha modes: MASK keeps what reaches the cutoff and discards the rest; BLEND (screen-door
/// in the G-buffer) covers a share of the pixels equal to its alpha; OPAQUE ignores alpha.
#[test]
fn alpha_modes_cut_and_dither_coverage() {
    use yamidama::scene::{AlphaMode, Material};
    let coverage = |alpha_mode: AlphaMode, alpha: f32| {
        let scene =
            floor_scene(Material { alpha_mode, alpha, ..Material::dielectric(glam::Vec3::ONE, 0.5) }, Vec::new(), 1.0);
        let mut args = small_render(32, 32);
        args.frames = 1;
        let out = render_scene(&scene, &args, &["depth"]).expect("render");
        assert_no_validation_messages(&out.stats, &out.validation_messages);
        let depth = f32s(&out.targets[0].1);
        depth.iter().filter(|d| **d > 0.0).count() as f32 / depth.len() as f32
    };
    assert_eq!(coverage(AlphaMode::Opaque, 0.1), 1.0, "opaque ignores alpha");
    assert_eq!(coverage(AlphaMode::Mask(0.5), 0.6), 1.0, "above the cutoff: kept");
    assert_eq!(coverage(AlphaMode::Mask(0.5), 0.4), 0.0, "below the cutoff: discarded");
    for alpha in [0.25f32, 0.5, 0.75] {
        let c = coverage(AlphaMode::Blend, alpha);
        assert!((c - alpha).abs() < 0.07, "blend at alpha {alpha} covers {c} of the pixels");
    }
    assert_eq!(coverage(AlphaMode::Blend, 0.0), 0.0);
}

/// `--set effects=` overrides the scene's list: with it empty, the demo's sky pass is never
/// created; named, only those effects run.
#[test]
fn the_effects_knob_decides_which_passes_exist() {
    let passes = |value: &str| {
        let mut args = small_render(32, 24);
        args.frames = 1;
        args.settings = yamidama::settings::Settings::from_pairs(&[format!("effects={value}")]).unwrap();
        args.device = common::validated();
        let out = render(&args, &[]).expect("render");
        assert_no_validation_messages(&out.stats, &out.validation_messages);
        (out.stats.passes.iter().map(|p| p.name.clone()).collect::<Vec<_>>(), out.stats.effects)
    };
    let (none, effects) = passes("");
    assert_eq!(none, ["gbuffer", "lighting", "post", "post_copy", "readback"]);
    assert!(effects.is_empty());
    let (sky, effects) = passes("sky");
    assert_eq!(sky, ["gbuffer", "lighting", "forward", "post", "post_copy", "readback"]);
    assert_eq!(effects, ["sky"]);
    assert!(yamidama::settings::Settings::from_pairs(&["effects=sky,bogus"]).is_err());
}

/// Khronos PBR Neutral leaves colours below its compression start as they are, less its
/// small black-level offset (0.04 for these): an unlit grey of 0.3 shows as 0.26.
#[test]
fn pbr_neutral_tonemapping_keeps_base_colours() {
    use glam::Vec3;
    use yamidama::scene::Material;
    let scene = floor_scene(Material { unlit: true, ..Material::dielectric(Vec3::splat(0.3), 0.5) }, Vec::new(), 1.0);
    let px = centre_pixel(&scene, |a| a.settings.tonemap = yamidama::settings::Tonemap::Neutral);
    let srgb = |c: f64| {
        let s = if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
        (s * 255.0).round() as i32
    };
    let want = srgb(0.26);
    assert!((0..3).all(|k| (px[k] as i32 - want).abs() <= 2), "{px:?}, expected about {want}");
    let aces = centre_pixel(&scene, |_| {});
    assert_ne!(aces[0], px[0], "the ACES curve maps 0.3 elsewhere");
}

/// FXAA (`fxaa` effect): flat regions come out as without it (to within the extra 8-bit
/// round trip), edges are smoothed (the image's total variation drops), and its LDR target and
/// pass exist only with the effect.
#[test]
fn fxaa_smooths_edges_and_leaves_flat_regions() {
    let run = |effects: &str, preset: &str| {
        let mut args = small_render(128, 96);
        args.frames = 1;
        args.settings =
            yamidama::settings::Settings::from_pairs(&[format!("effects={effects}"), format!("fxaa={preset}")])
                .unwrap();
        let out = render(&args, &[]).expect("render");
        assert_no_validation_messages(&out.stats, &out.validation_messages);
        (out.image, out.stats)
    };
    let (plain, stats) = run("sky", "medium");
    assert!(!stats.targets.iter().any(|t| t == "ldr"));
    let variation = |img: &image::RgbaImage| -> u64 {
        let mut tv = 0u64;
        for y in 0..img.height() - 1 {
            for x in 0..img.width() - 1 {
                let p = img.get_pixel(x, y).0;
                for q in [img.get_pixel(x + 1, y).0, img.get_pixel(x, y + 1).0] {
                    tv += (0..3).map(|k| p[k].abs_diff(q[k]) as u64).sum::<u64>();
                }
            }
        }
        tv
    };
    for preset in ["low", "medium", "high"] {
        let (aa, stats) = run("sky,fxaa", preset);
        // FXAA is a step of the compute post pass, over its tonemapped image.
        assert!(stats.passes.iter().any(|p| p.name == "post") && stats.targets.iter().any(|t| t == "post.ldr"));
        let pixels = (plain.width() * plain.height()) as usize;
        let same =
            plain.pixels().zip(aa.pixels()).filter(|(a, b)| (0..3).all(|k| a.0[k].abs_diff(b.0[k]) <= 1)).count();
        assert!(same * 10 >= pixels * 6, "{preset}: only {same} of {pixels} pixels kept");
        assert!(same < pixels, "{preset}: FXAA changed nothing");
        let (tv_plain, tv_aa) = (variation(&plain), variation(&aa));
        assert!(tv_aa * 100 < tv_plain * 98, "{preset}: total variation {tv_aa} vs {tv_plain} without FXAA");
    }
}
