//! What a glTF file makes the loader read and decode, bounded by what the file really holds
//! (issue 14): buffer and image URIs confined to the asset's own folder, buffers read up to
//! their byteLength and no further, each distinct image decoded once, its size read from its
//! header before any pixel is decoded, and budgets on everything a number in the file can
//! ask for.
//!
//! The budgets (all documented here, the one place they are set):
//! - the file itself (JSON or GLB): [`MAX_FILE_BYTES`], its JSON [`MAX_JSON_BYTES`] and
//!   [`MAX_JSON_VALUES`];
//! - buffers holding real bytes (files, data URIs, the GLB binary chunk): [`MAX_BUFFER_BYTES`]
//!   in all;
//! - zeros the file asks for without holding them (accessors without a bufferView, buffers
//!   without a uri outside a GLB): [`MAX_ZERO_BYTES`] in all;
//! - decoded images (RGBA8, every distinct source once): [`MAX_IMAGE_BYTES`] in all, at most
//!   [`MAX_IMAGE_DIMENSION`] pixels a side (the GPU's own limit is checked at upload too);
//! - the scene built from them (vertices, indices, morph targets, skins): see [`scene_budget`];
//!   draws after the hierarchy and instancing expand: [`MAX_DRAWS`], and the vertices they
//!   draw together: [`MAX_DRAWN_VERTICES`], and their indices (triangles) together:
//!   [`MAX_DRAWN_INDICES`]; joints over all skins: [`MAX_JOINTS`]. A scene file placing
//!   models holds all its placements together to the same draw, vertex, index and joint
//!   budgets (`scene_file.rs`).

use std::collections::HashMap;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

const MIB: u64 = 1 << 20;

/// The glTF or GLB file itself (a GLB holds its binary chunk in it).
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Its JSON: parsed twice (checks, then the `gltf` crate), each parse some tens of bytes per
/// byte of JSON.
pub const MAX_JSON_BYTES: u64 = 64 * MIB;
/// Values in its JSON (objects, arrays and the elements in them, counted before parsing):
/// a parsed value takes some hundreds of bytes, whatever few bytes its text took.
pub const MAX_JSON_VALUES: usize = 1 << 20;
/// All buffers' bytes together, as read from their sources.
pub const MAX_BUFFER_BYTES: u64 = 1 << 30;
/// Zeros that stand for data the file does not hold (the spec allows them); a few hundred
/// bytes of JSON must not make the loader allocate gigabytes.
pub const MAX_ZERO_BYTES: u64 = 64 * MIB;
/// All decoded images together, as RGBA8 (4 bytes a pixel), including a second copy for an
/// image used both as colour (sRGB) and as data.
pub const MAX_IMAGE_BYTES: u64 = 512 * MIB;
/// Width or height of one image. Every Vulkan device takes 4096; most desktop ones 16384 or
/// more. The device's own `maxImageDimension2D` is checked where textures are uploaded.
pub const MAX_IMAGE_DIMENSION: u32 = 16384;
/// One encoded image file (PNG or JPEG) read from disk.
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 * MIB;
/// Draws after node instancing (EXT_mesh_gpu_instancing) and the hierarchy expand. Each
/// costs some 4 to 8 KiB of host memory and ~50 us of load and upload in a debug build, and
/// CPU every frame (culling, sorting, recording): 16384 keep a scene near 100 MiB and a
/// second. The game's fortress has 188, the largest Khronos sample 123.
pub const MAX_DRAWS: usize = 1 << 14;
/// Joints over all skins: each costs matrices at load and in every frame's joint palette.
pub const MAX_JOINTS: usize = 1 << 16;
/// Vertices over all draws (a mesh drawn N times counts N times): what every frame would
/// shade, and what per-draw work at load and upload (bounds) walks through.
pub const MAX_DRAWN_VERTICES: u64 = 1 << 27;
/// Indices over all draws (a mesh drawn N times counts N times), three per triangle: the
/// triangles every frame rasterizes. Vertices alone do not bound them: three vertices can
/// carry any number of triangles. 2^24 is 5.6 million triangles a frame, what a desktop GPU
/// draws at interactive rates; the largest Khronos sample here (MetalRoughSpheresNoTextures)
/// draws 3.1 million indices, the game's fortress 52 thousand. (Lavapipe, rendering on the
/// CPU, bins each triangle covering the view for some 0.5 KiB: a file at the budget costs it
/// gigabytes; the budget is set for the GPUs the game targets.)
pub const MAX_DRAWN_INDICES: u64 = 1 << 24;

