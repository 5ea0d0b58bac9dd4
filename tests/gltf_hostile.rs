//! Hostile glTF files (issue 14): each class of file that once made the loader abort, read
//! outside the asset's folder, or take gigabytes and seconds is generated here, in a temporary
//! folder, and must be refused with a one-line error naming the file and the field, or
//! survived, in bounded time and memory. Each case prints its message, time and peak memory.

mod common;

use common::TempDir;

use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use yamidama::assets::gltf_prepass::base64_encode;
use yamidama::assets::gltf_scene;

/// The cases measure the process's peak memory, so they run one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

/// A guard against hangs, not a speed test (the measured times are printed and go to
/// docs/robustness.md): the unbounded cases took tens of seconds to forever, a refusal takes
/// milliseconds, and a busy 2-core CI machine running a debug build may be many times slower.
const TIME_BOUND: Duration = Duration::from_secs(20);
const MEMORY_BOUND: u64 = 256 << 20;

fn status_kib(key: &str) -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// Runs `f`, returning its result, its time and how far the process's peak resident memory
/// rose above what it held before (the peak is reset first where Linux allows it).
fn measure<T>(f: impl FnOnce() -> T) -> (T, Duration, u64) {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let before = status_kib("VmRSS:");
    let t0 = Instant::now();
    let r = f();
    let t = t0.elapsed();
    let peak = status_kib("VmHWM:");
    (r, t, peak.saturating_sub(before) * 1024)
}

/// Loads `path`, which must be refused with a message that names the file and contains
/// `field`, fast and within the memory bound. Returns the message.
fn refused(case: &str, path: &Path, field: &str) -> String {
    let (r, t, mem) = measure(|| gltf_scene::load(path));
    let e = match r {
        Ok(_) => panic!("{case}: {} was loaded", path.display()),
        Err(e) => e.to_string(),
    };
    eprintln!("{case:<34} {:>7.1} ms {:>6.1} MiB  {e}", t.as_secs_f64() * 1e3, mem as f64 / (1 << 20) as f64);
    assert!(e.starts_with(&path.display().to_string()), "{case}: does not name the file: {e}");
    assert!(e.contains(field), "{case}: does not name {field}: {e}");
    assert!(!e.contains('\n'), "{case}: not one line: {e}");
    assert!(t < TIME_BOUND, "{case}: took {t:?}");
    assert!(mem < MEMORY_BOUND, "{case}: peak memory rose by {mem} bytes");
    e
}

fn data_uri(bytes: &[u8]) -> String {
    format!("data:application/octet-stream;base64,{}", base64_encode(bytes))
}

/// A valid textured triangle (positions, texture coordinates, u16 indices in one data URI)
/// with `primitives` primitives that share its accessors; `indices` are its corners.
fn triangle(indices: &[u16], primitives: usize) -> Value {
    let mut bin = Vec::new();
    for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0] {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    for i in indices {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let primitive = json!({"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2});
    json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": vec![primitive; primitives]}],
        "buffers": [{"byteLength": bin.len(), "uri": data_uri(&bin)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24},
            {"buffer": 0, "byteOffset": 60, "byteLength": indices.len() * 2}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": indices.len(), "type": "SCALAR"}
        ]
    })
}

/// A GLB container; `json_len` and `bin_len` override the chunk lengths it writes (lies).
fn glb(v: &Value, bin: &[u8], json_len: Option<u32>, bin_len: Option<u32>) -> Vec<u8> {
    let mut j = serde_json::to_vec(v).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let total = 12 + 8 + j.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&json_len.unwrap_or(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&bin_len.unwrap_or(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for b in bytes {
        c ^= *b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0xedb8_8320 } else { c >> 1 };
        }
    }
    !c
}

/// A real all-black RGBA PNG of `w`x`h`, which compresses very well; with `claim`, its
/// header is rewritten to say that size (as a small file that decodes huge would).
fn png(w: u32, h: u32, claim: Option<(u32, u32)>) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    image::RgbaImage::new(w, h).write_to(&mut out, image::ImageFormat::Png).unwrap();
    let mut b = out.into_inner();
    if let Some((cw, ch)) = claim {
        b[16..20].copy_from_slice(&cw.to_be_bytes());
        b[20..24].copy_from_slice(&ch.to_be_bytes());
        let crc = crc32(&b[12..29]);
        b[29..33].copy_from_slice(&crc.to_be_bytes());
    }
    b
}

