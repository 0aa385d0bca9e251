//! Bytes to text: byte-order marks, UTF-16, a Windows-1252 fallback, line ends, binary detection.

use super::ImportError;

/// The decoded text with `\n` line ends only, and what was done to get it.
#[derive(Debug)]
pub(crate) struct Decoded {
    pub text: String,
    /// e.g. "UTF-8", "UTF-8 with BOM", "UTF-16 LE with BOM", "Windows-1252".
    pub encoding: &'static str,
    /// "CRLF line ends", "CR line ends", or empty for `\n`.
    pub line_ends: &'static str,
    pub notes: Vec<String>,
}

/// Decodes `bytes` and normalises line ends to `\n`, so that line numbers are physical lines.
pub(crate) fn decode(bytes: &[u8]) -> Result<Decoded, ImportError> {
    let mut notes = Vec::new();
    let (text, encoding): (String, &'static str) = if let Some(rest) = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]) {
        match std::str::from_utf8(rest) {
            Ok(s) => (s.to_owned(), "UTF-8 with BOM"),
            Err(_) => {
                reject_binary(rest)?;
                notes.push("the file starts with a UTF-8 mark but is not valid UTF-8; read as Windows-1252".to_owned());
                (windows_1252(rest), "Windows-1252")
            }
        }
    } else if let Some(rest) = bytes.strip_prefix(&[0xFF, 0xFE]) {
        (utf16(rest, false, &mut notes), "UTF-16 LE with BOM")
    } else if let Some(rest) = bytes.strip_prefix(&[0xFE, 0xFF]) {
        (utf16(rest, true, &mut notes), "UTF-16 BE with BOM")
    } else if let Some(big_endian) = looks_like_utf16(bytes) {
        // ASCII in UTF-16 is also valid UTF-8 (with zero bytes), so this test comes first.
        let enc = if big_endian { "UTF-16 BE (no BOM)" } else { "UTF-16 LE (no BOM)" };
        (utf16(bytes, big_endian, &mut notes), enc)
    } else if let Ok(s) = std::str::from_utf8(bytes) {
        (s.to_owned(), "UTF-8")
    } else {
        reject_binary(bytes)?;
        notes.push("not valid UTF-8; read as Windows-1252 (so '°' from older Windows exports survives)".to_owned());
        (windows_1252(bytes), "Windows-1252")
    };

    // Line ends: CRLF and lone CR both become LF. Counting first keeps the dialect report honest.
    let (text, line_ends) = if text.contains('\r') {
        let crlf = text.matches("\r\n").count();
        let cr = text.matches('\r').count();
        let ends = if crlf > 0 && crlf == cr {
            "CRLF line ends"
        } else if crlf == 0 {
            "CR line ends"
        } else {
            "mixed line ends"
        };
        (text.replace("\r\n", "\n").replace('\r', "\n"), ends)
    } else {
        (text, "")
    };
    // A DOS end-of-file mark (Ctrl-Z) at the very end is harmless.
    let text = if text.ends_with('\u{1A}') { text.trim_end_matches('\u{1A}').to_owned() } else { text };
    check_control(&text)?;
    Ok(Decoded { text, encoding, line_ends, notes })
}

/// Refuses text holding control characters other than tab, LF and form feed: such input is a binary
/// file (an `.xlsx`, a zip, an image), not a CSV export.
fn check_control(text: &str) -> Result<(), ImportError> {
    let mut line = 1usize;
    for (offset, c) in text.char_indices() {
        if c == '\n' {
            line += 1;
        } else if (c < ' ' && c != '\t' && c != '\u{0C}') || c == '\u{7F}' {
            return Err(ImportError::NotText { line, detail: format!("control character U+{:04X} at character offset {offset}", c as u32) });
        }
    }
    Ok(())
}

fn reject_binary(bytes: &[u8]) -> Result<(), ImportError> {
    if let Some(pos) = bytes.iter().position(|&b| b == 0) {
        let line = 1 + bytes.iter().take(pos).filter(|&&b| b == b'\n').count();
        return Err(ImportError::NotText { line, detail: format!("zero byte at byte offset {pos}") });
    }
    Ok(())
}

