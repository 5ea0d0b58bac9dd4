//! The loader's verdict is the official validator's, under the policy of docs/robustness.md:
//! a file with a validator error in anything the loader reads (the core, and the extensions
//! of `gltf_checks::extensions::IMPLEMENTED`) or in a required extension is refused; a file
//! without one loads (errors confined to the contents of an optional extension the loader
//! does not implement are only worth a warning). Budget refusals of valid files are the one
//! allowed difference (the loader's budgets are its own, `gltf_io.rs`).
//!
//! - `corpus_verdicts_follow_the_policy`: every file of the validator's own corpus that has a
//!   stored report (no node needed).
//! - `mutants_agree_with_the_validator`: a seeded mutator rewrites valid files (sample
//!   models, the baked models, the corpus's valid files) — JSON numbers, indices, strings,
//!   removed properties, node rotations, accessor data bytes in GLB chunks, data URIs and
//!   external buffers, extension objects and values — runs the validator (node and the npm
//!   package, one process for all) and the loader on each, and requires agreement.
//! - `mutation_classes_without_node`: one hand-made file per mutation class whose verdict
//!   is known, so that a machine without node still checks each class.

mod common;

use common::gltf_files;

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use yamidama::assets::gltf_checks::extensions::IMPLEMENTED;
use yamidama::assets::gltf_prepass::{base64_encode, parse_data_uri};
use yamidama::assets::gltf_scene;

/// Refusals of valid files the policy allows: the loader's budgets are its own, it reads no
/// URI that is not a relative path (no network), and the validator reads floats beyond
/// single precision (which glTF's floats are) as doubles.
fn allowed_refusal(e: &str) -> bool {
    e.contains("budget") || e.contains("beyond single precision") || e.contains("is not a relative path")
}

/// Whether the policy refuses a file with these validator errors (code, JSON pointer).
fn policy_refuses(errors: &[(String, String)], doc: Option<&Value>) -> bool {
    let required: Vec<&str> = doc
        .and_then(|d| d.get("extensionsRequired"))
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    errors.iter().any(|(code, pointer)| {
        // Placement and declaration are structure, refused for every extension.
        if code == "UNEXPECTED_EXTENSION_OBJECT" || code == "UNDECLARED_EXTENSION" {
            return true;
        }
        let steps: Vec<&str> = pointer.split('/').collect();
        let in_unimplemented = steps.windows(2).any(|w| {
            w[0] == "extensions" && !IMPLEMENTED.contains(&w[1]) && !required.contains(&w[1]) && w[1].contains('_')
        });
        !in_unimplemented
    })
}

/// The JSON of a .gltf or .glb file, and the GLB binary chunk.
fn split(bytes: &[u8]) -> Option<(Value, Option<Vec<u8>>)> {
    if !bytes.starts_with(b"glTF") {
        return Some((serde_json::from_slice(bytes).ok()?, None));
    }
    let word = |i: usize| -> Option<usize> { Some(u32::from_le_bytes(bytes.get(i..i + 4)?.try_into().ok()?) as usize) };
    let json_len = word(12)?;
    let json = serde_json::from_slice(bytes.get(20..20 + json_len)?).ok()?;
    let bin_at = 20 + json_len;
    let bin = word(bin_at).and_then(|n| bytes.get(bin_at + 8..bin_at + 8 + n)).map(<[u8]>::to_vec);
    Some((json, bin))
}

fn glb(json: &Value, bin: Option<&[u8]>) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut chunks = Vec::new();
    chunks.extend((j.len() as u32).to_le_bytes());
    chunks.extend(b"JSON");
    chunks.extend(&j);
    if let Some(b) = bin {
        let mut b = b.to_vec();
        while !b.len().is_multiple_of(4) {
            b.push(0);
        }
        chunks.extend((b.len() as u32).to_le_bytes());
        chunks.extend(b"BIN\0");
        chunks.extend(&b);
    }
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((12 + chunks.len() as u32).to_le_bytes());
    out.extend(chunks);
    out
}

/// xorshift64*: deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> Option<&'a T> {
        (!items.is_empty()).then(|| &items[self.below(items.len())])
    }
}

/// A seed: a valid file's JSON and buffers, and the folder its external files are in.
struct Seed {
    name: String,
    json: Value,
    bin: Option<Vec<u8>>,
    folder: PathBuf,
}