/// Bytes of meshes (vertices, indices, morph targets, skin data) a file may make the loader
/// build: proportional to the bytes it really holds (32 per byte: flat shading of 16-bit
/// indices takes about 42, most meshes far less), at least 64 MiB, at most 1 GiB.
pub fn scene_budget(bytes_held: u64) -> u64 {
    (64 * MIB).saturating_add(bytes_held.saturating_mul(32)).min(1 << 30)
}

/// How many values a JSON text holds, roughly (each object, array, and each separator
/// between elements or members; strings' contents are skipped): what parsing it will cost,
/// counted in one pass over the bytes before any is parsed.
pub fn json_values(text: &[u8]) -> usize {
    let (mut n, mut in_string, mut escaped) = (0usize, false, false);
    for &b in text {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
        } else {
            match b {
                b'"' => in_string = true,
                b'{' | b'[' | b',' | b':' => n += 1,
                _ => {}
            }
        }
    }
    n
}

/// Sizes in words for messages.
pub fn human(bytes: u64) -> String {
    if bytes >= MIB {
        format!("{} MiB", bytes / MIB)
    } else {
        format!("{bytes} bytes")
    }
}

/// Decodes %XX escapes (RFC 3986); other characters are kept as they are (many files carry
/// unescaped spaces).
pub fn percent_decode(uri: &str) -> Result<String, String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            let v = hex.and_then(|h| u8::from_str_radix(h, 16).ok());
            let Some(v) = v else { return Err(format!("URI '{uri}' has a malformed %-escape")) };
            out.push(v);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("URI '{uri}' does not decode to UTF-8"))
}

/// The folder a glTF file may read from: its own, canonical (symlinks resolved).
pub struct Folder {
    root: PathBuf,
}

impl Folder {
    pub fn of(file: &Path) -> Result<Folder, String> {
        let parent = file.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let root = parent.canonicalize().map_err(|e| format!("cannot resolve its folder: {e}"))?;
        Ok(Folder { root })
    }

    /// The file a relative URI names, resolved and checked: inside the folder after every
    /// symlink and `..` is resolved, and a regular file (no devices, FIFOs or folders: their
    /// metadata is read without opening them, since opening a FIFO or a terminal blocks).
    pub fn resolve(&self, uri: &str) -> Result<PathBuf, String> {
        let rel = percent_decode(uri)?;
        if rel.is_empty() || rel.contains('\0') {
            return Err(format!("URI '{uri}' is not a file name"));
        }
        let p = Path::new(&rel);
        if p.has_root() || p.is_absolute() || rel.starts_with('\\') {
            return Err(format!("URI '{uri}' is an absolute path; only files in the asset's folder are read"));
        }
        if rel.contains(':') {
            return Err(format!("URI '{uri}' is not a relative path"));
        }
        let real = self.root.join(p).canonicalize().map_err(|e| format!("cannot open '{uri}': {e}"))?;
        if !real.starts_with(&self.root) {
            return Err(format!("URI '{uri}' leads out of the asset's folder (to {})", real.display()));
        }
        let meta = std::fs::metadata(&real).map_err(|e| format!("cannot open '{uri}': {e}"))?;
        if !meta.is_file() {
            return Err(format!("URI '{uri}' is not a regular file"));
        }
        Ok(real)
    }

    /// Opens what `resolve` allows; returns the file and its length.
    pub fn open(&self, uri: &str) -> Result<(PathBuf, File, u64), String> {
        let real = self.resolve(uri)?;
        let f = File::open(&real).map_err(|e| format!("cannot open '{uri}': {e}"))?;
        // The same check on the open file: it may have been swapped since.
        let meta = f.metadata().map_err(|e| format!("cannot read '{uri}': {e}"))?;
        if !meta.is_file() {
            return Err(format!("URI '{uri}' is not a regular file"));
        }
        Ok((real, f, meta.len()))
    }
}

/// The first `n` bytes of `f` (which holds at least that many), never more.
fn read_prefix(f: File, n: u64, what: &str) -> Result<Vec<u8>, String> {
    let mut v = Vec::with_capacity(n as usize);
    f.take(n).read_to_end(&mut v).map_err(|e| format!("cannot read {what}: {e}"))?;
    if (v.len() as u64) < n {
        return Err(format!("{what} ended after {} of {n} bytes", v.len()));
    }
    Ok(v)
}

