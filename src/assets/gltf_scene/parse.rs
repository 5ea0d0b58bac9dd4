//! Reading a glTF or GLB file into the parser's document and its buffers: the GLB container
//! checked (`glb.rs`), JSON budgets, the structure checks of `gltf_checks`, the pre-pass that
//! rewrites what the parser refuses, required extensions, and the buffers read within their
//! budgets. The parser runs behind a quiet `catch_unwind`, since it panics on some files.

use std::collections::HashMap;
use std::path::Path;

use super::glb::{check_glb, glb_bin_chunk};
use crate::assets::gltf_texture_ext::{self, TextureExtensions};
use crate::assets::{gltf_io, AssetError};

/// Extensions a file may *require* and still be drawn correctly: those the loader reads
/// (one list, `gltf_checks::extensions::IMPLEMENTED`; the pre-pass takes the ones the parser
/// does not know off `extensionsRequired` before the parser sees them).
const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] = crate::assets::gltf_checks::extensions::IMPLEMENTED;

thread_local! {
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `catch_unwind` that keeps the default hook from printing a panic that is about to be
/// turned into an ordinary error (the parser crate panics on some malformed files).
pub(super) fn quiet_catch_unwind<T>(f: impl FnOnce() -> T + std::panic::UnwindSafe) -> Result<T, String> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            // YAMIDAMA_DEBUG_PANICS=1 shows them anyway, with where they happened.
            if !GUARDED.with(|g| g.get()) || std::env::var_os("YAMIDAMA_DEBUG_PANICS").is_some() {
                default(info);
            }
        }));
    });
    GUARDED.with(|g| g.set(true));
    let r = std::panic::catch_unwind(f);
    GUARDED.with(|g| g.set(false));
    r.map_err(|p| {
        p.downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into())
    })
}

/// A glTF file checked and parsed, with its buffers read.
pub(super) struct Parsed {
    pub(super) doc: gltf::Document,
    pub(super) buffers: Vec<gltf::buffer::Data>,
    pub(super) folder: gltf_io::Folder,
    /// EXT_mesh_gpu_instancing, which the parser does not read: node -> its attribute accessors.
    pub(super) instancing: HashMap<usize, [Option<usize>; 3]>,
    /// KHR_texture_transform and EXT_texture_webp, which it does not read either.
    pub(super) texture_ext: TextureExtensions,
    /// Bytes the file really holds: itself and its external buffers.
    pub(super) bytes_held: u64,
}

/// Reads, checks and parses a glTF or GLB file and reads its buffers, every cost checked
/// against what the file holds or a budget (`gltf_io.rs`) before it is paid.
pub(super) fn parse(path: &Path) -> Result<Parsed, AssetError> {
    let err = |m: String| AssetError::new(path, m);
    let bytes = gltf_io::read_main(path).map_err(err)?;
    let glb = bytes.starts_with(b"glTF");
    let (json, bin): (&[u8], Option<&[u8]>) = if glb {
        let length = check_glb(&bytes).map_err(|m| err(format!("not a valid GLB file: {m}")))?;
        if length < bytes.len() {
            log::warn!("{}: {} bytes after the end of the GLB container ignored", path.display(), bytes.len() - length);
        }
        let b = &bytes[..length];
        let len = u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize;
        (&b[20..20 + len], glb_bin_chunk(b))
    } else {
        (&bytes, None)
    };
    if json.len() as u64 > gltf_io::MAX_JSON_BYTES {
        return Err(err(format!(
            "its JSON is {}, above the {} budget",
            gltf_io::human(json.len() as u64),
            gltf_io::human(gltf_io::MAX_JSON_BYTES)
        )));
    }
    let values = gltf_io::json_values(json);
    if values > gltf_io::MAX_JSON_VALUES {
        return Err(err(format!(
            "its JSON holds about {values} values, above the budget of {}",
            gltf_io::MAX_JSON_VALUES
        )));
    }
    let text =
        std::str::from_utf8(json).map_err(|e| err(format!("not a valid glTF file: its JSON is not UTF-8 ({e})")))?;
    if text.starts_with('\u{feff}') {
        return Err(err("not a valid glTF file: its JSON starts with a byte order mark, which glTF forbids".into()));
    }
    let mut value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| err(format!("not a valid glTF file: {e}")))?;
    // Indices written as floats (`1.0`) become integers first, so that every check below and
    // the parser see the same indices.
    crate::assets::gltf_prepass::integral_floats_to_integers(&mut value);
    if glb {
        crate::assets::gltf_checks::check_glb_buffers(&value, bin.is_some()).map_err(err)?;
    }
    // The binary chunk stands for buffer 0 only when the file leaves that one without a uri.
    let first = value.get("buffers").and_then(|b| b.get(0));
    let bin = bin.filter(|_| first.is_some_and(|b| b.get("uri").is_none()));
    // What the file asks for without holding it, before anything else looks at its counts.
    crate::assets::gltf_checks::check_budgets(&value, bin.is_some()).map_err(err)?;
    crate::assets::gltf_checks::check(&value).map_err(err)?;
    let mut instancing: HashMap<usize, [Option<usize>; 3]> = HashMap::new();
    for (i, n) in value.get("nodes").and_then(|n| n.as_array()).into_iter().flatten().enumerate() {
        if let Some(a) = n.pointer("/extensions/EXT_mesh_gpu_instancing/attributes") {
            let acc = |k: &str| a.get(k).and_then(|v| v.as_u64()).map(|v| v as usize);
            instancing.insert(i, [acc("TRANSLATION"), acc("ROTATION"), acc("SCALE")]);
        }
    }
    let texture_ext = gltf_texture_ext::read(&value).map_err(err)?;
    // Valid constructs the parser refuses, rewritten for it (see gltf_prepass.rs). The parser
    // gets the JSON alone: buffers, the binary chunk included, are read here.
    for note in crate::assets::gltf_prepass::normalize(&mut value) {
        log::warn!("{}: {note}", path.display());
    }
    let json = serde_json::to_vec(&value).map_err(|e| err(format!("cannot re-encode its JSON: {e}")))?;
    let gltf = gltf::Gltf::from_slice(&json).map_err(|e| err(format!("not a valid glTF file: {e}")))?;
    drop(json);
    for ext in gltf.extensions_required() {
        if !SUPPORTED_REQUIRED_EXTENSIONS.contains(&ext) {
            return Err(err(format!("requires the extension {ext}, which this program does not support")));
        }
    }
    // Optional extensions this program does not implement: drawn without them, said so.
    for ext in crate::assets::gltf_checks::extensions::unimplemented(&value) {
        log::warn!(
            "{}: uses the extension {ext}, which this program does not implement; drawn without it",
            path.display()
        );
    }
    let folder = gltf_io::Folder::of(path).map_err(err)?;
    let buffers = gltf_io::load_buffers(&gltf.document, &folder, bin).map_err(err)?;
    // What the accessors hold (the normalized JSON's buffers are the ones just read).
    let views: Vec<&[u8]> = buffers.iter().map(|b| b.0.as_slice()).collect();
    crate::assets::gltf_checks::data::check(&value, &views, bin.is_some()).map_err(err)?;
    drop(value);
    let external: u64 = gltf
        .document
        .buffers()
        .filter(|b| matches!(b.source(), gltf::buffer::Source::Uri(u) if !u.starts_with("data:")))
        .map(|b| b.length() as u64)
        .sum();
    Ok(Parsed {
        doc: gltf.document,
        buffers,
        folder,
        instancing,
        texture_ext,
        bytes_held: bytes.len() as u64 + external,
    })
}
