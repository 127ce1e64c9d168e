//! A legacy VTK array's values: type sizes, big-endian decoding, `%XX` names (a leaf
//! of `vtk_legacy`).

pub(super) fn type_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "unsigned_char" | "char" => 1,
        "unsigned_short" | "short" => 2,
        "unsigned_int" | "int" | "float" | "vtktypeint32" | "vtktypeuint32" => 4,
        "unsigned_long" | "long" | "double" | "vtktypeint64" | "vtktypeuint64" | "vtkidtype" => 8,
        _ => return None,
    })
}

pub(super) fn be_int(ty: &str, b: &[u8]) -> i64 {
    match (ty, b.len()) {
        ("char", 1) => b[0] as i8 as i64,
        (_, 1) => b[0] as i64,
        ("short", 2) => i16::from_be_bytes([b[0], b[1]]) as i64,
        (_, 2) => u16::from_be_bytes([b[0], b[1]]) as i64,
        ("int" | "vtktypeint32", 4) => i32::from_be_bytes([b[0], b[1], b[2], b[3]]) as i64,
        (_, 4) => u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as i64,
        _ => {
            let a: [u8; 8] = [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]];
            // Out-of-range unsigned values become negative and are rejected as indices.
            i64::from_be_bytes(a)
        }
    }
}

pub(super) fn be_value(ty: &str, b: &[u8]) -> f64 {
    match ty {
        "float" => f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "double" => f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        "unsigned_long" | "vtktypeuint64" => {
            u64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f64
        }
        _ => be_int(ty, b) as f64,
    }
}

/// Legacy names encode spaces and other bytes as `%XX`.
pub(super) fn decode_name(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = |c: u8| (c as char).to_digit(16);
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

pub(super) fn encode_name(s: &str) -> String {
    let mut out = String::new();
    for ch in s.chars() {
        if ch.is_ascii_whitespace() || ch == '%' {
            out.push_str(&format!("%{:02X}", ch as u32));
        } else {
            out.push(ch);
        }
    }
    if out.is_empty() {
        out.push_str("scalar");
    }
    out
}
