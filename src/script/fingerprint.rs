//! Which scripts made a replay: a hash per kind of the files its enemies ran (every layer's
//! state files of that kind and its `kind.toml`), written into recorded replays and compared
//! when they are played (`game::input::RecordedScripts`).
//!
//! FNV-1a, 64 bits (`game::hash`): stable across builds and machines, no dependency, and a
//! replay header is a label, not a defence (anyone can write any hash into a text file).

use std::collections::BTreeMap;

use crate::game::hash::{fnv1a, FNV_OFFSET};

/// A content hash for a file that could not be read (FNV-1a of no bytes is the offset, so 0
/// stands for none of the real ones).
pub const UNREADABLE: u64 = 0;

/// One kind's hash: its files (path relative to the script root, `/`-separated, and content
/// hash) in name order, each name ended by a 0 byte, each hash as 8 little-endian bytes.
pub fn kind_hash(files: &BTreeMap<String, u64>) -> u64 {
    files.iter().fold(FNV_OFFSET, |h, (name, content)| {
        let h = fnv1a(h, name.as_bytes());
        let h = fnv1a(h, &[0]);
        fnv1a(h, &content.to_le_bytes())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::hash::content_hash;

    #[test]
    fn a_kind_hash_changes_with_any_name_or_content() {
        let mut files = BTreeMap::new();
        files.insert("ai/soldier/idle.lua".to_string(), content_hash(b"return {}"));
        let a = kind_hash(&files);
        files.insert("ai/soldier/idle.lua".to_string(), content_hash(b"return { }"));
        let b = kind_hash(&files);
        let mut renamed = BTreeMap::new();
        renamed.insert("mods/x/ai/soldier/idle.lua".to_string(), content_hash(b"return {}"));
        assert!(a != b && a != kind_hash(&renamed) && b != kind_hash(&renamed));
    }
}
