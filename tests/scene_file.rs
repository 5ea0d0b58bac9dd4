//! Scene files: models placed from glTF files (each read once), effects that decide the
//! passes, and clear `file: line N:` errors for bad input.

mod common;

use common::assets_ref;

use std::path::PathBuf;

use yamidama::app::headless::render_scene;
use yamidama::assets::scene_file as file;

fn write_scene(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("yamidama-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_scene_places_models_once_loaded_and_declares_its_effects() {
    let r = assets_ref();
    let text = format!(
        r#"
name = "yard"
effects = []

[sun]
direction = [0.0, 2.0, 0.0]
ambient = 0.5

[[model]]
file = "{r}/BoxTextured/glTF-Binary/BoxTextured.glb"
translation = [-1.5, 0.0, 0.0]

[[model]]
file = "{r}/BoxTextured/glTF-Binary/BoxTextured.glb"
translation = [1.5, 0.0, 0.0]
rotation_y_degrees = 45.0
scale = 0.5

[[light]]
position = [0.0, 2.0, 0.0]
intensity = 10.0
radius = 5.0

[[spawn]]
name = "player"
position = [0.0, 0.0, 4.0]
"#,
        r = r.display()
    );
    let path = write_scene("yard.toml", &text);
    let scene = file::load(&path).expect("load");
    let single = yamidama::assets::gltf_scene::load(&r.join("BoxTextured/glTF-Binary/BoxTextured.glb")).unwrap();
    assert_eq!(scene.meshes.len(), single.meshes.len(), "the same file placed twice shares its meshes");
    assert_eq!(scene.images.len(), single.images.len(), "and its images (decoded once)");
    assert_eq!(scene.draws.len(), 2 * single.draws.len());
    assert_eq!(scene.sun.direction, glam::Vec3::Y, "direction is normalised");
    assert_eq!((scene.lights.len(), scene.spawns.len()), (1, 1));
    assert!(scene.effects.is_empty());

    let mut args = common::small_render(48, 32);
    args.frames = 1;
    let out = render_scene(&scene, &args, &[]).expect("render");
    common::assert_no_validation_messages(&out.stats, &out.validation_messages);
    let passes: Vec<_> = out.stats.passes.iter().map(|p| p.name.as_str()).collect();
    assert!(!passes.contains(&"sky"), "no sky effect listed, so no sky pass: {passes:?}");
    assert_eq!(out.stats.draws, scene.draws.len() as u64);
}

#[test]
fn bad_scene_files_name_the_file_and_line() {
    let r = assets_ref();
    let cases: Vec<(&str, String, &str)> = vec![
        ("unknown_key.toml", "name = \"x\"\ncolour = 3\n".into(), "line 2"),
        ("wrong_type.toml", "name = \"x\"\neffects = \"sky\"\n".into(), "line 2"),
        ("bad_effect.toml", "effects = [\"sky\",\n  \"bloom-ish\"]\n".into(), "line 2: unknown effect 'bloom-ish'"),
        ("missing_model.toml", "\n[[model]]\nfile = \"nowhere/none.glb\"\n".into(), "line 3: model"),
        ("zero_sun.toml", "[sun]\ndirection = [0.0, 0.0, 0.0]\n".into(), "line 2: sun direction"),
        (
            "bad_radius.toml",
            "[[light]]\nposition = [0.0, 1.0, 0.0]\nintensity = 1.0\nradius = -2.0\n".into(),
            "line 4: light radius",
        ),
        (
            "bad_model.toml",
            format!(
                "[[model]]\nfile = \"{}\"\n",
                r.join("_glTF-Validator-tests/base/data/glb/empty_file.glb").display()
            ),
            "line 2: ",
        ),
        ("syntax.toml", "name = \n".into(), "line 1"),
    ];
    for (name, text, want) in cases {
        let path = write_scene(name, &text);
        let e = file::load(&path).err().unwrap_or_else(|| panic!("{name} should not load")).to_string();
        assert!(e.starts_with(&path.display().to_string()), "{name}: error does not name the file: {e}");
        assert!(e.contains(want), "{name}: expected '{want}' in: {e}");
    }
}

/// Every number of a scene is finite and in its range, spawn positions included: each
/// out-of-range value is refused with its line, and no file makes loading slow or large.
#[test]
fn out_of_range_numbers_are_refused_with_their_line() {
    let light = "[[light]]\nposition = [0.0, 1.0, 0.0]\n";
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "fov_zero",
            "[camera]\nposition = [0.0, 2.0, 8.0]\ntarget = [0.0, 1.0, 0.0]\nfov_y_degrees = 0.0\n".into(),
            "line 4: camera fov_y_degrees",
        ),
        (
            "fov_nan",
            "[camera]\nposition = [0.0, 2.0, 8.0]\ntarget = [0.0, 1.0, 0.0]\nfov_y_degrees = nan\n".into(),
            "line 4: camera fov_y_degrees is NaN",
        ),
        (
            "fov_180",
            "[camera]\nposition = [0.0, 2.0, 8.0]\ntarget = [0.0, 1.0, 0.0]\nfov_y_degrees = 180.0\n".into(),
            "line 4",
        ),
        (
            "camera_inf",
            "[camera]\nposition = [0.0, inf, 8.0]\ntarget = [0.0, 1.0, 0.0]\n".into(),
            "line 2: camera position has inf",
        ),
        (
            "camera_looks_nowhere",
            "[camera]\nposition = [1.0, 2.0, 3.0]\ntarget = [1.0, 2.0, 3.0]\n".into(),
            "line 3: camera target",
        ),
        (
            "spawn_far",
            "[[spawn]]\nname = \"player\"\nposition = [0.0, 0.0, 1e30]\n".into(),
            "line 3: spawn 'player' position",
        ),
        (
            "spawn_nan",
            "[[spawn]]\nname = \"soldier\"\nposition = [nan, 0.0, 0.0]\n".into(),
            "line 3: spawn 'soldier' position has NaN",
        ),
        (
            "spawn_yaw",
            "[[spawn]]\nname = \"soldier\"\nposition = [0.0, 0.0, 0.0]\nrotation_y_degrees = -inf\n".into(),
            "line 4: spawn rotation_y_degrees",
        ),
        ("light_negative", format!("{light}intensity = -1.0\nradius = 2.0\n"), "line 3: light intensity"),
        ("light_radius_inf", format!("{light}intensity = 1.0\nradius = inf\n"), "line 4: light radius"),
        (
            "light_color",
            format!("{light}color = [1.0, -0.5, 0.0]\nintensity = 1.0\nradius = 2.0\n"),
            "line 3: light color",
        ),
        ("sun_color", "[sun]\ndirection = [0.0, 1.0, 0.0]\ncolor = [nan, 1.0, 1.0]\n".into(), "line 3: sun color"),
        ("sun_ambient", "[sun]\ndirection = [0.0, 1.0, 0.0]\nambient = 1e9\n".into(), "line 3: sun ambient"),
        ("sun_direction_inf", "[sun]\ndirection = [0.0, inf, 0.0]\n".into(), "line 2: sun direction"),
        (
            "trigger_inf",
            "[[trigger]]\nname = \"boss_arena\"\ncenter = [0.0, 0.0, 0.0]\nhalf_extents = [1.0, inf, 1.0]\n".into(),
            "line 4: trigger 'boss_arena' half_extents",
        ),
        (
            "trigger_center",
            "[[trigger]]\nname = \"boss_arena\"\ncenter = [0.0, -1e20, 0.0]\nhalf_extents = [1.0, 1.0, 1.0]\n".into(),
            "line 3: trigger 'boss_arena' center",
        ),
        ("model_scale_zero", "[[model]]\nfile = \"x.glb\"\nscale = 0.0\n".into(), "line 3: model scale"),
        ("model_scale_axes", "[[model]]\nfile = \"x.glb\"\nscale = [1.0, 1e9, 1.0]\n".into(), "line 3: model scale"),
        (
            "model_translation",
            "[[model]]\nfile = \"x.glb\"\ntranslation = [1e6, 0.0, 0.0]\n".into(),
            "line 3: model translation",
        ),
        (
            "model_rotation",
            "[[model]]\nfile = \"x.glb\"\nrotation_y_degrees = nan\n".into(),
            "line 3: model rotation_y_degrees",
        ),
        (
            "long_name",
            format!("[[spawn]]\nname = \"{}\"\nposition = [0.0, 0.0, 0.0]\n", "x".repeat(300)),
            "line 2: spawn name is 300 bytes",
        ),
    ];
    for (name, text, want) in cases {
        let path = write_scene(&format!("{name}.toml"), &text);
        let t0 = std::time::Instant::now();
        let e = file::load(&path).err().unwrap_or_else(|| panic!("{name} should not load")).to_string();
        // A hang guard, not a speed test: a refusal takes milliseconds.
        assert!(t0.elapsed().as_secs_f32() < 10.0, "{name}: took {:?}", t0.elapsed());
        assert!(e.starts_with(&path.display().to_string()), "{name}: error does not name the file: {e}");
        assert!(e.contains(want), "{name}: expected '{want}' in: {e}");
    }
    // Not regular files, or too large: refused before reading.
    let fifo = write_scene("fifo.toml", "").with_file_name("a_fifo.toml");
    let _ = std::fs::remove_file(&fifo);
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    for p in [PathBuf::from("/dev/zero"), PathBuf::from("/tmp"), fifo] {
        let e = file::load(&p).err().unwrap_or_else(|| panic!("{} should not load", p.display())).to_string();
        assert!(e.contains("not a regular file"), "{}: {e}", p.display());
    }
    let big = write_scene("big.toml", &format!("# {}\n", "x".repeat(5 << 20)));
    let e = file::load(&big).err().unwrap().to_string();
    assert!(e.contains("larger than"), "{e}");
    // The shipped scenes are well inside every range.
    for s in ["fortress", "showcase", "moonlit_floor"] {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{s}.toml"));
        file::load(&p).unwrap_or_else(|e| panic!("{s}: {e}"));
    }
}

