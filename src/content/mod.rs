//! The game's own content, made by code with no artist and no downloads: the fortress, the
//! hero, the soldier, the sentinel and the boss (skinned, with clips), props, and their
//! procedural stone, wood, metal and cloth textures, and the sounds and music (`sounds.rs`).
//! `yamidama bake` writes it to `assets/`; the output is deterministic (a test rebuilds it and
//! compares bytes).

pub mod characters;
pub mod fortress;
pub mod gltf_writer;
pub mod props;
pub mod shapes;
pub mod sounds;
pub mod textures;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One baked file: its path under `assets/` and its bytes.
pub struct Baked {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
}

/// Texture size of the fortress's materials (texels per tile).
pub const FORTRESS_TEXTURE_SIZE: u32 = 256;

/// Makes every asset, calling `progress` with each file's name as it is done.
pub fn bake_all(mut progress: impl FnMut(&Path)) -> Vec<Baked> {
    let mut out = Vec::new();
    let mut add = |path: &str, bytes: Vec<u8>, out: &mut Vec<Baked>| {
        let path = PathBuf::from(path);
        progress(&path);
        out.push(Baked { path, bytes });
    };
    let (fortress, layout) = fortress::build(FORTRESS_TEXTURE_SIZE);
    add("models/fortress.glb", fortress, &mut out);
    for fig in characters::Figure::ALL {
        let (bytes, _) = characters::build(fig);
        add(&format!("models/{}.glb", fig.name()), bytes, &mut out);
    }
    add("models/potion.glb", props::potion(), &mut out);
    add("models/gate.glb", props::gate(), &mut out);
    add("models/torch.glb", props::torch(), &mut out);
    add("models/polished_floor.glb", props::polished_floor(), &mut out);
    add("scenes/fortress.toml", fortress_scene(&layout).into_bytes(), &mut out);
    for (name, bytes) in sounds::all() {
        add(&format!("sounds/{name}.wav"), bytes, &mut out);
    }
    out
}

/// Writes the baked files under `root` (normally `assets/`), returning what was written.
pub fn write_all(root: &Path, files: &[Baked]) -> std::io::Result<()> {
    for f in files {
        let path = root.join(&f.path);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(&path, &f.bytes)?;
    }
    Ok(())
}

/// The game's level as a scene file: the fortress model, the gate, the potions, spawn points,
/// the boss arena's trigger and the effects it needs.
fn fortress_scene(l: &fortress::FortressLayout) -> String {
    let mut s = String::new();
    let v = |p: glam::Vec3| format!("[{:.2}, {:.2}, {:.2}]", p.x, p.y, p.z);
    s.push_str("# The fortress, YAMIDAMA's level. Written by `yamidama bake` (src/content/): edit the\n");
    s.push_str("# generator and re-bake rather than this file, or copy it to make a variant.\n");
    let _ =
        writeln!(s, "# {} torches and {} braziers, each a point light, come from fortress.glb.", l.torches, l.braziers);
    s.push_str(
        "name = \"fortress\"\neffects = [\"sky\", \"shadows\", \"bloom\", \"fxaa\", \"ibl\", \"particles\"]\n\n",
    );
    s.push_str("[sun]  # the moon\ndirection = [-0.35, 0.55, 0.75]\ncolor = [0.55, 0.6, 0.8]\nambient = 0.6\n\n");
    let player = l.spawns.iter().find(|s| s.0 == "player").map(|s| s.1).unwrap_or_default();
    let _ = writeln!(
        s,
        "[camera]\nposition = {}\ntarget = {}\nfov_y_degrees = 60.0\n",
        v(player + glam::Vec3::new(0.0, 2.6, 4.5)),
        v(player + glam::Vec3::new(0.0, 1.4, -4.0))
    );
    s.push_str("[[model]]\nfile = \"../models/fortress.glb\"\n\n");
    let _ = writeln!(s, "[[model]]\nfile = \"../models/gate.glb\"\ntranslation = {}\n", v(l.gate));
    for (name, pos, yaw) in &l.spawns {
        if *name == "potion" {
            let _ = writeln!(s, "[[model]]\nfile = \"../models/potion.glb\"\ntranslation = {}\n", v(*pos));
        }
        if *name == "arena_gate" {
            // The arena door is 5 x 6 m; the gate is made 4 x 4.5 m.
            let _ = writeln!(s, "[[model]]\nfile = \"../models/gate.glb\"\ntranslation = {}\nscale = 1.3\n", v(*pos));
        }
        let _ = writeln!(s, "[[spawn]]\nname = \"{name}\"\nposition = {}\nrotation_y_degrees = {yaw:.1}\n", v(*pos));
    }
    let (c, h) = l.arena_trigger;
    let _ = write!(s, "[[trigger]]\nname = \"boss_arena\"\ncenter = {}\nhalf_extents = {}\n", v(c), v(h));
    s
}
