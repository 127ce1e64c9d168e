//! EXR and PNG files: exact floats round trip through EXR; PNG is the displayed image.

use ptkit::image_io::{
    display_rgb8, read_exr, read_image, read_png, srgb_decode, srgb_encode, write_exr, write_png,
    Background, ImageFormat, CHECKER_LEVELS,
};
use ptkit::Image;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("image_io_files");
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir.join(name)
}

/// A non-square image of awkward floats, so a transposition, a flip or any rounding
/// shows up.
fn awkward_image() -> Image {
    let (w, h) = (7u32, 5u32);
    let mut im = Image::new(w, h);
    let specials = [
        0.1f32,
        -0.0,
        f32::MIN_POSITIVE / 3.0, // subnormal
        1.0 + f32::EPSILON,
        f32::MAX,
        -3.25e-12,
        f32::INFINITY,
        f32::from_bits(0x7fc0_1234), // NaN with a payload
    ];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let base = (x as f32 + 0.37) / (y as f32 + 1.9);
            im.set(
                x,
                y,
                [
                    base,
                    specials[i % specials.len()],
                    base.sqrt() * 1e-7,
                    1.0 / (i as f32 + 3.0),
                ],
            );
        }
    }
    im
}

#[test]
fn exr_round_trip_is_bit_exact() {
    let im = awkward_image();
    let path = tmp("awkward.exr");
    write_exr(&path, &im).expect("write exr");
    let back = read_exr(&path).expect("read exr");
    assert_eq!(back.format, ImageFormat::Exr);
    assert_eq!(back.channels, 4);
    assert_eq!((back.image.width, back.image.height), (7, 5));
    for (i, (p, q)) in im.pixels.iter().zip(&back.image.pixels).enumerate() {
        for c in 0..4 {
            assert_eq!(
                p[c].to_bits(),
                q[c].to_bits(),
                "pixel {i} channel {c}: wrote {:e}, read {:e}",
                p[c],
                q[c]
            );
        }
    }
}

#[test]
fn exr_without_alpha_reads_opaque_with_three_channels() {
    let path = tmp("rgb_only.exr");
    exr::prelude::write_rgb_file(&path, 3, 2, |x, y| (x as f32, y as f32, 0.5f32))
        .expect("write rgb exr");
    let back = read_image(&path).expect("read");
    assert_eq!(back.channels, 3);
    assert_eq!(back.image.get(2, 1), [2.0, 1.0, 0.5, 1.0]);
    assert_eq!(back.image.get(1, 0), [1.0, 0.0, 0.5, 1.0]);
}

#[test]
fn srgb_transfer_function_known_values_and_inverse() {
    assert_eq!(srgb_encode(0.0), 0.0);
    assert_eq!(srgb_encode(1.0), 1.0);
    // 0.5 linear is 0.735357 encoded (IEC 61966-2-1).
    approx::assert_abs_diff_eq!(srgb_encode(0.5), 0.735_357, epsilon = 1e-6);
    // The linear segment below 0.0031308.
    approx::assert_abs_diff_eq!(srgb_encode(0.002), 0.02584, epsilon = 1e-7);
    for i in 0..=100 {
        let v = i as f32 / 100.0;
        approx::assert_abs_diff_eq!(srgb_decode(srgb_encode(v)), v, epsilon = 1e-6);
    }
}