/// Every JSON pointer below `v` to a value that `keep` accepts, outside extras and
/// EXT_mesh_gpu_instancing (whose contents the validator does not check).
fn pointers(v: &Value, at: String, keep: &dyn Fn(&str, &Value) -> bool, out: &mut Vec<String>) {
    if at.contains("/extras") || at.contains("EXT_mesh_gpu_instancing") {
        return;
    }
    if keep(&at, v) {
        out.push(at.clone());
    }
    match v {
        Value::Object(o) => o.iter().for_each(|(k, c)| pointers(c, format!("{at}/{k}"), keep, out)),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, c)| pointers(c, format!("{at}/{i}"), keep, out)),
        _ => {}
    }
}

/// The bytes of buffer `b` of a seed: the GLB chunk, a data URI's, or an external file's.
fn buffer_bytes(seed: &Seed, b: usize) -> Option<Vec<u8>> {
    let buffer = seed.json.get("buffers")?.get(b)?;
    match buffer.get("uri").and_then(Value::as_str) {
        None => seed.bin.clone().filter(|_| b == 0),
        Some(uri) => match parse_data_uri(uri) {
            Some((_, data)) => data.ok(),
            None => std::fs::read(seed.folder.join(uri)).ok(),
        },
    }
}

/// A mutant: its class, and the files to write (name -> bytes).
struct Mutant {
    class: &'static str,
    what: String,
    json: Value,
    bin: Option<Vec<u8>>,
    /// A rewritten external buffer: (buffer index, bytes).
    external: Option<(usize, Vec<u8>)>,
}

/// Mutation classes, in the order seeds take them (data and extensions, the policy's
/// newest checks, twice).
const CLASSES: &[&str] = &["data", "number", "extension", "index", "data", "remove", "string", "extension", "rotation"];