/// A triangle whose 100 primitives each have a material whose texture is its own image, every
/// image naming the same `uri`.
fn hundred_images(uri: &str) -> Value {
    let mut v = triangle(&[0, 1, 2], 100);
    for (i, p) in v["meshes"][0]["primitives"].as_array_mut().unwrap().iter_mut().enumerate() {
        p["material"] = json!(i);
    }
    v["images"] = json!(vec![json!({"uri": uri}); 100]);
    v["textures"] = json!((0..100).map(|i| json!({"source": i})).collect::<Vec<_>>());
    v["materials"] = json!((0..100)
        .map(|i| json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": i}}}))
        .collect::<Vec<_>>());
    v
}

#[test]
fn hostile_files_are_refused_or_survived_in_bounded_time_and_memory() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let d = TempDir::new("hostile-load");

    // The control: the triangle itself loads, so every refusal below is the hostile part's.
    let ok = d.gltf("ok.gltf", &triangle(&[0, 1, 2], 1));
    let scene = gltf_scene::load(&ok).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((scene.meshes.len(), scene.draws.len()), (1, 1));

    // Node hierarchies that are not a forest, in every spelling of an index.
    let nodes = |nodes: Value, roots: Value| {
        let mut v = triangle(&[0, 1, 2], 1);
        v["nodes"] = nodes;
        v["scenes"] = json!([{"nodes": roots}]);
        v
    };
    let cases = [
        ("cycle, float indices", json!([{"mesh": 0, "children": [1.0]}, {"children": [0.0]}]), json!([0]), "nodes["),
        (
            "cycle, not from a root",
            json!([{"mesh": 0}, {"children": [2.0]}, {"children": [1.0]}]),
            json!([0]),
            "nodes[",
        ),
        ("child twice, float", json!([{"mesh": 0, "children": [1, 1.0]}, {"mesh": 0}]), json!([0]), "nodes[1]"),
        (
            "child of two parents",
            json!([{"children": [2.0]}, {"children": [2]}, {"mesh": 0}]),
            json!([0, 1]),
            "nodes[2]",
        ),
        ("child index 1.5", json!([{"mesh": 0, "children": [1.5]}, {}]), json!([0]), "nodes[0].children"),
        ("scene root twice", json!([{"mesh": 0}]), json!([0, 0.0]), "scenes[0].nodes"),
    ];
    for (case, n, roots, field) in cases {
        refused(case, &d.gltf("nodes.gltf", &nodes(n, roots)), field);
    }
    // A chain where every node lists the next twice: 2^40 paths if it were walked.
    let chain: Vec<Value> = (0..40).map(|i| json!({"mesh": 0, "children": [i as f64 + 1.0, i + 1]})).collect();
    let mut chain = chain;
    chain.push(json!({"mesh": 0}));
    refused("exponential DAG", &d.gltf("dag.gltf", &nodes(json!(chain), json!([0]))), "nodes[1]");

    // A chain of 100000 nodes (checks that walk up from every node would be quadratic).
    let chain: Vec<Value> =
        (0..100_000).map(|i| if i < 99_999 { json!({"children": [i + 1]}) } else { json!({"mesh": 0}) }).collect();
    refused("100000-node chain", &d.gltf("chain.gltf", &nodes(json!(chain), json!([0]))), "nodes[65]");
    let mut ring: Vec<Value> = (0..100_000).map(|i| json!({"children": [(i + 1) % 100_000]})).collect();
    ring.push(json!({"mesh": 0}));
    refused("100000-node cycle", &d.gltf("ring.gltf", &nodes(json!(ring), json!([100_000]))), "part of a cycle");

    // 2M tiny values in 4 MB of JSON (each would take hundreds of bytes parsed).
    let mut v = triangle(&[0, 1, 2], 1);
    v["extras"] = json!(vec![json!([]); 2_000_000]);
    refused("2M JSON values", &d.gltf("values.gltf", &v), "values, above the budget");

    // Sizes and counts the file does not hold.
    let mut v = triangle(&[0, 1, 2], 1);
    v["buffers"].as_array_mut().unwrap().push(json!({"byteLength": 4.0e12}));
    refused("huge byteLength, no uri", &d.gltf("buf.gltf", &v), "buffers[1].byteLength");
    let mut v = triangle(&[0, 1, 2], 1);
    v["accessors"].as_array_mut().unwrap().push(json!({"componentType": 5126, "count": 1.0e9, "type": "VEC3"}));
    refused("accessor, no bufferView, huge count", &d.gltf("acc.gltf", &v), "accessors[3].count");
    let mut v = triangle(&[0, 1, 2], 1);
    v["accessors"][0] =
        json!({"componentType": 5126, "count": 4000000000u64, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]});
    refused("POSITION without data, huge count", &d.gltf("pos.gltf", &v), "accessors[0].count");
    let mut v = triangle(&[0, 1, 2], 1);
    v["accessors"].as_array_mut().unwrap().push(json!({"componentType": 5126, "count": 1000000, "type": "VEC3",
        "sparse": {"count": 1000000, "indices": {"bufferView": 2, "componentType": 5125}, "values": {"bufferView": 1}}}));
    refused("sparse count past its views", &d.gltf("sparse.gltf", &v), "accessors[3].sparse");
    // Indices from zeros the file does not hold, flat shaded (no normals): 16M corners.
    let mut v = triangle(&[0, 1, 2], 1);
    v["accessors"][2] = json!({"componentType": 5121, "count": 16000000, "type": "SCALAR"});
    refused("flat shading of 16M zero indices", &d.gltf("flat.gltf", &v), "meshes[0].primitives[0]");
    // Instancing: 5M instances from zeros, of one primitive.
    let mut v = triangle(&[0, 1, 2], 1);
    v["extensionsUsed"] = json!(["EXT_mesh_gpu_instancing"]);
    v["nodes"][0]["extensions"] = json!({"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 3}}});
    v["accessors"].as_array_mut().unwrap().push(json!({"componentType": 5126, "count": 5000000, "type": "VEC3"}));
    refused("5M instances", &d.gltf("inst.gltf", &v), "nodes[0].extensions.EXT_mesh_gpu_instancing");
    // A mesh of 1000 primitives used by 200 nodes: 200k draws.
    let mut v = triangle(&[0, 1, 2], 1000);
    v["nodes"] = json!(vec![json!({"mesh": 0}); 200]);
    v["scenes"] = json!([{"nodes": (0..200).collect::<Vec<_>>()}]);
    refused("200 nodes x 1000 primitives", &d.gltf("draws.gltf", &v), "nodes[");
    // Joints: 70000 in one skin.
    let mut v = triangle(&[0, 1, 2], 1);
    v["skins"] = json!([{"joints": (0..70000).collect::<Vec<_>>()}]);
    refused("70000 skin joints", &d.gltf("joints.gltf", &v), "skins[0].joints");
    // A texture coordinate set number of 10^15 (a loop up to it would never end).
    let mut v = hundred_images("big.png");
    v["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = json!(1.0e15);
    refused("texCoord 10^15", &d.gltf("texcoord.gltf", &v), "meshes[0].primitives[0]");
    // Indices past the vertices.
    refused(
        "index past the vertices",
        &d.gltf("idx.gltf", &triangle(&[0, 1, 7], 1)),
        "meshes[0].primitives[0].indices (accessors[2])",
    );

    // GLB chunk lengths that lie.
    let v = triangle(&[0, 1, 2], 1);
    refused("GLB JSON length past the end", &d.write("j.glb", &glb(&v, &[0; 8], Some(1 << 30), None)), "chunk 0");
    refused("GLB BIN length past the end", &d.write("b.glb", &glb(&v, &[0; 8], None, Some(0xffff_fff0))), "chunk 1");
    let mut g = glb(&v, &[0; 8], None, None);
    g[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    refused("GLB total length past the end", &d.write("t.glb", &g), "header says");
    let mut v = triangle(&[0, 1, 2], 1);
    v["buffers"].as_array_mut().unwrap().insert(0, json!({"byteLength": 1000000000}));
    for view in v["bufferViews"].as_array_mut().unwrap() {
        view["buffer"] = json!(1);
    }
    refused("GLB buffer 0 longer than BIN", &d.write("l.glb", &glb(&v, &[0; 8], None, None)), "buffers[0].byteLength");

    // URIs that lead out of the asset's folder or to things that are not files.
    let outside = TempDir::new("hostile-outside");
    let secret = outside.write("secret.bin", &[7; 64]);
    std::os::unix::fs::symlink(&secret, d.0.join("link.bin")).unwrap();
    std::os::unix::fs::symlink(&outside.0, d.0.join("updir")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.0.join("zero.bin")).unwrap();
    std::os::unix::fs::symlink("/dev/stdin", d.0.join("stdin.bin")).unwrap();
    std::fs::create_dir_all(d.0.join("folder.bin")).unwrap();
    let fifo = d.0.join("fifo.bin");
    let have_fifo = std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    let escape = format!("../{}/secret.bin", outside.0.file_name().unwrap().to_str().unwrap());
    let mut uris = vec![
        ("/dev/zero", "absolute path"),
        ("/dev/stdin", "absolute path"),
        ("/etc/passwd", "absolute path"),
        ("%2Fetc%2Fpasswd", "absolute path"),
        ("file:///etc/passwd", "not a relative path"),
        ("../../../../../../etc/passwd", "out of the asset's folder"),
        (escape.as_str(), "out of the asset's folder"),
        ("link.bin", "out of the asset's folder"),
        ("updir/secret.bin", "out of the asset's folder"),
        ("zero.bin", "out of the asset's folder"),
        ("stdin.bin", "stdin.bin"),
        ("folder.bin", "not a regular file"),
        ("missing.bin", "cannot open"),
    ];
    if have_fifo {
        uris.push(("fifo.bin", "not a regular file"));
    }
    for (uri, what) in &uris {
        let mut v = triangle(&[0, 1, 2], 1);
        v["buffers"][0]["uri"] = json!(uri);
        let e = refused(&format!("buffer uri {uri}"), &d.gltf("uri.gltf", &v), "buffers[0]");
        assert!(e.contains(what), "{uri}: {e}");
        let v = hundred_images(uri);
        let e = refused(&format!("image uri {uri}"), &d.gltf("img.gltf", &v), "images[0]");
        assert!(e.contains(what), "{uri}: {e}");
        // Animation clips read their buffers the same way.
        let mut v = triangle(&[0, 1, 2], 1);
        v["buffers"][0]["uri"] = json!(uri);
        let clips = gltf_scene::load_clips(&d.gltf("clips.gltf", &v));
        assert!(clips.as_ref().is_err_and(|e| e.to_string().contains(what)), "clips of {uri}: {:?}", clips.err());
    }
    // A file in the folder shorter than byteLength, and one longer (read only as far as needed).
    let bin: Vec<u8> = serde_json::from_value::<String>(triangle(&[0, 1, 2], 1)["buffers"][0]["uri"].clone())
        .ok()
        .and_then(|u| yamidama::assets::gltf_prepass::parse_data_uri(&u).and_then(|(_, d)| d.ok()))
        .unwrap();
    d.write("short.bin", &bin[..20]);
    let mut v = triangle(&[0, 1, 2], 1);
    v["buffers"][0]["uri"] = json!("short.bin");
    refused("buffer file shorter than byteLength", &d.gltf("short.gltf", &v), "buffers[0].uri");
    let mut long = bin.clone();
    long.resize(8 << 20, 0xAB);
    d.write("long%20file.bin", &long);
    v["buffers"][0]["uri"] = json!("long%2520file.bin");
    let (r, t, mem) = measure(|| gltf_scene::load(&d.gltf("long.gltf", &v)));
    eprintln!(
        "{:<34} {:>7.1} ms {:>6.1} MiB  loaded",
        "buffer file longer than byteLength",
        t.as_secs_f64() * 1e3,
        mem as f64 / 1048576.0
    );
    r.unwrap_or_else(|e| panic!("{e}"));
    assert!(mem < 4 << 20, "read {mem} bytes more than the 64 the buffer needs");

    // Images: too large a side, one PNG that decodes big named by 100 images, and one that
    // fits, decoded once.
    d.write("huge-side.png", &png(16, 16, Some((20000, 20000))));
    refused("image 20000x20000", &d.gltf("side.gltf", &hundred_images("huge-side.png")), "images[0]");
    d.write("bomb.png", &png(256, 256, Some((12000, 12000))));
    refused("100 images of one 12000x12000 PNG", &d.gltf("bomb.gltf", &hundred_images("bomb.png")), "images[0]");
    let mut v = hundred_images("bomb.png");
    let uri = format!("data:image/png;base64,{}", base64_encode(&png(256, 256, Some((12000, 12000)))));
    v["images"] = json!(vec![json!({"uri": uri}); 100]);
    refused("same, as 100 equal data URIs", &d.gltf("bomb2.gltf", &v), "images[0]");
    d.write("big.png", &png(2048, 2048, None));
    let path = d.gltf("shared.gltf", &hundred_images("./big.png"));
    let (r, t, mem) = measure(|| gltf_scene::load(&path));
    let scene = r.unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{:<34} {:>7.1} ms {:>6.1} MiB  loaded, {} image(s)",
        "100 images of one 2048x2048 PNG",
        t.as_secs_f64() * 1e3,
        mem as f64 / 1048576.0,
        scene.images.len()
    );
    assert_eq!(scene.images.len(), 1, "one decoded image for one source");
    assert_eq!(scene.draws.len(), 100);
    assert!(scene.draws.iter().all(|d| d.material.base_color_texture.is_some_and(|t| t.image == 0)));
    assert!(t < TIME_BOUND && mem < 3 * (16 << 20) + (32 << 20), "{t:?}, {mem} bytes");

    // The main file itself must be a regular file.
    let (r, _, _) = measure(|| gltf_scene::load(Path::new("/dev/zero")));
    assert!(r.is_err_and(|e| e.to_string().contains("not a regular file")));
}

/// The device's maxImageDimension2D is checked where textures are uploaded (the headless
/// render and the window both go through it): an image wider than any GPU takes is refused
/// with its name before anything is allocated.
#[test]
fn images_above_the_device_limit_are_refused_at_upload() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut scene = yamidama::scene::demo::demo();
    let name = "hostile.gltf: images[3]";
    scene.images.push(yamidama::scene::ImageData {
        name: name.into(),
        width: 32769,
        height: 1,
        rgba8: vec![0; 32769 * 4],
        srgb: true,
    });
    let mut args = common::small_render(16, 16);
    args.frames = 1;
    let e = match yamidama::app::headless::render_scene(&scene, &args, &[]) {
        Ok(_) => panic!("a 32769-pixel-wide image was uploaded"),
        Err(e) => format!("{e:#}"),
    };
    assert!(e.contains(name) && e.contains("maxImageDimension2D"), "{e}");
}

/// `triangle` with a NORMAL accessor (one per vertex, +Z), so its vertices are shared rather
/// than flat shaded: three vertices for all of its triangles.
fn smooth_triangle(indices: &[u16]) -> Value {
    let mut v = triangle(indices, 1);
    let normals: Vec<u8> = [0.0f32, 0.0, 1.0].repeat(3).iter().flat_map(|c| c.to_le_bytes()).collect();
    v["buffers"].as_array_mut().unwrap().push(json!({"byteLength": 36, "uri": data_uri(&normals)}));
    v["bufferViews"].as_array_mut().unwrap().push(json!({"buffer": 1, "byteOffset": 0, "byteLength": 36}));
    v["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3"}));
    v["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(3);
    v
}

