//! The GLB container (glTF 2.0 spec, "Binary glTF Layout"): its structure checked before the
//! parser sees it, and its binary chunk.

/// The binary chunk of a GLB (checked by `check_glb` first), if it has one.
pub(super) fn glb_bin_chunk(b: &[u8]) -> Option<&[u8]> {
    let word = |i: usize| b.get(i..i + 4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as usize);
    let json_len = word(12)?;
    let at = 20 + json_len;
    let (len, kind) = (word(at)?, word(at + 4)?);
    (kind == 0x004E_4942).then(|| b.get(at + 8..at + 8 + len)).flatten()
}

/// The GLB container's structure (glTF 2.0 spec, "Binary glTF Layout"), checked before the
/// parser sees it: the parser trusts chunk lengths and can panic on a truncated file.
/// Returns the container's length (trailing bytes beyond it are only worth a warning).
pub(super) fn check_glb(b: &[u8]) -> Result<usize, String> {
    fn word_at(b: &[u8], i: usize) -> Option<u32> {
        b.get(i..i + 4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
    }
    let word = |i: usize| word_at(b, i);
    if b.len() < 12 {
        return Err(format!("{} bytes is shorter than the 12-byte header", b.len()));
    }
    let (version, length) = (word(4).unwrap_or(0), word(8).unwrap_or(0) as usize);
    if version != 2 {
        return Err(format!("container version {version}, expected 2"));
    }
    if length > b.len() || length < 12 {
        return Err(format!("header says {length} bytes, the file has {}", b.len()));
    }
    let b = &b[..length];
    let word = |i: usize| word_at(b, i);
    let mut offset = 12;
    let mut chunk = 0;
    while offset < b.len() {
        let (Some(len), Some(kind)) = (word(offset), word(offset + 4)) else {
            return Err(format!("chunk {chunk} header is cut off at byte {offset}"));
        };
        let len = len as usize;
        if !len.is_multiple_of(4) {
            return Err(format!("chunk {chunk} length {len} is not a multiple of 4"));
        }
        if offset + 8 + len > b.len() {
            return Err(format!("chunk {chunk} ({len} bytes) runs past the end of the file"));
        }
        const JSON: u32 = 0x4E4F_534A;
        const BIN: u32 = 0x004E_4942;
        match (chunk, kind) {
            (0, JSON) if len > 0 => {}
            (0, _) => return Err("the first chunk must be a non-empty JSON chunk".into()),
            (1, BIN) => {}
            (_, JSON) => return Err(format!("chunk {chunk} is a second JSON chunk")),
            (c, BIN) if c > 1 => return Err(format!("chunk {chunk} is a second binary chunk")),
            _ => {} // unknown chunks are ignored, as the spec says
        }
        offset += 8 + len;
        chunk += 1;
    }
    if chunk == 0 {
        return Err("no JSON chunk".into());
    }
    Ok(length)
}