fn mutate(seed: &Seed, rng: &mut Rng, class: &'static str) -> Option<Mutant> {
    let mut json = seed.json.clone();
    let mut bin = seed.bin.clone();
    let mut external = None;
    let what: String;
    match class {
        "number" | "index" => {
            let mut found = Vec::new();
            let index_like = |p: &str| {
                let last = p.rsplit('/').next().unwrap_or_default();
                let parent = p.rsplit('/').nth(1).unwrap_or_default();
                matches!(
                    last,
                    "bufferView"
                        | "buffer"
                        | "indices"
                        | "material"
                        | "mesh"
                        | "skin"
                        | "camera"
                        | "input"
                        | "output"
                        | "sampler"
                        | "node"
                        | "source"
                        | "index"
                        | "texCoord"
                        | "skeleton"
                        | "inverseBindMatrices"
                        | "scene"
                        | "light"
                        | "byteOffset"
                        | "count"
                        | "byteStride"
                        | "componentType"
                        | "byteLength"
                ) || matches!(parent, "attributes" | "children" | "joints" | "nodes")
                    || p.contains("/targets/")
            };
            let want_index = class == "index";
            pointers(&json, String::new(), &|p, v| v.is_number() && index_like(p) == want_index, &mut found);
            let p = rng.pick(&found)?.clone();
            let old = json.pointer(&p)?.as_f64()?;
            let new: Value = if want_index {
                match rng.below(4) {
                    0 => json!(old as i64 + 1),
                    1 => json!(old as i64 - 1),
                    2 => json!(old as i64 + 1000),
                    _ => json!(0),
                }
            } else {
                match rng.below(11) {
                    0 => json!(-1.0),
                    1 => json!(0),
                    2 => json!(1.5),
                    3 => json!(2.0),
                    4 => json!(1e9),
                    5 => json!(-1e-4),
                    6 => json!(old + 1.0),
                    7 => json!(old * 1.01),
                    8 => json!(-old),
                    9 => json!(4294967296u64),
                    _ => json!(1e39),
                }
            };
            what = format!("{p}: {old} -> {new}");
            *json.pointer_mut(&p)? = new;
        }
        "remove" => {
            let mut found = Vec::new();
            pointers(&json, String::new(), &|p, _| p.matches('/').count() >= 2, &mut found);
            let p = rng.pick(&found)?.clone();
            let (parent, key) = p.rsplit_once('/')?;
            match json.pointer_mut(parent)? {
                Value::Object(o) => {
                    o.remove(key)?;
                }
                Value::Array(a) => {
                    a.remove(key.parse().ok()?);
                }
                _ => return None,
            }
            what = format!("removed {p}");
        }
        "string" => {
            let mut found = Vec::new();
            let skip = |p: &str| p.ends_with("/name") || p.contains("/uri") || p.starts_with("/asset/generator");
            pointers(&json, String::new(), &|p, v| v.is_string() && !skip(p), &mut found);
            let p = rng.pick(&found)?.clone();
            let values = [
                "SCALAR",
                "VEC2",
                "VEC3",
                "VEC4",
                "MAT4",
                "rotation",
                "translation",
                "scale",
                "weights",
                "STEP",
                "CUBICSPLINE",
                "LINEAR",
                "MASK",
                "BLEND",
                "OPAQUE",
                "image/png",
                "image/jpeg",
                "image/webp",
                "2.1",
                "3.0",
                "x",
            ];
            let new = *rng.pick(&values)?;
            what = format!("{p}: -> {new}");
            *json.pointer_mut(&p)? = json!(new);
        }
        "rotation" => {
            let nodes = json.get_mut("nodes")?.as_array_mut()?;
            let n = rng.below(nodes.len());
            let node = nodes.get_mut(n)?.as_object_mut()?;
            if node.contains_key("matrix") {
                let m = node.get_mut("matrix")?.as_array_mut()?;
                let k = rng.below(16);
                let old = m[k].as_f64()?;
                m[k] = json!(old + [0.5, 1e-6, -1.0, 1e-3][rng.below(4)]);
                what = format!("/nodes/{n}/matrix/{k} from {old}");
            } else {
                let q: Vec<f64> = match rng.below(4) {
                    0 => vec![0.0, 0.0, 0.0, 0.0],
                    1 => vec![0.0, 0.0, 0.0, 1.004],
                    2 => vec![0.0, 0.0, 0.0, 1.02],
                    _ => vec![0.6, 0.0, 0.0, 0.8],
                };
                what = format!("/nodes/{n}/rotation = {q:?}");
                node.insert("rotation".into(), json!(q));
            }
        }
        "data" => {
            let accessors = json.get("accessors")?.as_array()?;
            let a = rng.below(accessors.len());
            let acc = &accessors[a];
            let view_index = acc.get("bufferView")?.as_u64()? as usize;
            let view = json.get("bufferViews")?.get(view_index)?;
            let b = view.get("buffer")?.as_u64()? as usize;
            let ct = acc.get("componentType")?.as_u64()?;
            let comps = match acc.get("type")?.as_str()? {
                "SCALAR" => 1,
                "VEC2" => 2,
                "VEC3" => 3,
                "VEC4" => 4,
                "MAT4" => 16,
                _ => return None,
            };
            let size = match ct {
                5120 | 5121 => 1,
                5122 | 5123 => 2,
                _ => 4,
            };
            let count = acc.get("count")?.as_u64()? as usize;
            let stride = view.get("byteStride").and_then(Value::as_u64).map_or(size * comps, |s| s as usize);
            let (e, c) = (rng.below(count), rng.below(comps));
            let at = view.get("byteOffset").and_then(Value::as_u64).unwrap_or(0) as usize
                + acc.get("byteOffset").and_then(Value::as_u64).unwrap_or(0) as usize
                + e * stride
                + c * size;
            let mut bytes = buffer_bytes(seed, b)?;
            let slot = bytes.get_mut(at..at + size)?;
            let new: Vec<u8> = match ct {
                5126 => {
                    let old = f32::from_le_bytes(slot[..4].try_into().ok()?);
                    let v = [f32::NAN, f32::INFINITY, -1.0, 2.0, 1e6, 0.0, old * 1.1, old + 1e-3, -old][rng.below(9)];
                    v.to_le_bytes().to_vec()
                }
                _ => {
                    let max = (1u64 << (8 * size)) - 1;
                    let old = slot.iter().rev().fold(0u64, |acc, b| acc << 8 | *b as u64);
                    let v = [0, max, max - 1, old + 1, old.saturating_sub(1), 255][rng.below(6)] & max;
                    v.to_le_bytes()[..size].to_vec()
                }
            };
            slot.copy_from_slice(&new);
            what = format!("accessors[{a}] element {e} component {c} = {new:?}");
            let uri = json["buffers"][b].get("uri").and_then(Value::as_str).map(str::to_string);
            match uri {
                None => bin = Some(bytes),
                Some(u) if u.starts_with("data:") => {
                    json["buffers"][b]["uri"] =
                        json!(format!("data:application/octet-stream;base64,{}", base64_encode(&bytes)));
                }
                Some(_) => external = Some((b, bytes)),
            }
        }
        _ => {
            what = mutate_extension(&mut json, rng)?;
        }
    }
    Some(Mutant { class, what, json, bin, external })
}

