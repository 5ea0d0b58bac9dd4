//! glTF loading against real third-party files in `../shared/assets-ref/` (read in place,
//! never copied): every sample model loads and renders validation-clean, and the official
//! validator's malformed corpus is refused without a panic or a hang.

mod common;

use common::{assets_ref, gltf_files};

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The slowest load seen and its file, printed for the note (never asserted: a hang is caught
/// by the CI time limit, and timings belong to benchmarks).
fn note_slowest(slowest: &mut (Duration, String), t0: Instant, what: impl FnOnce() -> String) {
    let t = t0.elapsed();
    if t > slowest.0 {
        *slowest = (t, what());
    }
}

use yamidama::app::headless::render_scene;
use yamidama::assets::gltf_scene;

#[test]
fn every_sample_model_loads_and_renders_validation_clean() {
    let root = assets_ref();
    let mut files = Vec::new();
    for entry in std::fs::read_dir(&root).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() && !p.file_name().unwrap().to_string_lossy().starts_with('_') {
            gltf_files(&p, &mut files);
        }
    }
    assert!(files.len() >= 30, "only {} sample files found under {}", files.len(), root.display());
    let mut rendered = 0;
    for f in &files {
        // Variants using extensions not supported yet must be refused, naming the extension.
        let unsupported = f.components().find_map(|c| match c.as_os_str().to_str() {
            Some("glTF-Draco") => Some("KHR_draco_mesh_compression"),
            _ => None,
        });
        match (gltf_scene::load(f), unsupported) {
            (Err(e), Some(ext)) => assert!(e.to_string().contains(ext), "{e}"),
            (Ok(_), Some(ext)) => panic!("{}: {ext} is not supported, the load should be refused", f.display()),
            (Err(e), None) => panic!("{e}"),
            (Ok(scene), None) => {
                let mut args = common::small_render(40, 30);
                args.frames = 1;
                let out = render_scene(&scene, &args, &[]).unwrap_or_else(|e| panic!("{}: {e:#}", f.display()));
                assert_eq!(
                    (out.stats.validation.errors, out.stats.validation.warnings),
                    (0, 0),
                    "{}:\n{}",
                    f.display(),
                    out.validation_messages.join("\n")
                );
                rendered += 1;
            }
        }
    }
    eprintln!("{rendered} of {} sample files rendered (the rest use Draco, refused)", files.len());
}

#[test]
fn malformed_corpus_is_refused_cleanly_and_valid_files_load() {
    let corpus = assets_ref().join("_glTF-Validator-tests/base/data");
    let mut files = Vec::new();
    gltf_files(&corpus, &mut files);
    assert!(files.len() >= 200, "corpus has only {} files", files.len());
    let (mut valid_ok, mut invalid_refused) = (0, 0);
    let mut slowest = (Duration::ZERO, String::new());
    let mut valid_refused = Vec::new();
    let mut invalid_accepted = Vec::new();
    // Files on which the third-party parser panics; the loader turns that into an error.
    let mut parser_crashes = Vec::new();
    for f in &files {
        let report = PathBuf::from(format!("{}.report.json", f.display()));
        let Ok(text) = std::fs::read_to_string(&report) else { continue };
        let report: serde_json::Value = serde_json::from_str(&text).unwrap();
        let expected_errors = report["issues"]["numErrors"].as_u64().unwrap();
        let t0 = Instant::now();
        let result = gltf_scene::load(f);
        note_slowest(&mut slowest, t0, || f.display().to_string());
        if let Err(e) = &result {
            assert!(e.to_string().starts_with(&f.display().to_string()), "error does not name the file: {e}");
            if e.to_string().contains("parser crashed") {
                parser_crashes.push(f.strip_prefix(&corpus).unwrap().display().to_string());
            }
        }
        match (expected_errors, result) {
            (0, Ok(_)) => valid_ok += 1,
            (0, Err(e)) => valid_refused.push(e.to_string()),
            (_, Err(_)) => invalid_refused += 1,
            (_, Ok(_)) => invalid_accepted.push(f.strip_prefix(&corpus).unwrap().display().to_string()),
        }
    }
    eprintln!(
        "glTF-Validator corpus: valid {valid_ok} loaded, {} refused; invalid {invalid_refused} refused, {} accepted",
        valid_refused.len(),
        invalid_accepted.len()
    );
    eprintln!("slowest load {:?} ({})", slowest.0, slowest.1);
    eprintln!("invalid but accepted (checks still to add):\n  {}", invalid_accepted.join("\n  "));
    eprintln!("parser panics caught and reported as errors:\n  {}", parser_crashes.join("\n  "));
    eprintln!("valid but refused (mostly limits of the gltf crate's parser):\n  {}", valid_refused.join("\n  "));
    // Floors: `tests/gltf_validator_agreement.rs` holds the exact policy (docs/robustness.md),
    // under which the one valid file refused names an http URI (no network), and the one
    // "invalid" file accepted, root/extensions_non_objects.gltf, has errors only in the
    // contents of extensions nothing here implements (worth a warning).
    assert!(valid_ok >= 68, "only {valid_ok} valid files load (was 68)");
    assert!(invalid_refused >= 172, "only {invalid_refused} invalid files refused (was 172)");
}