/// The glTF or GLB file itself: a regular file within the budget.
pub fn read_main(path: &Path) -> Result<Vec<u8>, String> {
    crate::bounded_read::read_bytes(path, MAX_FILE_BYTES)
}

/// Every buffer's bytes, from its data URI, its file in the asset's folder, the GLB binary
/// chunk (`bin`, for buffer 0 without a uri when `bin` is given) or zeros (a buffer without
/// a uri otherwise: the checks have budgeted them). Each holds exactly its byteLength,
/// padded to 4 bytes like the `gltf` crate's own loader. Errors name the buffer.
pub fn load_buffers(
    doc: &gltf::Document,
    folder: &Folder,
    bin: Option<&[u8]>,
) -> Result<Vec<gltf::buffer::Data>, String> {
    let mut total = 0u64;
    for b in doc.buffers() {
        total = total.saturating_add(b.length() as u64);
        if total > MAX_BUFFER_BYTES.saturating_add(MAX_ZERO_BYTES) {
            return Err(format!(
                "buffers[{}].byteLength {}: the buffers would take more than the {} budget",
                b.index(),
                b.length(),
                human(MAX_BUFFER_BYTES)
            ));
        }
    }
    let mut out = Vec::new();
    for b in doc.buffers() {
        let i = b.index();
        let len = b.length();
        let mut data = match b.source() {
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let Some((_, Ok(mut d))) = super::gltf_prepass::parse_data_uri(uri) else {
                    return Err(format!("buffers[{i}].uri: malformed data URI"));
                };
                if d.len() < len {
                    return Err(format!("buffers[{i}].uri: data URI holds {} bytes, byteLength says {len}", d.len()));
                }
                d.truncate(len);
                d
            }
            gltf::buffer::Source::Uri(uri) => {
                let (_, f, size) = folder.open(uri).map_err(|m| format!("buffers[{i}].uri: {m}"))?;
                if size < len as u64 {
                    return Err(format!("buffers[{i}].uri: '{uri}' holds {size} bytes, byteLength says {len}"));
                }
                read_prefix(f, len as u64, &format!("'{uri}'")).map_err(|m| format!("buffers[{i}].uri: {m}"))?
            }
            gltf::buffer::Source::Bin => match bin.filter(|_| i == 0) {
                Some(chunk) if chunk.len() < len => {
                    return Err(format!(
                        "buffers[0].byteLength {len} is more than the GLB binary chunk's {} bytes",
                        chunk.len()
                    ))
                }
                Some(chunk) => chunk[..len].to_vec(),
                None => vec![0; len],
            },
        };
        while !data.len().is_multiple_of(4) {
            data.push(0);
        }
        out.push(gltf::buffer::Data(data));
    }
    Ok(out)
}

/// An image decoded to RGBA8.
pub struct Decoded {
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
}

/// The images of a file: for every glTF image the index of its source, and every distinct
/// source (same file, same data URI, same bufferView) decoded once; None for a source in a
/// format other than PNG, JPEG or WebP (valid glTF: drawn untextured).
pub struct Images {
    pub source_of: Vec<usize>,
    pub sources: Vec<Option<Decoded>>,
    /// (glTF image, why) for sources left undecoded for another reason than their format: a
    /// WebP the decoder cannot read. The validator does not look inside WebP data, so such a
    /// file stays valid; its textures fall back to their core source or draw untextured.
    pub unreadable: Vec<(usize, String)>,
    /// Decoded bytes so far, against [`MAX_IMAGE_BYTES`].
    pub bytes: u64,
}

#[derive(PartialEq, Eq, Hash)]
enum Key<'a> {
    File(PathBuf),
    Data(&'a str),
    View(usize),
}