/// Adds, breaks or moves an extension object; declares it (mostly) and sometimes requires it.
fn mutate_extension(json: &mut Value, rng: &mut Rng) -> Option<String> {
    let count = |k: &str, json: &Value| json.get(k).and_then(Value::as_array).map_or(0, Vec::len);
    let light_values = [
        json!({"type": "point"}),
        json!({"type": "point", "color": [1.2, 0, 0]}),
        json!({"type": "spot", "spot": {"innerConeAngle": 0.8, "outerConeAngle": 0.5}}),
        json!({"type": "spot", "spot": {"outerConeAngle": 2.0}}),
        json!({"type": "directional", "intensity": -3}),
        json!({"type": "point", "range": 0}),
        json!({"type": "spot", "spot": {}}),
        json!({"type": "point", "range": 5, "intensity": 2}),
    ];
    let (name, what): (&str, String) = match rng.below(7) {
        0 => {
            let light = rng.pick(&light_values)?.clone();
            json["extensions"]["KHR_lights_punctual"] = json!({"lights": [light.clone()]});
            let nodes = count("nodes", json);
            if nodes > 0 {
                let n = rng.below(nodes);
                json["nodes"][n]["extensions"]["KHR_lights_punctual"] = json!({"light": rng.below(2)});
            }
            ("KHR_lights_punctual", format!("light {light}"))
        }
        1 => {
            let m = rng.below(count("materials", json).max(1));
            json.pointer(&format!("/materials/{m}"))?;
            let s = [-1.0, 0.0, 3.0][rng.below(3)];
            json["materials"][m]["extensions"]["KHR_materials_emissive_strength"] = json!({"emissiveStrength": s});
            if json["materials"][m].get("emissiveFactor").is_none() {
                json["materials"][m]["emissiveFactor"] = json!([1, 1, 1]);
            }
            ("KHR_materials_emissive_strength", format!("materials[{m}] emissiveStrength {s}"))
        }
        2 => {
            let m = rng.below(count("materials", json).max(1));
            let info = json.pointer_mut(&format!("/materials/{m}/pbrMetallicRoughness/baseColorTexture"))?;
            let t = [
                json!({"offset": [0.5, 0.5]}),
                json!({"offset": [1, 2, 3]}),
                json!({"scale": [2]}),
                json!({"rotation": 0.3, "texCoord": 0}),
                json!({"texCoord": -1}),
            ][rng.below(5)]
            .clone();
            info["extensions"]["KHR_texture_transform"] = t.clone();
            ("KHR_texture_transform", format!("materials[{m}] baseColorTexture transform {t}"))
        }
        3 => {
            // Unimplemented here: contents are only worth a warning, unless required.
            let m = rng.below(count("materials", json).max(1));
            json.pointer(&format!("/materials/{m}"))?;
            let f = [0.5, 2.0, -1.0][rng.below(3)];
            json["materials"][m]["extensions"]["KHR_materials_clearcoat"] = json!({"clearcoatFactor": f});
            ("KHR_materials_clearcoat", format!("materials[{m}] clearcoatFactor {f}"))
        }
        4 => {
            let t = rng.below(count("textures", json).max(1));
            json.pointer(&format!("/textures/{t}"))?;
            let images = count("images", json);
            json["textures"][t]["extensions"]["EXT_texture_webp"] = json!({"source": rng.below(images + 1)});
            ("EXT_texture_webp", format!("textures[{t}] webp source (a PNG or JPEG image, or none)"))
        }
        5 => {
            // An extension object on a parent it does not belong to.
            let (ext, body, parent) = [
                ("KHR_lights_punctual", json!({"light": 0}), "/materials/0"),
                ("KHR_materials_unlit", json!({}), "/nodes/0"),
                ("KHR_texture_transform", json!({}), "/meshes/0"),
                ("KHR_materials_clearcoat", json!({}), "/textures/0"),
                ("KHR_materials_emissive_strength", json!({}), "/accessors/0"),
            ][rng.below(5)]
            .clone();
            let target = json.pointer_mut(parent)?;
            if !target.is_object() {
                return None;
            }
            target["extensions"][ext] = body;
            (ext, format!("{ext} placed on {parent}"))
        }
        _ => {
            let m = rng.below(count("materials", json).max(1));
            json.pointer(&format!("/materials/{m}"))?;
            json["materials"][m]["extensions"]["KHR_materials_unlit"] = json!({});
            ("KHR_materials_unlit", format!("materials[{m}] unlit"))
        }
    };
    let declare = rng.below(10);
    if declare > 0 {
        let used = json["extensionsUsed"].as_array().cloned().unwrap_or_default();
        if !used.iter().any(|e| e == name) {
            let mut used = used;
            used.push(json!(name));
            json["extensionsUsed"] = json!(used);
        }
    }
    if declare == 9 {
        let mut req = json["extensionsRequired"].as_array().cloned().unwrap_or_default();
        req.push(json!(name));
        json["extensionsRequired"] = json!(req);
    }
    Some(format!(
        "{what}{}",
        ["", " (undeclared)", " (required)"][(declare == 0) as usize + 2 * (declare == 9) as usize]
    ))
}