/// A small deterministic mutation fuzzer over self-contained sample files: flipped bytes,
/// truncations and splices must give Ok or an error naming the file, never an escaped panic
/// or a hang. (A coverage-guided `cargo fuzz` target needs a nightly toolchain, which this
/// project's machines do not have.)
#[test]
fn mutated_files_never_panic_or_hang() {
    let root = assets_ref();
    let seeds = [
        "Box/glTF-Binary/Box.glb",
        "BoxInterleaved/glTF-Binary/BoxInterleaved.glb",
        "Triangle/glTF-Embedded/Triangle.gltf",
        "Box/glTF-Embedded/Box.gltf",
        "BoxVertexColors/glTF-Binary/BoxVertexColors.glb",
    ];
    let dir = std::env::temp_dir().join(format!("yamidama-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut ok, mut refused) = (0, 0);
    let mut slowest = (Duration::ZERO, String::new());
    for seed in seeds {
        let original = std::fs::read(root.join(seed)).unwrap_or_else(|e| panic!("{seed}: {e}"));
        let ext = Path::new(seed).extension().unwrap().to_str().unwrap();
        for case in 0..150 {
            let mut bytes = original.clone();
            match next() % 4 {
                0 => {
                    for _ in 0..1 + next() % 8 {
                        let i = (next() as usize) % bytes.len();
                        bytes[i] ^= 1 << (next() % 8);
                    }
                }
                1 => bytes.truncate((next() as usize) % bytes.len()),
                2 => {
                    let i = (next() as usize) % bytes.len();
                    let junk: Vec<u8> = (0..1 + next() % 16).map(|_| next() as u8).collect();
                    bytes.splice(i..i, junk);
                }
                _ => {
                    // Overwrite a 4-byte field with an extreme value (lengths, counts, offsets).
                    let i = (next() as usize) % bytes.len().saturating_sub(4).max(1);
                    let v = [0u32, 1, u32::MAX, 0x7fff_ffff, 4][(next() % 5) as usize];
                    for (k, b) in v.to_le_bytes().iter().enumerate() {
                        if let Some(x) = bytes.get_mut(i + k) {
                            *x = *b;
                        }
                    }
                }
            }
            let f = dir.join(format!("case-{case}.{ext}"));
            std::fs::write(&f, &bytes).unwrap();
            let t0 = Instant::now();
            match gltf_scene::load(&f) {
                Ok(_) => ok += 1,
                Err(e) => {
                    assert!(e.to_string().starts_with(&f.display().to_string()), "{e}");
                    refused += 1;
                }
            }
            note_slowest(&mut slowest, t0, || format!("{seed} case {case}"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("mutations: {ok} loaded, {refused} refused; slowest load {:?} ({})", slowest.0, slowest.1);
    assert_eq!(ok + refused, 750);
}

/// Texture orientation and colour space, through the real pipeline: the Khronos
/// TextureCoordinateTest shows four labelled squares, yellow top-left, red top-right, blue
/// bottom-left, green bottom-right. In the albedo view each quadrant shows its colour.
#[test]
fn textures_are_sampled_the_right_way_up() {
    let path = assets_ref().join("TextureCoordinateTest/glTF/TextureCoordinateTest.gltf");
    let scene = gltf_scene::load(&path).expect("load");
    assert!(!scene.images.is_empty(), "the test model's texture was not read");
    let mut args = common::small_render(96, 72);
    args.frames = 1;
    args.view = yamidama::render::frame_data::View::Albedo;
    let out = render_scene(&scene, &args, &[]).expect("render");
    common::assert_no_validation_messages(&out.stats, &out.validation_messages);
    let px = |x, y| out.image.get_pixel(x, y).0;
    let (tl, tr, bl, br) = (px(36, 22), px(61, 24), px(37, 45), px(60, 48));
    let msg = format!("top-left {tl:?}, top-right {tr:?}, bottom-left {bl:?}, bottom-right {br:?}");
    assert!(tl[0] > 180 && tl[1] > 180 && tl[2] < 90, "yellow expected top-left: {msg}");
    assert!(tr[0] > 180 && tr[1] < 110 && tr[2] < 90, "red expected top-right: {msg}");
    assert!(bl[2] > 180 && bl[0] < 90, "blue expected bottom-left: {msg}");
    assert!(br[1] > 180 && br[0] < 90 && br[2] < 90, "green expected bottom-right: {msg}");
}

/// A double-sided material is drawn from behind too; forcing it single-sided culls it there.
#[test]
fn double_sided_materials_show_their_back_face() {
    let path = assets_ref().join("TwoSidedPlane/glTF/TwoSidedPlane.gltf");
    let mut scene = gltf_scene::load(&path).expect("load");
    assert!(scene.draws.iter().all(|d| d.material.double_sided), "TwoSidedPlane's material is double-sided");
    // Look at the plane from below its centre.
    let c = scene.camera.target;
    scene.camera.position = c + (scene.camera.position - c).reflect(glam::Vec3::Y);
    let mut args = common::small_render(48, 36);
    args.frames = 1;
    args.view = yamidama::render::frame_data::View::Depth;
    let centre = |scene: &yamidama::scene::Scene| {
        let out = render_scene(scene, &args, &[]).expect("render");
        common::assert_no_validation_messages(&out.stats, &out.validation_messages);
        out.image.get_pixel(24, 18).0
    };
    assert_ne!(centre(&scene), [0, 0, 0, 255], "the back face should be drawn (depth view is black only for sky)");
    for d in &mut scene.draws {
        d.material.double_sided = false;
    }
    assert_eq!(centre(&scene), [0, 0, 0, 255], "single-sided, the back face is culled");
}

/// KHR_lights_punctual and cameras from the file: point and spot lights join the scene, the
/// first directional light becomes the sun, the first perspective camera the start view.
#[test]
fn punctual_lights_and_cameras_are_read() {
    let json = r#"{
      "asset": {"version": "2.0"},
      "extensionsUsed": ["KHR_lights_punctual"],
      "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 4.0, "range": 3.0},
        {"type": "spot", "intensity": 100.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
        {"type": "directional", "intensity": 2.0}
      ]}},
      "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
      "scenes": [{"nodes": [0, 1, 2, 3]}],
      "nodes": [
        {"translation": [1.0, 2.0, 3.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"rotation": [-0.7071068, 0.0, 0.0, 0.7071068], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"rotation": [-0.7071068, 0.0, 0.0, 0.7071068], "extensions": {"KHR_lights_punctual": {"light": 2}}},
        {"translation": [0.0, 1.0, 5.0], "camera": 0}
      ]
    }"#;
    let dir = std::env::temp_dir().join(format!("yamidama-lights-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lights.gltf");
    std::fs::write(&path, json).unwrap();
    let scene = gltf_scene::load(&path).expect("load");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(scene.lights.len(), 2);
    let point = &scene.lights[0];
    assert!((point.position - glam::Vec3::new(1.0, 2.0, 3.0)).length() < 1e-5);
    assert_eq!((point.intensity, point.radius, point.spot), (4.0, 3.0, None));
    let (dir, inner, outer) = scene.lights[1].spot.expect("a spot light");
    // Rotated -90 degrees about X, the light's -Z points straight down.
    assert!((dir - glam::Vec3::NEG_Y).length() < 1e-4, "{dir}");
    assert!((inner - 0.2f32.cos()).abs() < 1e-6 && (outer - 0.5f32.cos()).abs() < 1e-6);
    assert!(scene.lights[1].radius > 1.0, "a light without range still gets a finite radius");
    // The sun is the directional light: shining down, so the direction towards it is up.
    assert!((scene.sun.direction - glam::Vec3::Y).length() < 1e-4, "{}", scene.sun.direction);
    assert!((scene.camera.position - glam::Vec3::new(0.0, 1.0, 5.0)).length() < 1e-5);
    assert!((scene.camera.fov_y_degrees - 0.8f32.to_degrees()).abs() < 1e-3);
}

/// Animation clips from real files: every animated sample loads its clips, and sampling a
/// clip at a keyframe gives that keyframe's value.
#[test]
fn animation_clips_load_and_hit_their_keyframes() {
    let root = assets_ref();
    for model in [
        "AnimatedCube/glTF/AnimatedCube.gltf",
        "BoxAnimated/glTF-Binary/BoxAnimated.glb",
        "AnimatedTriangle/glTF/AnimatedTriangle.gltf",
        "CesiumMan/glTF-Binary/CesiumMan.glb",
        "SimpleMorph/glTF/SimpleMorph.gltf",
    ] {
        let path = root.join(model);
        let clips = gltf_scene::load_clips(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!clips.is_empty(), "{model} has animations");
        for clip in &clips {
            assert!(clip.duration > 0.0 && clip.duration.is_finite(), "{model}: {}", clip.name);
            for ch in &clip.channels {
                let k = ch.times.len() / 2;
                let at_key = ch.sample(ch.times[k]);
                let w = at_key.len();
                let stride = if ch.interpolation == yamidama::anim::Interpolation::CubicSpline { 3 * w } else { w };
                let offset = if stride == w { 0 } else { w };
                let stored = &ch.values[k * stride + offset..][..w];
                let tolerance = if matches!(ch.path, yamidama::anim::Path::Rotation) { 1e-4 } else { 1e-5 };
                for (a, b) in at_key.iter().zip(stored) {
                    // Rotations come back normalised; stored ones are unit up to rounding.
                    assert!(
                        (a - b).abs() <= tolerance * (1.0 + b.abs()),
                        "{model} {}: {at_key:?} vs {stored:?}",
                        clip.name
                    );
                }
                assert!(ch.sample(clip.duration * 0.37).iter().all(|v| v.is_finite()));
            }
        }
    }
}

/// KHR_mesh_quantization: the quantized AnimatedMorphCube (normalized i8 normals, u16/i16
/// positions and displacements dequantized by the node's scale, u8 keyframe weights) renders
/// like the float original at the same animation time.
#[test]
fn quantized_meshes_render_like_their_float_originals() {
    let dir = assets_ref().join("AnimatedMorphCube");
    let render_at = |file: &str| {
        let mut args = common::small_render(64, 64);
        args.scene = Some(dir.join(file).to_str().unwrap().to_string());
        args.settings.anim_time = Some(0.6);
        // The same camera for both (each would otherwise frame its own bounds).
        args.settings.camera = Some(([1.5, 1.2, 3.0], [0.0, 0.0, 0.0]));
        let out = yamidama::app::headless::render(&args, &[]).unwrap_or_else(|e| panic!("{file}: {e:#}"));
        common::assert_no_validation_messages(&out.stats, &out.validation_messages);
        out.image.into_raw()
    };
    let float = render_at("glTF/AnimatedMorphCube.gltf");
    let quantized = render_at("glTF-Quantized/AnimatedMorphCube.gltf");
    let differ = float
        .chunks(4)
        .zip(quantized.chunks(4))
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 8))
        .count();
    // Quantization moves edges by a fraction of a pixel: a few edge pixels may differ.
    assert!(differ < 64 * 64 / 50, "{differ} of {} pixels differ", 64 * 64);
    // And the cube is there to compare: many pixels differ from the corner's sky.
    let covered = float.chunks(4).filter(|p| *p != &float[..4]).count();
    assert!(covered > 200, "the cube covers only {covered} pixels");
}

/// EXT_mesh_gpu_instancing: every instance of SimpleInstancing is drawn, each where its
/// TRANSLATION/ROTATION/SCALE put it.
#[test]
fn instanced_nodes_draw_every_instance() {
    let dir = assets_ref().join("SimpleInstancing/glTF");
    let file = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "gltf"))
        .unwrap();
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let node = json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n.pointer("/extensions/EXT_mesh_gpu_instancing").is_some())
        .unwrap();
    let t = node.pointer("/extensions/EXT_mesh_gpu_instancing/attributes/TRANSLATION").unwrap().as_u64().unwrap();
    let count = json["accessors"][t as usize]["count"].as_u64().unwrap() as usize;
    let primitives = json["meshes"][node["mesh"].as_u64().unwrap() as usize]["primitives"].as_array().unwrap().len();
    let scene = gltf_scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert!(count > 1);
    assert_eq!(scene.draws.len(), count * primitives, "one draw per instance and primitive");
    // Instances stand apart: their origins are distinct.
    let mut origins: Vec<[i64; 3]> =
        scene.draws.iter().map(|d| d.transform.w_axis.truncate().to_array().map(|x| (x * 1000.0) as i64)).collect();
    origins.sort();
    origins.dedup();
    assert_eq!(origins.len(), count);
}

