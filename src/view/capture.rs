//! Screenshots of the real X screen: `xwd -root` (x11-apps) reads the pixels the X
//! server holds, i.e. what the window presented, not a copy the viewer keeps; a JSON
//! sidecar says where the volume image lies on the screen and which view, TF and method
//! drew it, so a test can render the same with `ptkit render` and compare.

use super::{Result, ViewError};
use crate::file_error::FileError;
use std::path::Path;

/// An 8-bit RGB image read from an XWD file, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct XwdImage {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<[u8; 3]>,
}

impl XwdImage {
    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        self.rgb[(y * self.width + x) as usize]
    }
}

/// Runs `xwd -root -silent` on `$DISPLAY` and writes its output to `path`.
pub fn xwd_root(path: &Path) -> Result<()> {
    let out = std::process::Command::new("xwd")
        .args(["-root", "-silent", "-out"])
        .arg(path)
        .output()
        .map_err(|cause| ViewError::XwdSpawn { cause })?;
    if !out.status.success() {
        return Err(ViewError::XwdFailed {
            status: out.status,
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(())
}

fn be32(b: &[u8], i: usize) -> u32 {
    u32::from_be_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]])
}

/// Parses an XWD (X Window Dump, version 7) file of a TrueColor ZPixmap with 24 or 32
/// bits per pixel, the form `xwd` writes for a 24-bit Xvfb screen. The header and the
/// colour entries are big-endian; pixels are in the header's byte order, channels
/// picked by the header's masks.
pub fn parse_xwd(bytes: &[u8], what: &str) -> Result<XwdImage> {
    let what = || what.to_string();
    if bytes.len() < 100 {
        return Err(ViewError::XwdShort {
            what: what(),
            bytes: bytes.len(),
        });
    }
    let h = |i| be32(bytes, i);
    let (header_size, version, format) = (h(0) as usize, h(1), h(2));
    if version != 7 || format != 2 {
        return Err(ViewError::XwdVersion {
            what: what(),
            version,
            format,
        });
    }
    let (width, height, byte_order) = (h(4), h(5), h(7));
    let (bpp, bytes_per_line) = (h(11), h(12) as usize);
    let masks = [h(14), h(15), h(16)];
    let ncolors = h(19) as usize;
    if bpp != 32 && bpp != 24 {
        return Err(ViewError::XwdDepth { what: what(), bpp });
    }
    if masks
        .iter()
        .any(|&m| m == 0 || (m >> m.trailing_zeros()) != 0xff)
    {
        return Err(ViewError::XwdMasks {
            what: what(),
            masks,
        });
    }
    let start = header_size + 12 * ncolors;
    let need = start + bytes_per_line * height as usize;
    if bytes.len() < need || bytes_per_line < (width * bpp / 8) as usize {
        return Err(ViewError::XwdTruncated {
            what: what(),
            bytes: bytes.len(),
            need,
            width,
            height,
            bytes_per_line,
        });
    }
    let step = (bpp / 8) as usize;
    let mut rgb = Vec::with_capacity((width * height) as usize);
    for y in 0..height as usize {
        let row = &bytes[start + y * bytes_per_line..];
        for x in 0..width as usize {
            let p = &row[x * step..x * step + step];
            let mut q = [0u8; 4];
            q[..step].copy_from_slice(p);
            let v = if byte_order == 0 {
                u32::from_le_bytes(q)
            } else {
                // MSBFirst: the pixel's bytes are its most significant ones first.
                u32::from_be_bytes(q) >> (8 * (4 - step))
            };
            rgb.push(masks.map(|m| ((v & m) >> m.trailing_zeros()) as u8));
        }
    }
    Ok(XwdImage { width, height, rgb })
}

pub fn read_xwd(path: &Path) -> Result<XwdImage> {
    let bytes = std::fs::read(path).map_err(|cause| FileError::Read {
        path: path.to_path_buf(),
        cause,
    })?;
    parse_xwd(&bytes, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2×1 dump as xwd writes it on a little-endian 24-bit TrueColor screen.
    #[test]
    fn parses_a_hand_made_dump() {
        let name = b"xwdump\0\0";
        let mut h = [0u32; 25];
        h[0] = 100 + name.len() as u32;
        h[1] = 7;
        h[2] = 2;
        h[3] = 24;
        h[4] = 2;
        h[5] = 1;
        h[7] = 0;
        h[11] = 32;
        h[12] = 8;
        h[14] = 0xff0000;
        h[15] = 0x00ff00;
        h[16] = 0x0000ff;
        h[19] = 1;
        let mut bytes: Vec<u8> = h.iter().flat_map(|v| v.to_be_bytes()).collect();
        bytes.extend_from_slice(name);
        bytes.extend_from_slice(&[0u8; 12]);
        bytes.extend_from_slice(&0x00_12_34_56u32.to_le_bytes());
        bytes.extend_from_slice(&0x00_ff_00_01u32.to_le_bytes());
        let img = parse_xwd(&bytes, "t").expect("parses");
        assert_eq!(img.rgb, vec![[0x12, 0x34, 0x56], [0xff, 0x00, 0x01]]);
        assert!(parse_xwd(&bytes[..bytes.len() - 1], "t").is_err());
    }
}
