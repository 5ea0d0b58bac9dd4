//! URIs of buffers and images: data URIs well formed and of an allowed type, holding what
//! they declare; other URIs relative paths.

use serde_json::Value;

/// Data URIs of buffers and images: well formed, of an allowed media type, long enough, and
/// (for images) holding the format they declare; other URIs need a path.
pub(super) fn check_uris(obj: &serde_json::Map<String, Value>) -> Result<(), String> {
    use crate::assets::gltf_prepass::parse_data_uri;
    let list = |k: &str| obj.get(k).and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    for (i, b) in list("buffers").iter().enumerate() {
        let Some(uri) = b.get("uri").and_then(Value::as_str) else { continue };
        if let Some((mime, data)) = parse_data_uri(uri) {
            if mime != "application/octet-stream" && mime != "application/gltf-buffer" {
                return Err(format!("buffers[{i}]: data URI media type '{mime}' is not application/octet-stream or application/gltf-buffer"));
            }
            let data = data.map_err(|_| format!("buffers[{i}]: data URI is not valid base64"))?;
            let declared = b.get("byteLength").and_then(Value::as_u64).unwrap_or(0);
            if (data.len() as u64) < declared {
                return Err(format!("buffers[{i}]: data URI holds {} bytes, byteLength says {declared}", data.len()));
            }
        } else {
            check_relative_uri(uri).map_err(|m| format!("buffers[{i}]: {m}"))?;
        }
    }
    // WebP is allowed where EXT_texture_webp is declared (`extensions.rs` checks that).
    let webp = list("extensionsUsed").iter().any(|e| e == "EXT_texture_webp");
    let allowed = |m: &str| m == "image/png" || m == "image/jpeg" || (webp && m == "image/webp");
    for (i, img) in list("images").iter().enumerate() {
        // Another declared type is valid (the validator warns); a texture may not use it
        // (`extensions.rs`), and it is drawn untextured.
        let declared = img.get("mimeType").and_then(Value::as_str);
        let Some(uri) = img.get("uri").and_then(Value::as_str) else { continue };
        if let Some((mime, data)) = parse_data_uri(uri) {
            if !allowed(mime) {
                return Err(format!("images[{i}]: data URI media type '{mime}' is not image/png or image/jpeg"));
            }
            let data = data.map_err(|_| format!("images[{i}]: data URI is not valid base64"))?;
            let actual = if data.starts_with(b"\x89PNG") {
                Some("image/png")
            } else if data.starts_with(&[0xff, 0xd8, 0xff]) {
                Some("image/jpeg")
            } else {
                None
            };
            if let Some(actual) = actual {
                if actual != mime || declared.is_some_and(|d| d != actual) {
                    return Err(format!(
                        "images[{i}] holds {actual} data but is declared as {}",
                        declared.unwrap_or(mime)
                    ));
                }
            }
        } else {
            check_relative_uri(uri).map_err(|m| format!("images[{i}]: {m}"))?;
        }
    }
    Ok(())
}

/// A URI that is not a data URI must be a relative path (RFC 3986 reference without a scheme).
fn check_relative_uri(uri: &str) -> Result<(), String> {
    if uri.is_empty() {
        return Err("empty URI".into());
    }
    if let Some((scheme, _)) = uri.split_once(':') {
        // A colon before any slash starts a scheme; an empty or odd one is malformed.
        if !scheme.contains('/') {
            if scheme.is_empty() || !scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)) {
                return Err(format!("invalid URI '{uri}'"));
            }
            return Err(format!("URI '{uri}' is not a relative path (scheme '{scheme}' is not supported)"));
        }
    }
    Ok(())
}