/// Every sample model and every game model keeps MikkTSpace tangents: none comes near the
/// cost above which tangents are accumulated per vertex instead (issue: coincident
/// triangles made MikkTSpace quadratic). Also prints what each file draws, against the
/// scene budgets (the numbers docs/robustness.md quotes).
#[test]
fn real_models_stay_far_within_the_tangent_and_draw_budgets() {
    use yamidama::assets::gltf_io;
    use yamidama::scene::tangents;
    // The normal-mapped samples (whose renders check the tangents' convention) and every
    // game model; loading all samples takes a minute in a debug build, so not here.
    let mut files = Vec::new();
    for name in ["NormalTangentTest", "WaterBottle", "CesiumMan", "SimpleInstancing"] {
        gltf_files(&assets_ref().join(name).join("glTF"), &mut files);
    }
    gltf_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models"), &mut files);
    assert!(files.len() >= 12, "only {} files", files.len());
    let (mut most_draws, mut most_vertices, mut most_indices) = (0, 0, 0);
    for f in &files {
        let scene = gltf_scene::load(f).unwrap_or_else(|e| panic!("{e}"));
        for m in &scene.meshes {
            let corners = m.indices.len() as u64 / 3 * 3;
            let (cost, largest) = tangents::mikktspace_cost(m);
            // A tenth of the allowance: real meshes must not be anywhere near the fallback.
            assert!(
                cost <= tangents::allowed_cost(corners) / 10 && largest <= tangents::MAX_CORNERS_AT_ONE_POSITION / 10,
                "{}: mesh '{}' ({} corners) costs {cost} (largest group {largest})",
                f.display(),
                m.name,
                corners
            );
        }
        let vertices: u64 = scene.draws.iter().map(|d| scene.meshes[d.mesh].vertices.len() as u64).sum();
        let indices: u64 = scene.draws.iter().map(|d| scene.meshes[d.mesh].indices.len() as u64).sum();
        eprintln!("{}: {} draws, {vertices} drawn vertices, {indices} drawn indices", f.display(), scene.draws.len());
        most_draws = most_draws.max(scene.draws.len());
        most_vertices = most_vertices.max(vertices);
        most_indices = most_indices.max(indices);
    }
    // The budgets leave real files a wide margin (at least 16 times what the largest uses).
    assert!(most_draws * 16 <= gltf_io::MAX_DRAWS, "{most_draws} draws");
    assert!(most_vertices * 16 <= gltf_io::MAX_DRAWN_VERTICES, "{most_vertices} vertices");
    assert!(most_indices * 16 <= gltf_io::MAX_DRAWN_INDICES, "{most_indices} indices");
}