/// External files a .gltf seed names (relative paths only), to copy beside its mutants.
fn external_uris(json: &Value) -> Vec<String> {
    ["buffers", "images"]
        .iter()
        .flat_map(|k| json.get(*k).and_then(Value::as_array).cloned().unwrap_or_default())
        .filter_map(|b| b.get("uri").and_then(Value::as_str).map(str::to_string))
        .filter(|u| !u.starts_with("data:"))
        .collect()
}

fn seeds() -> Vec<Seed> {
    let root = common::assets_ref();
    let mut files = Vec::new();
    for entry in std::fs::read_dir(&root).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() && !p.file_name().unwrap().to_string_lossy().starts_with('_') {
            gltf_files(&p, &mut files);
        }
    }
    files.retain(|f| !f.to_string_lossy().contains("Draco"));
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    gltf_files(&models, &mut files);
    let mut corpus = Vec::new();
    gltf_files(&root.join("_glTF-Validator-tests"), &mut corpus);
    for f in corpus {
        let report = std::fs::read_to_string(format!("{}.report.json", f.display()));
        let valid = report
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .is_some_and(|r| r["issues"]["numErrors"] == 0);
        if valid {
            files.push(f);
        }
    }
    let mut out = Vec::new();
    for f in files {
        let Ok(bytes) = std::fs::read(&f) else { continue };
        let Some((json, bin)) = split(&bytes) else { continue };
        let folder = f.parent().unwrap().to_path_buf();
        let externals = external_uris(&json);
        // Small seeds only (the whole test must stay well under a minute in a debug build:
        // MetalRoughSpheresNoTextures' 3.1 million indices take seconds a load),
        // and only those whose external files are plain relative names.
        let size: u64 = bytes.len() as u64
            + externals
                .iter()
                .map(|u| std::fs::metadata(folder.join(u)).map_or(u64::MAX / 4, |m| m.len()))
                .sum::<u64>();
        let elements: u64 =
            json["accessors"].as_array().into_iter().flatten().filter_map(|a| a["count"].as_u64()).sum();
        if size > 400_000
            || elements > 200_000
            || externals.iter().any(|u| u.contains("..") || u.contains('%') || u.contains(':'))
        {
            continue;
        }
        let name = f.strip_prefix(&root).or_else(|_| f.strip_prefix(&models)).unwrap_or(&f).display().to_string();
        out.push(Seed { name, json, bin, folder });
    }
    out
}

/// The loader's verdict on each file, two threads (loading dominates the test's time).
fn load_all(files: &[PathBuf]) -> Vec<Result<(), String>> {
    let half = files.len().div_ceil(2);
    std::thread::scope(|s| {
        let parts: Vec<_> = files
            .chunks(half.max(1))
            .map(|chunk| {
                s.spawn(move || {
                    chunk.iter().map(|f| gltf_scene::load(f).map(|_| ()).map_err(|e| e.to_string())).collect::<Vec<_>>()
                })
            })
            .collect();
        parts.into_iter().flat_map(|p| p.join().unwrap()).collect()
    })
}

