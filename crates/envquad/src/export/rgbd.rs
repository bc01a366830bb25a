//! RGBD: HDR radiance in an 8-bit RGBA PNG, as `EXT_lights_image_based` stores its specular
//! images ("PNG's — assumed to be HDR images packed in RGBD format": a 4-channel PNG whose
//! RGB divided by its alpha gives the value; KhronosGroup/glTF
//! extensions/2.0/Vendor/EXT_lights_image_based/README.md, "HDR Images").
//!
//! The exact packing is Babylon.js's (@babylonjs/core Shaders/ShadersInclude/helperFunctions
//! `toRGBD` / `fromRGBD`), which its glTF loader decodes (`RawCubeTexture.updateRGBDAsync`):
//! with `m = max(r, g, b)`, `D = clamp(⌊max(255/m, 1)⌋/255, 0, 1)`, the PNG holds
//! `rgb' = (rgb · D)^(1/2.2)` and `a = D`; decoding is `rgb = rgb'^2.2 / a`. Values up to
//! 255 fit; a texel with `m ≥ 1` keeps its largest channel to about 1 % (8 bits after the
//! 1/2.2 power), one with `m < 1` is stored as 8-bit gamma-2.2 colour.

/// Largest value RGBD holds (`rgbdMaxRange`).
pub const RGBD_MAX: f64 = 255.0;

/// One value as Babylon's `toRGBD` packs it, quantised to 8 bits a channel.
pub fn encode(rgb: [f64; 3]) -> [u8; 4] {
    let m = rgb.iter().copied().fold(1e-6, f64::max);
    let d = (RGBD_MAX / m).max(1.0).floor().min(255.0);
    let scale = d / 255.0;
    let q = |v: f64| ((v.max(0.0) * scale).powf(1.0 / 2.2).clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(rgb[0]), q(rgb[1]), q(rgb[2]), d as u8]
}

/// The value `fromRGBD` decodes from a texel.
pub fn decode(p: [u8; 4]) -> [f64; 3] {
    let a = p[3] as f64 / 255.0;
    let f = |v: u8| (v as f64 / 255.0).powf(2.2) / a;
    [f(p[0]), f(p[1]), f(p[2])]
}

/// An `n × n` face (row-major, row 0 first) as the bytes of an RGBA PNG holding RGBD.
pub fn face_png(texels: &[[f64; 3]], n: usize) -> Vec<u8> {
    let data: Vec<u8> = texels.iter().flat_map(|&t| encode(t)).collect();
    let mut out = Vec::new();
    {
        let mut enc = ::png::Encoder::new(&mut out, n as u32, n as u32);
        enc.set_color(::png::ColorType::Rgba);
        enc.set_depth(::png::BitDepth::Eight);
        let mut w = enc.write_header().expect("a PNG header in memory");
        w.write_image_data(&data).expect("PNG data in memory");
        w.finish().expect("a PNG in memory");
    }
    out
}

/// The texels of an RGBD PNG written by [`face_png`] (or any 8-bit RGBA PNG), decoded, with its width.
pub fn decode_png(bytes: &[u8]) -> std::result::Result<(usize, Vec<[f64; 3]>), String> {
    let dec = ::png::Decoder::new(std::io::Cursor::new(bytes));
    let mut r = dec.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; r.output_buffer_size().ok_or("PNG too large")?];
    let info = r.next_frame(&mut buf).map_err(|e| e.to_string())?;
    if info.color_type != ::png::ColorType::Rgba || info.bit_depth != ::png::BitDepth::Eight {
        return Err(format!("not an 8-bit RGBA PNG: {:?} {:?}", info.color_type, info.bit_depth));
    }
    let px = buf[..info.buffer_size()].chunks_exact(4).map(|c| decode([c[0], c[1], c[2], c[3]])).collect();
    Ok((info.width as usize, px))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values from 1 to 255 come back within 1.5 % of their largest channel, values below 1
    /// within 0.02 absolute (8-bit gamma), and 0 stays 0.
    #[test]
    fn rgbd_round_trip() {
        for k in 0..=400 {
            let m = 10f64.powf(-2.0 + 4.4 * k as f64 / 400.0).min(255.0);
            let v = [m, 0.5 * m, 0.05 * m];
            let back = decode(encode(v));
            let tol = if m >= 1.0 { 0.015 * m } else { 0.02 };
            for c in 0..3 {
                assert!((back[c] - v[c]).abs() <= tol, "{v:?} -> {back:?}");
            }
        }
        assert_eq!(decode(encode([0.0; 3])), [0.0; 3]);
    }

    #[test]
    fn png_round_trip() {
        let texels: Vec<[f64; 3]> = (0..16).map(|i| [i as f64, 1.0, 100.0]).collect();
        let (w, back) = decode_png(&face_png(&texels, 4)).unwrap();
        assert_eq!(w, 4);
        for (a, b) in texels.iter().zip(&back) {
            assert_eq!(encode(*a), encode(*b));
        }
    }
}