#[test]
fn png_is_the_composite_over_the_background() {
    let mut im = Image::new(2, 1);
    im.set(0, 0, [0.5, 0.0, 1.0, 1.0]); // opaque
    im.set(1, 0, [0.25, 0.0, 0.0, 0.5]); // premultiplied, half transparent
    let black = display_rgb8(&im, Background::Black);
    // round(255 · 0.735357) = 188
    assert_eq!(black.get_pixel(0, 0).0, [188, 0, 255]);
    // 0.25 linear → 0.537099 encoded → 137
    assert_eq!(black.get_pixel(1, 0).0, [137, 0, 0]);
    let white = display_rgb8(&im, Background::White);
    assert_eq!(white.get_pixel(0, 0).0, [188, 0, 255]);
    // C + (1 − α)·1 = (0.75, 0.5, 0.5) → (225, 188, 188)
    assert_eq!(white.get_pixel(1, 0).0, [225, 188, 188]);

    let path = tmp("composite_white.png");
    write_png(&path, &im, Background::White).expect("write png");
    let back = read_png(&path).expect("read png");
    assert_eq!(back.channels, 3);
    let p = back.image.get(1, 0);
    // Read back as linear: within half an 8-bit sRGB step (in linear units, at that
    // code) of the composite.
    let half_step =
        |code: f32| (srgb_decode((code + 0.5) / 255.0) - srgb_decode((code - 0.5) / 255.0)) / 2.0;
    approx::assert_abs_diff_eq!(p[0], 0.75, epsilon = half_step(225.0));
    approx::assert_abs_diff_eq!(p[1], 0.5, epsilon = half_step(188.0));
    assert_eq!(p[3], 1.0);
    assert_eq!(p[0], srgb_decode(225.0 / 255.0));
}

#[test]
fn checker_background_alternates_in_eight_pixel_squares() {
    let im = Image::new(17, 9); // fully transparent: shows the background alone
    let rgb = display_rgb8(&im, Background::Checker);
    let level = |v: f32| (srgb_encode(v) * 255.0).round() as u8;
    let (dark, light) = (level(CHECKER_LEVELS[0]), level(CHECKER_LEVELS[1]));
    assert_eq!(rgb.get_pixel(0, 0).0, [dark; 3]);
    assert_eq!(rgb.get_pixel(7, 7).0, [dark; 3]);
    assert_eq!(rgb.get_pixel(8, 0).0, [light; 3]);
    assert_eq!(rgb.get_pixel(0, 8).0, [light; 3]);
    assert_eq!(rgb.get_pixel(8, 8).0, [dark; 3]);
    assert_eq!(rgb.get_pixel(16, 0).0, [dark; 3]);
}

#[test]
fn png_with_straight_alpha_reads_premultiplied_linear() {
    let path = tmp("straight_alpha.png");
    let rgba = image::RgbaImage::from_raw(1, 1, vec![255, 188, 0, 51]).expect("1x1");
    rgba.save(&path).expect("save");
    let back = read_png(&path).expect("read");
    assert_eq!(back.channels, 4);
    let p = back.image.get(0, 0);
    let a = 51.0 / 255.0;
    assert_eq!(p[3], a);
    assert_eq!(p[0], a); // sRGB 1.0 → linear 1.0, times alpha
    assert_eq!(p[1], srgb_decode(188.0 / 255.0) * a);
    assert_eq!(p[2], 0.0);
}

#[test]
fn errors_name_the_file() {
    let missing = tmp("does_not_exist.exr");
    let e = read_image(&missing).expect_err("missing file").to_string();
    assert!(e.contains("does_not_exist.exr"), "{e}");

    let garbage = tmp("garbage.exr");
    std::fs::write(&garbage, b"this is not an OpenEXR file").expect("write");
    let e = read_image(&garbage).expect_err("garbage").to_string();
    assert!(e.contains("garbage.exr"), "{e}");

    let garbage_png = tmp("garbage.png");
    std::fs::write(&garbage_png, b"\x89PNG\r\n\x1a\ntruncated").expect("write");
    let e = read_image(&garbage_png)
        .expect_err("garbage png")
        .to_string();
    assert!(e.contains("garbage.png"), "{e}");

    let e = read_image(&tmp("picture.jpg"))
        .expect_err("jpg")
        .to_string();
    assert!(e.contains("picture.jpg") && e.contains(".exr"), "{e}");

    let bad = Image {
        width: 3,
        height: 3,
        pixels: vec![[0.0; 4]; 4],
    };
    let e = write_exr(&tmp("bad.exr"), &bad)
        .expect_err("pixel count")
        .to_string();
    assert!(e.contains("3x3") && e.contains('4'), "{e}");
}