#[test]
fn mutants_agree_with_the_validator() {
    if !common::gltf_validator_available() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("yamidama-agreement-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let seeds = seeds();
    assert!(seeds.len() >= 40, "only {} seeds", seeds.len());
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    // (file, class, description, the mutant's JSON)
    let mut mutants: Vec<(PathBuf, &'static str, String, Value)> = Vec::new();
    const PER_SEED: usize = 4;
    for (s, seed) in seeds.iter().enumerate() {
        let folder = dir.join(format!("seed{s}"));
        std::fs::create_dir_all(&folder).unwrap();
        for uri in external_uris(&seed.json) {
            let to = folder.join(&uri);
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            let _ = std::fs::copy(seed.folder.join(&uri), to);
        }
        for k in 0..PER_SEED {
            let class = CLASSES[(s + k) % CLASSES.len()];
            let Some(mut m) = (0..8).find_map(|_| mutate(seed, &mut rng, class)) else { continue };
            if let Some((b, bytes)) = m.external.take() {
                let name = format!("m{k}-buffer{b}.bin");
                std::fs::write(folder.join(&name), bytes).unwrap();
                m.json["buffers"][b]["uri"] = json!(name);
            }
            let glb_file = seed.bin.is_some();
            let path = folder.join(format!("m{k}.{}", if glb_file { "glb" } else { "gltf" }));
            let bytes = if glb_file { glb(&m.json, m.bin.as_deref()) } else { serde_json::to_vec(&m.json).unwrap() };
            std::fs::write(&path, bytes).unwrap();
            mutants.push((path, m.class, format!("{}: {}", seed.name, m.what), m.json));
        }
    }
    let list = dir.join("list.txt");
    let names: Vec<String> = mutants.iter().map(|m| m.0.display().to_string()).collect();
    std::fs::write(&list, names.join("\n")).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/validate-gltf-batch.mjs");
    let node = std::process::Command::new("node")
        .arg(script)
        .arg(&list)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("node runs");
    let files: Vec<PathBuf> = mutants.iter().map(|m| m.0.clone()).collect();
    let verdicts = load_all(&files);
    let out = node.wait_with_output().unwrap();
    assert!(out.status.success(), "validator failed");
    let reports: std::collections::HashMap<String, Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .map(|r| (r["file"].as_str().unwrap().to_string(), r))
        .collect();
    let (mut invalid, mut agree, mut budget, mut skipped) = (0, 0, 0, 0);
    let mut per_class: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
    let mut disagreements = Vec::new();
    for ((path, class, what, json), verdict) in mutants.iter().zip(&verdicts) {
        let report = &reports[&path.display().to_string()];
        if report.get("exception").is_some() {
            skipped += 1;
            continue;
        }
        let errors: Vec<(String, String)> = report["errors"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| (e["code"].as_str().unwrap().to_string(), e["pointer"].as_str().unwrap().to_string()))
            .collect();
        let refuse = policy_refuses(&errors, Some(json));
        invalid += refuse as usize;
        let entry = per_class.entry(class).or_default();
        entry.0 += 1;
        match (refuse, verdict) {
            (true, Err(_)) | (false, Ok(())) => {
                agree += 1;
                entry.1 += 1;
            }
            // The loader's budgets are its own: a valid file beyond them is refused.
            (false, Err(e)) if allowed_refusal(e) => {
                budget += 1;
                entry.1 += 1;
            }
            (true, Ok(())) => disagreements.push(format!("accepted, validator: {errors:?}\n    {what}")),
            (false, Err(e)) => disagreements.push(format!("refused a valid file: {e}\n    {what}")),
        }
    }
    let n = mutants.len() - skipped;
    eprintln!(
        "{n} mutants of {} seeds: {invalid} invalid under the policy; {agree} verdicts agree, {budget} valid ones refused as allowed (budgets, floats beyond single precision), {} disagree ({skipped} the validator threw on)",
        seeds.len(),
        disagreements.len()
    );
    for (class, (total, ok)) in &per_class {
        eprintln!("  {class}: {ok} of {total} agree");
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(n >= 300, "only {n} mutants");
    assert!(disagreements.is_empty(), "{} disagreements:\n  {}", disagreements.len(), disagreements.join("\n  "));
}

#[test]
fn corpus_verdicts_follow_the_policy() {
    let corpus = common::assets_ref().join("_glTF-Validator-tests");
    let mut files = Vec::new();
    gltf_files(&corpus, &mut files);
    let (mut checked, mut disagreements) = (0, Vec::new());
    for f in &files {
        let Ok(text) = std::fs::read_to_string(format!("{}.report.json", f.display())) else { continue };
        let report: Value = serde_json::from_str(&text).unwrap();
        let errors: Vec<(String, String)> = report["issues"]["messages"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|m| m["severity"] == 0)
            .map(|m| (m["code"].as_str().unwrap().to_string(), m["pointer"].as_str().unwrap_or("").to_string()))
            .collect();
        let doc = std::fs::read(f).ok().and_then(|b| split(&b)).map(|d| d.0);
        let refuse = policy_refuses(&errors, doc.as_ref());
        checked += 1;
        match (refuse, gltf_scene::load(f)) {
            (true, Err(_)) | (false, Ok(_)) => {}
            (false, Err(e)) if allowed_refusal(&e.to_string()) => {}
            (true, Ok(_)) => disagreements.push(format!("{}: accepted, validator: {errors:?}", f.display())),
            (false, Err(e)) => disagreements.push(format!("refused a valid file: {e}")),
        }
    }
    eprintln!("{checked} corpus files, {} disagree with the policy", disagreements.len());
    assert!(checked >= 200);
    assert!(disagreements.is_empty(), "{}", disagreements.join("\n"));
}

/// A small valid skinned, animated triangle with an embedded buffer, after `json` and
/// `bytes` have rewritten it, written to a file. Accessors: 0 POSITION, 1 NORMAL, 2 JOINTS_0,
/// 3 WEIGHTS_0, 4 indices, 5 key times, 6 rotation keys, 7 inverse bind matrices.
fn triangle(name: &str, json: impl FnOnce(&mut Value), bytes: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let mut data = Vec::new();
    data.extend(f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0])); // 0: positions
    data.extend(f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0])); // 36: normals
    data.extend([0u8, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0]); // 72: joints
    data.extend(f32s(&[0.5, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.25, 0.75, 0.0, 0.0])); // 84: weights
    data.extend([0u8, 0, 1, 0, 2, 0, 0, 0]); // 132: indices, padded
    data.extend(f32s(&[0.0, 1.0])); // 140: times
    data.extend(f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.6, 0.0, 0.8])); // 148: rotations
    for _ in 0..2 {
        data.extend(f32s(&[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]));
        // 180: IBMs
    }
    let views: Vec<Value> = [
        (0, 36, Some(34962)),
        (36, 36, Some(34962)),
        (72, 12, Some(34962)),
        (84, 48, Some(34962)),
        (132, 6, Some(34963)),
        (140, 8, None),
        (148, 32, None),
        (180, 128, None),
    ]
    .iter()
    .map(|(o, l, t)| match t {
        Some(t) => json!({"buffer": 0, "byteOffset": o, "byteLength": l, "target": t}),
        None => json!({"buffer": 0, "byteOffset": o, "byteLength": l}),
    })
    .collect();
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "skin": 0}, {"rotation": [0, 0, 0, 1], "children": [2]}, {"translation": [1, 0, 0]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": 7}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "JOINTS_0": 2, "WEIGHTS_0": 3},
            "indices": 4, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}],
        "animations": [{"samplers": [{"input": 5, "output": 6}],
            "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 5, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
            {"bufferView": 6, "componentType": 5126, "count": 2, "type": "VEC4"},
            {"bufferView": 7, "componentType": 5126, "count": 2, "type": "MAT4"}
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": data.len()}],
    });
    json(&mut doc);
    bytes(&mut data);
    doc["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{}", base64_encode(&data)));
    let dir = std::env::temp_dir().join(format!("yamidama-classes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    path
}

fn set_f32(data: &mut [u8], at: usize, v: f32) {
    data[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

/// Expected verdicts of hand-made mutants, one or more per class (what the validator says of
/// each: an error, or only warnings). Runs without node.
#[test]
fn mutation_classes_without_node() {
    type Json = Box<dyn FnOnce(&mut Value)>;
    type Bytes = Box<dyn FnOnce(&mut Vec<u8>)>;
    let none_j = || -> Json { Box::new(|_| {}) };
    let none_b = || -> Bytes { Box::new(|_| {}) };
    // (name, JSON change, data change, None = loads, Some(part of the refusal))
    let cases: Vec<(&str, Json, Bytes, Option<&str>)> = vec![
        ("valid", none_j(), none_b(), None),
        // data
        ("nan", none_j(), Box::new(|d| set_f32(d, 4, f32::NAN)), Some("accessors[0]: element 0 holds NaN")),
        ("max", none_j(), Box::new(|d| set_f32(d, 12, 0.5)), Some("accessors[0].max[0] is 1")),
        ("normal", none_j(), Box::new(|d| set_f32(d, 44, 0.9)), Some("NORMAL (accessors[1]): element 0 has length")),
        ("joint", none_j(), Box::new(|d| d[73] = 2), Some("vertex 0 names joint 2")),
        ("duplicate joint", none_j(), Box::new(|d| d[73] = 0), Some("lists joint 0 twice")),
        ("weights", none_j(), Box::new(|d| set_f32(d, 88, 0.4)), Some("sum to 0.9")),
        (
            "negative weight",
            none_j(),
            Box::new(|d| {
                set_f32(d, 84, 1.5);
                set_f32(d, 88, -0.5)
            }),
            Some("negative weight"),
        ),
        ("index", none_j(), Box::new(|d| d[136] = 3), Some("element 2 is 3, past the primitive's 3 vertices")),
        (
            "restart",
            none_j(),
            Box::new(|d| {
                d[136] = 0xff;
                d[137] = 0xff
            }),
            Some("primitive restart"),
        ),
        (
            "time",
            Box::new(|j| j["accessors"][5]["max"] = json!([0])),
            Box::new(|d| set_f32(d, 144, 0.0)),
            Some("time 1 is 0, not after the previous 0"),
        ),
        ("zero quaternion", none_j(), Box::new(|d| set_f32(d, 160, 0.0)), Some("element 0 has length 0")),
        ("quaternion within tolerance", none_j(), Box::new(|d| set_f32(d, 160, 1.005)), None),
        ("ibm", none_j(), Box::new(|d| set_f32(d, 180 + 12, 0.5)), Some("matrix 0 has 0.5 at [3]")),
        // numbers and rotations
        (
            "factor",
            Box::new(|j| j["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"][0] = json!(1.5)),
            none_b(),
            Some("baseColorFactor[0] is 1.5, outside [0, 1]"),
        ),
        (
            "rotation",
            Box::new(|j| j["nodes"][2]["rotation"] = json!([0, 0, 0.6, 0.82])),
            none_b(),
            Some("not a unit quaternion"),
        ),
        (
            "float beyond single precision",
            Box::new(|j| j["nodes"][2]["translation"][0] = json!(1e39)),
            none_b(),
            Some("beyond single precision"),
        ),
        (
            "shear matrix",
            Box::new(|j| j["nodes"][2] = json!({"matrix": [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]})),
            none_b(),
            Some("not decomposable"),
        ),
        (
            "trs matrix",
            Box::new(|j| j["nodes"][2] = json!({"matrix": [0, 2, 0, 0, -2, 0, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1]})),
            none_b(),
            None,
        ),
        // indices and removed properties
        ("index off by one", Box::new(|j| j["meshes"][0]["primitives"][0]["indices"] = json!(8)), none_b(), Some("")),
        (
            "removed max",
            Box::new(|j| {
                j["accessors"][0].as_object_mut().unwrap().remove("max");
            }),
            none_b(),
            Some("POSITION accessor needs min and max"),
        ),
        (
            "empty min",
            Box::new(|j| j["accessors"][5]["min"] = json!([])),
            none_b(),
            Some("accessors[5].min has 0 values"),
        ),
        // enumerations the schema leaves open: warnings, the file loads
        (
            "interpolation",
            Box::new(|j| j["animations"][0]["samplers"][0]["interpolation"] = json!("MASK")),
            none_b(),
            None,
        ),
        ("alpha mode", Box::new(|j| j["materials"][0]["alphaMode"] = json!("X")), none_b(), None),
        ("target", Box::new(|j| j["bufferViews"][0]["target"] = json!(7)), none_b(), None),
        // extensions
        (
            "light",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_lights_punctual"]);
                j["extensions"] = json!({"KHR_lights_punctual": {"lights": [{"type": "point", "color": [2, 0, 0]}]}});
            }),
            none_b(),
            Some("lights[0].color holds 2"),
        ),
        (
            "misplaced",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_materials_unlit"]);
                j["nodes"][2]["extensions"] = json!({"KHR_materials_unlit": {}});
            }),
            none_b(),
            Some("nodes[2].extensions.KHR_materials_unlit: KHR_materials_unlit has no place"),
        ),
        (
            "undeclared",
            Box::new(|j| j["materials"][0]["extensions"] = json!({"KHR_materials_unlit": {}})),
            none_b(),
            Some("not declared in extensionsUsed"),
        ),
        (
            "unimplemented",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_materials_clearcoat"]);
                j["materials"][0]["extensions"] = json!({"KHR_materials_clearcoat": {"clearcoatFactor": 7}});
            }),
            none_b(),
            None,
        ),
        (
            "unimplemented required",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_materials_clearcoat"]);
                j["extensionsRequired"] = json!(["KHR_materials_clearcoat"]);
                j["materials"][0]["extensions"] = json!({"KHR_materials_clearcoat": {"clearcoatFactor": 7}});
            }),
            none_b(),
            Some("KHR_materials_clearcoat"),
        ),
        (
            "texture transform",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_texture_transform"]);
                j["materials"][0]["emissiveTexture"] =
                    json!({"index": 0, "extensions": {"KHR_texture_transform": {"scale": [1]}}});
                j["textures"] = json!([{}]);
            }),
            none_b(),
            Some("emissiveTexture.extensions.KHR_texture_transform.scale"),
        ),
    ];
    let mut failures = Vec::new();
    for (name, j, b, expected) in cases {
        let path = triangle(&name.replace(' ', "_"), j, b);
        let result = gltf_scene::load(&path);
        let ok = match (&result, expected) {
            (Ok(_), None) => true,
            (Err(e), Some(part)) => e.to_string().contains(part) && !e.to_string().contains('\n'),
            _ => false,
        };
        if !ok {
            failures.push(format!(
                "{name}: expected {expected:?}, got {:?}",
                result.map(|_| ()).map_err(|e| e.to_string())
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