/// Decodes every image of `doc` once per distinct source, refusing before decoding what is
/// too large (dimensions from the header) or over the budget. Errors name the image.
pub fn decode_images(doc: &gltf::Document, folder: &Folder, buffers: &[gltf::buffer::Data]) -> Result<Images, String> {
    let mut out = Images { source_of: Vec::new(), sources: Vec::new(), unreadable: Vec::new(), bytes: 0 };
    let mut seen: HashMap<Key<'_>, usize> = HashMap::new();
    for image in doc.images() {
        let i = image.index();
        let field = |m: String| format!("images[{i}]{m}");
        // (The loader has checked that every image has a uri or a bufferView.)
        let (key, mime, ext) = match image.source() {
            gltf::image::Source::View { view, mime_type } => (Key::View(view.index()), Some(mime_type), None),
            gltf::image::Source::Uri { uri, mime_type } if uri.starts_with("data:") => {
                (Key::Data(uri), mime_type, None)
            }
            gltf::image::Source::Uri { uri, mime_type } => {
                let real = folder.resolve(uri).map_err(|m| field(format!(".uri: {m}")))?;
                let ext = uri.rsplit('.').next().map(str::to_ascii_lowercase);
                (Key::File(real), mime_type, ext)
            }
        };
        if let Some(s) = seen.get(&key) {
            out.source_of.push(*s);
            continue;
        }
        let bytes: std::borrow::Cow<'_, [u8]> = match (&key, image.source()) {
            (Key::View(_), gltf::image::Source::View { view, .. }) => {
                let data = buffers.get(view.buffer().index()).ok_or_else(|| field(": its buffer is missing".into()))?;
                let b = data.0.get(view.offset()..view.offset() + view.length());
                b.ok_or_else(|| field(": its bufferView runs past its buffer".into()))?.into()
            }
            (Key::Data(uri), _) => match super::gltf_prepass::parse_data_uri(uri) {
                Some((_, Ok(d))) => d.into(),
                _ => return Err(field(".uri: malformed data URI".into())),
            },
            (Key::File(real), _) => {
                let uri = image.source_uri().unwrap_or_default();
                let f = File::open(real).map_err(|e| field(format!(".uri: cannot open '{uri}': {e}")))?;
                let size = f.metadata().map(|m| m.len()).unwrap_or(0);
                if size > MAX_IMAGE_FILE_BYTES {
                    return Err(field(format!(
                        ".uri: '{uri}' is {}, above the {} budget for one image file",
                        human(size),
                        human(MAX_IMAGE_FILE_BYTES)
                    )));
                }
                read_prefix(f, size, &format!("'{uri}'")).map_err(|m| field(format!(".uri: {m}")))?.into()
            }
            _ => return Err(field(": source changed while loading".into())),
        };
        let left = MAX_IMAGE_BYTES - out.bytes;
        let decoded = match decode(&bytes, mime, ext.as_deref(), left) {
            Ok(d) => d,
            Err(DecodeError { message, corrupt: true }) if is_webp(&bytes) => {
                out.unreadable.push((i, message));
                None
            }
            Err(e) => return Err(field(format!(": {e}"))),
        };
        if let Some(d) = &decoded {
            out.bytes += d.rgba8.len() as u64;
        }
        seen.insert(key, out.sources.len());
        out.source_of.push(out.sources.len());
        out.sources.push(decoded);
    }
    Ok(out)
}

trait SourceUri {
    fn source_uri(&self) -> Option<&str>;
}

impl SourceUri for gltf::Image<'_> {
    fn source_uri(&self) -> Option<&str> {
        match self.source() {
            gltf::image::Source::Uri { uri, .. } => Some(uri),
            gltf::image::Source::View { .. } => None,
        }
    }
}

/// Why an image was not decoded.
#[derive(Debug)]
pub struct DecodeError {
    pub message: String,
    /// The decoder failed on the data (rather than a budget or the declared type refusing it).
    pub corrupt: bool,
}

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<String> for DecodeError {
    fn from(message: String) -> Self {
        DecodeError { message, corrupt: false }
    }
}

fn is_webp(bytes: &[u8]) -> bool {
    bytes.starts_with(b"RIFF") && bytes.get(8..12) == Some(b"WEBP")
}