/// Tiny files whose few vertices carry many triangles: tangent generation stays linear on
/// coincident triangles (MikkTSpace took 12.8 s on 30000 of them), and triangles repeated by
/// instancing or the hierarchy are held to the drawn-index budget.
#[test]
fn coincident_and_repeated_triangles_are_bounded() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let d = TempDir::new("hostile-tris");
    let tri = [0u16, 1, 2];

    // 30000 identical triangles on 3 shared vertices, and the same flat shaded (90000
    // vertices at 3 positions): loaded, every tangent unit length and perpendicular to its
    // normal, in bounded time.
    for (case, v) in [
        ("30000 coincident triangles", smooth_triangle(&tri.repeat(30000))),
        ("30000 coincident, flat", triangle(&tri.repeat(30000), 1)),
    ] {
        let path = d.gltf("coincident.gltf", &v);
        let (r, t, mem) = measure(|| gltf_scene::load(&path));
        let scene = r.unwrap_or_else(|e| panic!("{case}: {e}"));
        eprintln!("{case:<34} {:>7.1} ms {:>6.1} MiB  loaded", t.as_secs_f64() * 1e3, mem as f64 / (1 << 20) as f64);
        assert!(t < TIME_BOUND, "{case}: took {t:?}");
        assert!(mem < MEMORY_BOUND, "{case}: peak memory rose by {mem} bytes");
        let m = &scene.meshes[0];
        assert_eq!(m.indices.len(), 90000, "{case}");
        for v in &m.vertices {
            let (n, tg) = (glam::Vec3::from(v.normal), glam::Vec4::from(v.tangent));
            assert!((tg.truncate().length() - 1.0).abs() < 1e-3 && tg.truncate().dot(n).abs() < 1e-3, "{case}: {v:?}");
            assert!(tg.w == 1.0 || tg.w == -1.0, "{case}: {v:?}");
        }
    }

    // 8000 good triangles and 8000 degenerate ones (two corners at one position) on vertices
    // of their own: MikkTSpace searches every good corner for each degenerate corner
    // (2 * 10^8 steps; 20000 of each took over 40 s).
    let (mut pos, mut idx) = (Vec::<[f32; 3]>::new(), Vec::<u32>::new());
    for t in 0..8000u32 {
        let (b, x) = (pos.len() as u32, t as f32);
        pos.extend([[x, 0.0, 0.0], [x, 1.0, 0.0], [x, 0.0, 1.0]]);
        idx.extend([b, b + 1, b + 2]);
        let b = pos.len() as u32;
        pos.extend([[x, 5.0, 5.0], [x, 6.0, 6.0]]);
        idx.extend([b, b, b + 1]);
    }
    let mut bin: Vec<u8> = pos.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
    bin.extend(pos.iter().flat_map(|_| [0.0f32, 0.0, 1.0]).flat_map(|c| c.to_le_bytes()));
    bin.extend(idx.iter().flat_map(|i| i.to_le_bytes()));
    let n = pos.len();
    let v = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "buffers": [{"byteLength": bin.len(), "uri": data_uri(&bin)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12 * n},
            {"buffer": 0, "byteOffset": 12 * n, "byteLength": 12 * n},
            {"buffer": 0, "byteOffset": 24 * n, "byteLength": 4 * idx.len()}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": [0, 0, 0], "max": [7999, 6, 6]},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": idx.len(), "type": "SCALAR"}
        ]
    });
    let path = d.gltf("degenerate.gltf", &v);
    let (r, t, mem) = measure(|| gltf_scene::load(&path));
    let scene = r.unwrap_or_else(|e| panic!("degenerate triangles: {e}"));
    eprintln!(
        "{:<34} {:>7.1} ms {:>6.1} MiB  loaded",
        "8000 good + 8000 degenerate",
        t.as_secs_f64() * 1e3,
        mem as f64 / (1 << 20) as f64
    );
    assert!(t < TIME_BOUND, "degenerate triangles: took {t:?}");
    assert!(scene.meshes[0].vertices.iter().all(|v| v.tangent.iter().all(|c| c.is_finite())));

    // 3000 indices drawn by 10000 instances from zeros: 30M drawn indices, refused before the
    // instances are read (the draws are within their budget).
    let mut v = triangle(&tri.repeat(1000), 1);
    v["extensionsUsed"] = json!(["EXT_mesh_gpu_instancing"]);
    v["nodes"][0]["extensions"] = json!({"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 3}}});
    v["accessors"].as_array_mut().unwrap().push(json!({"componentType": 5126, "count": 10000, "type": "VEC3"}));
    let e = refused(
        "10000 instances x 1000 triangles",
        &d.gltf("inst.gltf", &v),
        "nodes[0].extensions.EXT_mesh_gpu_instancing",
    );
    assert!(e.contains("16777216 drawn indices"), "{e}");
    // 90000 indices drawn by 200 nodes: 18M drawn indices through the hierarchy.
    let mut v = triangle(&tri.repeat(30000), 1);
    v["nodes"] = json!(vec![json!({"mesh": 0}); 200]);
    v["scenes"] = json!([{"nodes": (0..200).collect::<Vec<_>>()}]);
    let e = refused("200 nodes x 30000 triangles", &d.gltf("nodes.gltf", &v), "(meshes[0].primitives[0])");
    assert!(e.contains("more than 16777216 indices"), "{e}");
}
