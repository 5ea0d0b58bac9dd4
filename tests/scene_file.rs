//! Scene files: models placed from glTF files (each read once), effects that decide the
//! passes, and clear `file: line N:` errors for bad input.

mod common;

use common::assets_ref;

use std::path::PathBuf;

use yamidama::app::headless::render_scene;
use yamidama::scene::file;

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