/// One encoded image: its size from the header checked first (against the dimension limit
/// and the `left` bytes of the budget), then decoded under limits that hold the decoder to
/// that size. Ok(None) for data that is neither PNG, JPEG nor WebP (EXT_texture_webp).
pub fn decode(bytes: &[u8], mime: Option<&str>, ext: Option<&str>, left: u64) -> Result<Option<Decoded>, DecodeError> {
    use image::ImageFormat;
    let corrupt = |e: image::ImageError| DecodeError { message: format!("cannot be decoded: {e}"), corrupt: true };
    let actual = if bytes.starts_with(b"\x89PNG") {
        ImageFormat::Png
    } else if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
        ImageFormat::Jpeg
    } else if is_webp(bytes) {
        ImageFormat::WebP
    } else {
        return Ok(None);
    };
    let name = |f: ImageFormat| match f {
        ImageFormat::Png => "PNG",
        ImageFormat::Jpeg => "JPEG",
        _ => "WebP",
    };
    // What the file says it is (mimeType, else the file's extension) must be what it holds.
    let claimed = match (mime, ext) {
        (Some("image/png"), _) | (None, Some("png")) => Some(ImageFormat::Png),
        (Some("image/jpeg"), _) | (None, Some("jpg" | "jpeg")) => Some(ImageFormat::Jpeg),
        (Some("image/webp"), _) | (None, Some("webp")) => Some(ImageFormat::WebP),
        _ => None,
    };
    if let Some(c) = claimed.filter(|c| *c != actual) {
        return Err(format!("holds {} data but is declared as {}", name(actual), name(c)).into());
    }
    // A declared type of another name is not what the data is either.
    if let Some(m) = mime.filter(|_| claimed.is_none()) {
        return Err(format!("holds {} data but is declared as {m}", name(actual)).into());
    }
    let reader = || image::ImageReader::with_format(std::io::Cursor::new(bytes), actual);
    let (w, h) = reader().into_dimensions().map_err(corrupt)?;
    if w == 0 || h == 0 {
        return Err(DecodeError { message: format!("cannot be decoded: {w}x{h} pixels"), corrupt: true });
    }
    if w > MAX_IMAGE_DIMENSION || h > MAX_IMAGE_DIMENSION {
        return Err(
            format!("{w}x{h} pixels is above the largest image loaded, {MAX_IMAGE_DIMENSION} pixels a side").into()
        );
    }
    let rgba_bytes = w as u64 * h as u64 * 4;
    if rgba_bytes > left {
        return Err(format!(
            "{w}x{h} pixels ({} decoded) would take the file's decoded images above the {} budget",
            human(rgba_bytes),
            human(MAX_IMAGE_BYTES)
        )
        .into());
    }
    let mut r = reader();
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(w);
    limits.max_image_height = Some(h);
    // The decoder's own output (up to 8 bytes a pixel for 16-bit RGBA) and its working rows.
    limits.max_alloc = Some(rgba_bytes * 2 + 16 * MIB);
    r.limits(limits);
    let img = r.decode().map_err(corrupt)?;
    if (img.width(), img.height()) != (w, h) {
        let message = format!("decodes to {}x{}, its header says {w}x{h}", img.width(), img.height());
        return Err(DecodeError { message, corrupt: true });
    }
    Ok(Some(Decoded { width: w, height: h, rgba8: to_rgba8(img) }))
}

