//! Reading a user's file with its cost bounded: only regular files (a device such as
//! `/dev/zero`, a FIFO or `/dev/stdin` would never end or block), and at most a stated number
//! of bytes, checked before anything is read.

use std::io::Read;
use std::path::Path;

/// The whole of `path` as bytes, refusing anything that is not a regular file or that holds
/// more than `max_bytes`. The error says what was wrong (the caller names the file).
pub fn read_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>, String> {
    // metadata follows symlinks: what is checked is what would be opened.
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        return Err("not a regular file (a directory, device or pipe is never read)".into());
    }
    if meta.len() > max_bytes {
        return Err(format!("{} bytes: larger than the {max_bytes} a file of this kind may hold", meta.len()));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    // take(): the file may have grown since metadata was read.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(max_bytes + 1).read_to_end(&mut bytes).map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > max_bytes {
        return Err(format!("larger than the {max_bytes} bytes a file of this kind may hold"));
    }
    Ok(bytes)
}

/// As `read_bytes`, for UTF-8 text.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, String> {
    String::from_utf8(read_bytes(path, max_bytes)?)
        .map_err(|e| format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_directories_and_large_files_are_refused() {
        assert!(read_bytes(Path::new("/dev/zero"), 1 << 20).unwrap_err().contains("regular file"));
        assert!(read_bytes(Path::new("/tmp"), 1 << 20).unwrap_err().contains("regular file"));
        let dir = std::env::temp_dir().join(format!("yamidama-bounded-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("big.txt");
        std::fs::write(&f, vec![b'a'; 1000]).unwrap();
        assert!(read_bytes(&f, 999).unwrap_err().contains("1000 bytes"));
        assert_eq!(read_text(&f, 1000).unwrap().len(), 1000);
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert!(read_text(&f, 1000).unwrap_err().contains("UTF-8"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