/// A glTF of one triangle (three vertices with normals, so shared by `triangles` copies of
/// it rather than flat shaded) drawn by `instances`
/// instances at the origin (EXT_mesh_gpu_instancing from zeros: the file holds no instance
/// data), written as `name` next to the scenes.
fn instanced_model(name: &str, triangles: usize, instances: usize) {
    let corners = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let mut bin: Vec<u8> = corners.iter().flat_map(|c| c.to_le_bytes()).collect();
    bin.extend([0u8, 1, 2].repeat(triangles));
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let uri = format!("data:application/octet-stream;base64,{}", yamidama::assets::gltf_prepass::base64_encode(&bin));
    let v = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["EXT_mesh_gpu_instancing"],
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 2}}}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 3}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len(), "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 72, "byteLength": 3 * triangles},
            {"buffer": 0, "byteOffset": 36, "byteLength": 36}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5121, "count": 3 * triangles, "type": "SCALAR"},
            {"componentType": 5126, "count": instances, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3"}
        ]
    });
    write_scene(name, &serde_json::to_string(&v).unwrap());
}

/// Placing a model again draws it again: the budgets one glTF file gets hold for all of a
/// scene's placements together (20 placements of a file at the draw budget took gigabytes).
#[test]
fn placements_together_are_held_to_the_scene_budgets() {
    use yamidama::assets::gltf_io::{MAX_DRAWN_INDICES, MAX_DRAWS};
    // Draws: 10000 instances of one triangle, within the budget once, not twice.
    instanced_model("many_draws.gltf", 1, 10000);
    // Indices: 5000 instances of 1000 triangles (15M indices), within the budget once.
    instanced_model("many_tris.gltf", 1000, 5000);
    for (model, budget) in [
        ("many_draws.gltf", format!("{MAX_DRAWS} draws")),
        ("many_tris.gltf", format!("{MAX_DRAWN_INDICES} drawn indices")),
    ] {
        let once = write_scene("once.toml", &format!("[[model]]\nfile = \"{model}\"\n"));
        let t0 = std::time::Instant::now();
        assert!(file::load(&once).is_ok(), "{model} placed once");
        let path =
            write_scene("twice.toml", &format!("[[model]]\nfile = \"{model}\"\n\n[[model]]\nfile = \"{model}\"\n"));
        let e = file::load(&path).err().unwrap_or_else(|| panic!("{model} placed twice was loaded")).to_string();
        let t = t0.elapsed();
        eprintln!("{model} twice: {t:?}: {e}");
        assert!(e.starts_with(&format!("{}: line 5: model '{model}': ", path.display())), "{e}");
        assert!(e.contains(&budget), "{e}");
        // A hang guard (placing it twice used to hang), not a speed test.
        assert!(t < std::time::Duration::from_secs(20), "{model}: {t:?}");
    }
}

