//! Opening input files for reading: regular files only, and at most a given size. A path
//! that names a device or a pipe (`/dev/zero`, `/dev/stdin`, a FIFO) would be read forever
//! by a loader, so every loader of the workspace that reads a named file opens it here.

use std::io::Read;
use std::path::Path;

/// Opens `path` for reading if it is a regular file.
pub fn open_regular(path: &Path) -> std::io::Result<std::fs::File> {
    let file = std::fs::File::open(path)?;
    if !file.metadata()?.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a device or a pipe is never read to its end)",
        ));
    }
    Ok(file)
}

/// Reads a regular file of at most `max_bytes`; a larger one is an `InvalidData` error
/// that says the bound (nothing beyond it is read).
pub fn read_regular(path: &Path, max_bytes: u64) -> std::io::Result<Vec<u8>> {
    read_bounded(open_regular(path)?, max_bytes)
}

/// Reads an open file of at most `max_bytes` (see [`read_regular`]).
pub fn read_bounded(file: std::fs::File, max_bytes: u64) -> std::io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {max_bytes} bytes, the most this file type may hold"),
        ));
    }
    Ok(bytes)
}

/// [`read_regular`] as UTF-8 text.
pub fn read_regular_text(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    utf8(read_regular(path, max_bytes)?)
}

/// Bytes as UTF-8 text, or an `InvalidData` error naming the first bad byte.
pub fn utf8(bytes: Vec<u8>) -> std::io::Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_are_refused_and_sizes_bounded() {
        let e = read_regular(Path::new("/dev/zero"), 10).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        let p = std::env::temp_dir().join(format!("socnav-files-{}", std::process::id()));
        std::fs::write(&p, b"0123456789abc").unwrap();
        assert!(
            read_regular(&p, 10)
                .unwrap_err()
                .to_string()
                .contains("larger than 10")
        );
        assert_eq!(read_regular(&p, 13).unwrap().len(), 13);
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(
            read_regular_text(&p, 10)
                .unwrap_err()
                .to_string()
                .contains("not UTF-8")
        );
        std::fs::remove_file(&p).unwrap();
    }
}
