//! The payload of a VTK XML array: base64 that may be several padded pieces, zlib
//! blocks behind their UInt32/UInt64 header, and binary values of any VTK type.

use super::error::{MeshIoError, Result};
use base64::Engine;
use std::io::Read;

/// How a file's binary arrays are laid out (`<VTKFile>` attributes).
pub(super) struct Header {
    /// `header_type="UInt64"` (else UInt32).
    pub uint64: bool,
    /// `byte_order` is not `BigEndian`.
    pub little: bool,
    /// `compressor="vtkZLibDataCompressor"`.
    pub zlib: bool,
}

fn read_uint(h: &Header, b: &[u8]) -> u64 {
    match (h.uint64, h.little) {
        (true, true) => u64::from_le_bytes(b[..8].try_into().unwrap_or([0; 8])),
        (true, false) => u64::from_be_bytes(b[..8].try_into().unwrap_or([0; 8])),
        (false, true) => u32::from_le_bytes(b[..4].try_into().unwrap_or([0; 4])) as u64,
        (false, false) => u32::from_be_bytes(b[..4].try_into().unwrap_or([0; 4])) as u64,
    }
}

/// Base64 that may be several independently padded pieces (VTK encodes a compressed
/// array's header and its blocks separately).
pub(super) fn decode_b64(s: &[u8]) -> Result<Vec<u8>, String> {
    let clean: Vec<u8> = s
        .iter()
        .copied()
        .filter(|b| !b.is_ascii_whitespace())
        .collect();
    let mut out = Vec::with_capacity(clean.len() / 4 * 3);
    let engine = base64::engine::general_purpose::STANDARD;
    let mut start = 0;
    let mut i = 0;
    while i < clean.len() {
        if clean[i] == b'=' {
            let mut j = i;
            while j < clean.len() && clean[j] == b'=' {
                j += 1;
            }
            engine
                .decode_vec(&clean[start..j], &mut out)
                .map_err(|e| format!("bad base64 at character {start}: {e}"))?;
            start = j;
            i = j;
        } else {
            i += 1;
        }
    }
    if start < clean.len() {
        engine
            .decode_vec(&clean[start..], &mut out)
            .map_err(|e| format!("bad base64 at character {start}: {e}"))?;
    }
    Ok(out)
}

/// The raw bytes of one array from its (decoded) header + payload. Returns the bytes
/// and how many input bytes were used.
pub(super) fn unpack(h: &Header, b: &[u8], what: &dyn Fn(&str) -> MeshIoError) -> Result<Vec<u8>> {
    let hs = if h.uint64 { 8 } else { 4 };
    let need = |n: usize| -> Result<()> {
        if b.len() < n {
            Err(what(&format!(
                "truncated data: need {n} bytes, have {}",
                b.len()
            )))
        } else {
            Ok(())
        }
    };
    need(hs)?;
    if !h.zlib {
        let n = read_uint(h, b);
        let n = usize::try_from(n).map_err(|_| what("size overflows"))?;
        let end = hs.checked_add(n).ok_or_else(|| what("size overflows"))?;
        need(end)?;
        return Ok(b[hs..end].to_vec());
    }
    let nblocks = usize::try_from(read_uint(h, b)).map_err(|_| what("block count overflows"))?;
    let head = nblocks
        .checked_add(3)
        .and_then(|x| x.checked_mul(hs))
        .ok_or_else(|| what("block count overflows"))?;
    need(head)?;
    let block = read_uint(h, &b[hs..]) as usize;
    let last = read_uint(h, &b[2 * hs..]) as usize;
    let total = if nblocks == 0 {
        0
    } else {
        let full = (nblocks - 1)
            .checked_mul(block)
            .ok_or_else(|| what("size overflows"))?;
        full.checked_add(if last == 0 { block } else { last })
            .ok_or_else(|| what("size overflows"))?
    };
    if total > 1 << 40 {
        return Err(what("uncompressed size is implausibly large"));
    }
    let mut out = Vec::with_capacity(total.min(b.len().saturating_mul(8)));
    let mut at = head;
    for k in 0..nblocks {
        let cs = usize::try_from(read_uint(h, &b[(3 + k) * hs..]))
            .map_err(|_| what("size overflows"))?;
        let end = at.checked_add(cs).ok_or_else(|| what("size overflows"))?;
        need(end)?;
        let before = out.len();
        flate2::read::ZlibDecoder::new(&b[at..end])
            .read_to_end(&mut out)
            .map_err(|e| what(&format!("zlib block {k}: {e}")))?;
        let expect = if k + 1 == nblocks && last != 0 {
            last
        } else {
            block
        };
        if out.len() - before != expect {
            return Err(what(&format!(
                "zlib block {k} inflates to {} bytes, header says {expect}",
                out.len() - before
            )));
        }
        at = end;
    }
    Ok(out)
}

pub(super) fn type_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "Int8" | "UInt8" | "Char" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => return None,
    })
}

pub(super) fn binary_values(ty: &str, little: bool, b: &[u8]) -> Vec<f64> {
    let size = type_size(ty).unwrap_or(1);
    let mut out = Vec::with_capacity(b.len() / size);
    for ch in b.chunks_exact(size) {
        let mut a = [0u8; 8];
        a[..size].copy_from_slice(ch);
        if !little {
            a[..size].reverse();
        }
        out.push(match ty {
            "Int8" | "Char" => a[0] as i8 as f64,
            "UInt8" => a[0] as f64,
            "Int16" => i16::from_le_bytes([a[0], a[1]]) as f64,
            "UInt16" => u16::from_le_bytes([a[0], a[1]]) as f64,
            "Int32" => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "UInt32" => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "Float32" => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "Int64" => i64::from_le_bytes(a) as f64,
            "UInt64" => u64::from_le_bytes(a) as f64,
            _ => f64::from_le_bytes(a),
        });
    }
    out
}