/// A model of no draws but 40 000 point lights (one light definition on 40 000 nodes), placed
/// twice: the scene's lights in all are held to `limits::LIGHTS` (no draw budget sees them).
#[test]
fn placed_lights_are_held_to_the_scene_budget() {
    let n = 40_000;
    let nodes: Vec<String> =
        (0..n).map(|_| r#"{"extensions":{"KHR_lights_punctual":{"light":0}}}"#.to_string()).collect();
    let roots: Vec<String> = (0..n).map(|i| i.to_string()).collect();
    let gltf = format!(
        r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_lights_punctual"],"extensions":{{"KHR_lights_punctual":{{"lights":[{{"type":"point","intensity":1.0,"range":2.0}}]}}}},"nodes":[{}],"scenes":[{{"nodes":[{}]}}],"scene":0}}"#,
        nodes.join(","),
        roots.join(",")
    );
    write_scene("lights.gltf", &gltf);
    let once = write_scene("lights_once.toml", "[[model]]\nfile = \"lights.gltf\"\n");
    let scene = file::load(&once).unwrap_or_else(|e| panic!("placed once: {e}"));
    assert_eq!(scene.lights.len(), n);
    let twice =
        write_scene("lights_twice.toml", "[[model]]\nfile = \"lights.gltf\"\n\n[[model]]\nfile = \"lights.gltf\"\n");
    let e = file::load(&twice).expect_err("placed twice").to_string();
    assert!(e.contains("line 5: model 'lights.gltf': its 40000 lights take the scene's lights above 65536"), "{e}");
}