/// RGBA8 from any decoded image: grey spread to RGB, missing alpha opaque, 16-bit channels
/// keep their high byte.
fn to_rgba8(img: image::DynamicImage) -> Vec<u8> {
    use image::DynamicImage as D;
    fn expand<T: Copy>(px: &[T], channels: usize, to8: impl Fn(T) -> u8) -> Vec<u8> {
        let mut out = Vec::with_capacity(px.len() / channels * 4);
        for p in px.chunks_exact(channels) {
            let c = |k: usize| to8(p[k]);
            let rgba = match channels {
                1 => [c(0), c(0), c(0), 255],
                2 => [c(0), c(0), c(0), c(1)],
                3 => [c(0), c(1), c(2), 255],
                _ => [c(0), c(1), c(2), c(3)],
            };
            out.extend_from_slice(&rgba);
        }
        out
    }
    let hi = |v: u16| (v >> 8) as u8;
    match img {
        D::ImageRgba8(i) => i.into_raw(),
        D::ImageLuma8(i) => expand(i.as_raw(), 1, |v| v),
        D::ImageLumaA8(i) => expand(i.as_raw(), 2, |v| v),
        D::ImageRgb8(i) => expand(i.as_raw(), 3, |v| v),
        D::ImageLuma16(i) => expand(i.as_raw(), 1, hi),
        D::ImageLumaA16(i) => expand(i.as_raw(), 2, hi),
        D::ImageRgb16(i) => expand(i.as_raw(), 3, hi),
        D::ImageRgba16(i) => expand(i.as_raw(), 4, hi),
        other => other.into_rgba8().into_raw(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_values_are_counted_outside_strings() {
        assert_eq!(json_values(br#"{"a": [1, 2, {"b": "x,{[:\"]"}]}"#), 7);
    }

    #[test]
    fn percent_escapes_decode_and_bad_ones_are_refused() {
        assert_eq!(percent_decode("a%20b.png").unwrap(), "a b.png");
        assert_eq!(percent_decode("%2Fetc%2Fpasswd").unwrap(), "/etc/passwd");
        assert!(percent_decode("a%2").is_err());
        assert!(percent_decode("a%zz").is_err());
    }

    #[test]
    fn images_over_the_budget_are_refused_from_their_header() {
        let mut png = std::io::Cursor::new(Vec::new());
        image::RgbaImage::new(64, 32).write_to(&mut png, image::ImageFormat::Png).unwrap();
        let png = png.into_inner();
        let e = decode(&png, Some("image/png"), None, 64 * 32 * 4 - 1).err().unwrap().to_string();
        assert!(e.contains("64x32") && e.contains("budget"), "{e}");
        let d = decode(&png, None, Some("png"), 64 * 32 * 4).unwrap().unwrap();
        assert_eq!((d.width, d.height, d.rgba8.len()), (64, 32, 64 * 32 * 4));
        let e = decode(&png, Some("image/jpeg"), None, u64::MAX).err().unwrap().to_string();
        assert!(e.contains("declared as JPEG"), "{e}");
        assert!(decode(b"GIF89a", None, None, u64::MAX).unwrap().is_none(), "other formats draw untextured");
    }

    /// EXT_texture_webp: lossless WebP decodes to its pixels, its declared type must match,
    /// and its size is checked from the header before anything is decoded.
    #[test]
    fn webp_images_decode_under_the_same_checks() {
        let pixels: Vec<u8> = (0..4 * 3 * 4).map(|i| (i * 5) as u8).collect();
        let mut webp = Vec::new();
        image::codecs::webp::WebPEncoder::new_lossless(&mut webp)
            .encode(&pixels, 4, 3, image::ExtendedColorType::Rgba8)
            .unwrap();
        let d = decode(&webp, Some("image/webp"), None, u64::MAX).unwrap().unwrap();
        assert_eq!((d.width, d.height, &d.rgba8), (4, 3, &pixels));
        assert!(decode(&webp, None, Some("webp"), u64::MAX).unwrap().is_some());
        let e = decode(&webp, Some("image/png"), None, u64::MAX).err().unwrap();
        assert!(e.message.contains("holds WebP data but is declared as PNG") && !e.corrupt, "{e}");
        let e = decode(&webp[..webp.len() / 2], None, None, u64::MAX).err().unwrap();
        assert!(e.message.starts_with("cannot be decoded") && e.corrupt, "{e}");
        // A lossless header claiming 16384x16384 (1 GiB decoded), with nothing behind it.
        let size_bits: u32 = (16384 - 1) | (16384 - 1) << 14;
        let mut chunk = vec![0x2f];
        chunk.extend_from_slice(&size_bits.to_le_bytes());
        chunk.extend_from_slice(&[0; 11]);
        let mut huge = b"RIFF".to_vec();
        huge.extend_from_slice(&(4 + 8 + chunk.len() as u32).to_le_bytes());
        huge.extend_from_slice(b"WEBPVP8L");
        huge.extend_from_slice(&(chunk.len() as u32).to_le_bytes());
        huge.extend_from_slice(&chunk);
        let e = decode(&huge, None, Some("webp"), MAX_IMAGE_BYTES).err().unwrap();
        assert!(e.message.contains("16384x16384") && e.message.contains("budget") && !e.corrupt, "{e}");
    }

    #[test]
    fn grey_and_16_bit_images_become_rgba8() {
        let grey = image::DynamicImage::ImageLumaA8(image::ImageBuffer::from_raw(1, 1, vec![7u8, 9]).unwrap());
        assert_eq!(to_rgba8(grey), vec![7, 7, 7, 9]);
        let rgb16 = image::DynamicImage::ImageRgb16(
            image::ImageBuffer::from_raw(1, 1, vec![0x1234u16, 0xff00, 0x00ff]).unwrap(),
        );
        assert_eq!(to_rgba8(rgb16), vec![0x12, 0xff, 0x00, 255]);
    }
}
