//! The one bounded line reader of the record files (`train.csv`, `predictor.csv`,
//! `episodes.jsonl`): a line is refused as soon as it grows past its cap or shows a NUL
//! byte, so an endless line or a stream of zeros costs one buffer chunk, not the file.

use std::io::BufRead;

/// Why a line could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LineError {
    /// The reader failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The line is too long, holds a NUL byte or is not UTF-8 (the message says which,
    /// with the column).
    #[error("{0}")]
    Bad(String),
}

/// Reads the next line (without its line end) into `buf`, refusing lines longer than
/// `cap` bytes, with NUL bytes or not UTF-8; `None` at the end of the input.
pub fn next_line<'b>(
    r: &mut impl BufRead,
    buf: &'b mut Vec<u8>,
    cap: usize,
) -> Result<Option<&'b str>, LineError> {
    Ok(next_line_with_len(r, buf, cap)?.map(|(line, _)| line))
}

/// [`next_line`], also returning the bytes the line took in the input, its line end
/// included (so a caller can find the byte offset of a row).
pub fn next_line_with_len<'b>(
    r: &mut impl BufRead,
    buf: &'b mut Vec<u8>,
    cap: usize,
) -> Result<Option<(&'b str, usize)>, LineError> {
    buf.clear();
    let mut ended = false;
    loop {
        let avail = match r.fill_buf() {
            Ok(a) => a,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(LineError::Io(e)),
        };
        if avail.is_empty() {
            break;
        }
        let (take, found) = match avail.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (avail.len(), false),
        };
        let chunk = &avail[..take];
        if let Some(i) = chunk.iter().position(|&b| b == 0) {
            return Err(LineError::Bad(format!(
                "NUL byte at column {} (a file cut short while being written, or not a text file)",
                buf.len() + i + 1
            )));
        }
        buf.extend_from_slice(chunk);
        r.consume(take);
        ended = true;
        if buf.len() > cap + usize::from(found) {
            let size = if cap >= 1 << 20 {
                format!("{} MiB", cap >> 20)
            } else {
                format!("{} KiB", cap >> 10)
            };
            return Err(LineError::Bad(format!(
                "the line is longer than {size}, the most this reader accepts (not a file this program wrote?)"
            )));
        }
        if found {
            break;
        }
    }
    if !ended {
        return Ok(None);
    }
    let raw_len = buf.len();
    if buf.last() == Some(&b'\n') {
        buf.pop();
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
    }
    match std::str::from_utf8(buf) {
        Ok(s) => Ok(Some((s, raw_len))),
        Err(e) => Err(LineError::Bad(format!(
            "not UTF-8 text (invalid byte at column {})",
            e.valid_up_to() + 1
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(input: &[u8], cap: usize) -> Vec<Result<String, String>> {
        let mut r = std::io::BufReader::with_capacity(8, input);
        let mut buf = Vec::new();
        let mut out = Vec::new();
        loop {
            match next_line(&mut r, &mut buf, cap) {
                Ok(None) => return out,
                Ok(Some(l)) => out.push(Ok(l.to_string())),
                Err(e) => {
                    out.push(Err(e.to_string()));
                    return out;
                }
            }
        }
    }

    #[test]
    fn lines_split_on_lf_and_crlf_and_the_last_line_needs_no_end() {
        let got = lines(b"a,b\r\nc\n\nlast", 64);
        let want: Vec<Result<String, String>> =
            ["a,b", "c", "", "last"].map(|s| Ok(s.to_string())).into();
        assert_eq!(got, want);
    }

    #[test]
    fn the_raw_length_counts_the_line_end() {
        let mut r = std::io::BufReader::new(&b"ab\r\ncd\nef"[..]);
        let mut buf = Vec::new();
        let mut lens = Vec::new();
        while let Some((_, n)) = next_line_with_len(&mut r, &mut buf, 64).unwrap() {
            lens.push(n);
        }
        assert_eq!(lens, [4, 3, 2]);
    }

    #[test]
    fn an_over_long_line_a_nul_byte_or_bad_utf8_is_refused_with_the_reason() {
        let long = lines(&[b'x'; 100], 16);
        assert!(
            matches!(&long[0], Err(e) if e.contains("longer than")),
            "{long:?}"
        );
        let nul = lines(b"ab\0c\n", 64);
        assert!(
            matches!(&nul[0], Err(e) if e.contains("NUL byte at column 3")),
            "{nul:?}"
        );
        let bad = lines(b"ok\n\xff\xfe\n", 64);
        assert!(
            matches!(&bad[1], Err(e) if e.contains("not UTF-8")),
            "{bad:?}"
        );
    }
}
