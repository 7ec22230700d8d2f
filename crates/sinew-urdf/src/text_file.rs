//! Reading a text file (a hand file, a scenario) safely: only regular files, at most
//! [`MAX_FILE_BYTES`], UTF-8 with the byte offset of the first bad byte named.

use std::io::{self, Read};
use std::path::Path;

/// Largest text file read, bytes (64 MiB: a hand file of about a million links).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, message)
}

/// Reads the text file at `path`. Never blocks on a FIFO or a device and never reads more
/// than [`MAX_FILE_BYTES`].
///
/// # Errors
/// The I/O error; or, as [`io::ErrorKind::InvalidInput`] / [`io::ErrorKind::InvalidData`], a
/// path that is not a regular file, a file over the limit, UTF-16 (by its byte-order mark) or
/// bytes that are not UTF-8 (with the offset of the first).
pub fn read_text_file(path: &Path) -> io::Result<String> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a regular file (a directory, FIFO or device); give the path of a text file",
        ));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(invalid(format!(
            "the file has {} bytes; at most {MAX_FILE_BYTES} bytes (64 MiB) are read",
            meta.len()
        )));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(invalid(format!(
            "the file grew past {MAX_FILE_BYTES} bytes (64 MiB) while it was read"
        )));
    }
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(invalid(
            "the file is UTF-16 (it starts with a UTF-16 byte-order mark); save it as UTF-8"
                .to_string(),
        ));
    }
    let bytes = bytes
        .strip_prefix(&[0xEF, 0xBB, 0xBF])
        .map_or(bytes.clone(), <[u8]>::to_vec);
    String::from_utf8(bytes).map_err(|e| {
        invalid(format!(
            "the file is not UTF-8: byte {} (offset from the start) is not valid UTF-8; save it as UTF-8",
            e.utf8_error().valid_up_to()
        ))
    })
}