/// UTF-16 without a BOM shows as zero high bytes on ASCII text: every other byte is zero.
/// Returns Some(big_endian) when the first few KiB look like that.
fn looks_like_utf16(bytes: &[u8]) -> Option<bool> {
    let head = bytes.get(..bytes.len().min(4096)).unwrap_or(bytes);
    let pairs = head.len() / 2;
    if pairs < 2 {
        return None;
    }
    let (mut even_zero, mut odd_zero) = (0usize, 0usize);
    for (i, &b) in head.iter().enumerate() {
        if b == 0 {
            if i % 2 == 0 { even_zero += 1 } else { odd_zero += 1 }
        }
    }
    if odd_zero * 10 >= pairs * 7 && even_zero * 20 <= pairs {
        Some(false)
    } else if even_zero * 10 >= pairs * 7 && odd_zero * 20 <= pairs {
        Some(true)
    } else {
        None
    }
}

fn utf16(bytes: &[u8], big_endian: bool, notes: &mut Vec<String>) -> String {
    let units = bytes.chunks_exact(2).map(|c| match c {
        [a, b] if big_endian => u16::from_be_bytes([*a, *b]),
        [a, b] => u16::from_le_bytes([*a, *b]),
        _ => 0xFFFD,
    });
    let mut bad = 0usize;
    let s: String = char::decode_utf16(units)
        .map(|r| {
            r.unwrap_or_else(|_| {
                bad += 1;
                '\u{FFFD}'
            })
        })
        .collect();
    if bad > 0 {
        notes.push(format!("{bad} invalid UTF-16 code unit(s) replaced by U+FFFD"));
    }
    if bytes.len() % 2 == 1 {
        notes.push("odd final byte of the UTF-16 file ignored".to_owned());
    }
    s
}

/// Windows-1252, the usual "ANSI" code page of Windows exports; bytes 0x80–0x9F map through its
/// table, the rest are Latin-1.
fn windows_1252(bytes: &[u8]) -> String {
    const HIGH: [char; 32] = [
        '€', '\u{81}', '‚', 'ƒ', '„', '…', '†', '‡', 'ˆ', '‰', 'Š', '‹', 'Œ', '\u{8D}', 'Ž', '\u{8F}', '\u{90}', '‘', '’', '“', '”', '•', '–', '—', '˜', '™',
        'š', '›', 'œ', '\u{9D}', 'ž', 'Ÿ',
    ];
    bytes.iter().map(|&b| if (0x80..0xA0).contains(&b) { HIGH.get(usize::from(b - 0x80)).copied().unwrap_or('\u{FFFD}') } else { char::from(b) }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boms_and_line_ends() {
        let d = decode(b"\xEF\xBB\xBFt,phi\r\n0,1\r\n").unwrap();
        assert_eq!(d.text, "t,phi\n0,1\n");
        assert_eq!(d.encoding, "UTF-8 with BOM");
        assert_eq!(d.line_ends, "CRLF line ends");
        let mut le = vec![0xFF, 0xFE];
        for u in "t\tθ\r0\t1".encode_utf16() {
            le.extend_from_slice(&u.to_le_bytes());
        }
        let d = decode(&le).unwrap();
        assert_eq!(d.text, "t\tθ\n0\t1");
        assert_eq!(d.line_ends, "CR line ends");
        let mut be = vec![0xFE, 0xFF];
        for u in "a,b".encode_utf16() {
            be.extend_from_slice(&u.to_be_bytes());
        }
        assert_eq!(decode(&be).unwrap().text, "a,b");
        let mut nobom = Vec::new();
        for u in "time,angle\n0,1\n".encode_utf16() {
            nobom.extend_from_slice(&u.to_le_bytes());
        }
        let d = decode(&nobom).unwrap();
        assert_eq!(d.text, "time,angle\n0,1\n");
    }

    #[test]
    fn latin1_degree_sign_and_binary() {
        let d = decode(b"Angle (\xB0)\n").unwrap();
        assert_eq!(d.text, "Angle (°)\n");
        assert_eq!(d.encoding, "Windows-1252");
        let e = decode(b"PK\x03\x04\x00\x00\xff").unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
        let e = decode(b"a,b\n1,2\n\x07").unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("U+0007"), "{e}");
    }
}
