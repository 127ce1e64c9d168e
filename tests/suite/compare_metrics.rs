//! The comparer itself is tested against planted errors with known answers, so a
//! comparison that always scores 0 cannot pass (STYLE.md, vello's warning).

use ptkit::compare::{
    compare, difference_image, flip_error_map, heat_map, magma, max_abs_map, CompareError,
    CompareOptions, ErrorMap,
};
use ptkit::image_io::Background;
use ptkit::Image;

/// A smooth, non-constant, non-square premultiplied image, so position bugs show.
fn gradient(w: u32, h: u32) -> Image {
    let mut im = Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let a = 0.25 + 0.5 * (x as f32 / w as f32);
            let s = (y as f32 + 0.5) / h as f32;
            im.set(x, y, [0.8 * s * a, 0.3 * a, (1.0 - s) * a, a]);
        }
    }
    im
}

fn no_flip() -> CompareOptions {
    CompareOptions {
        flip: false,
        ..CompareOptions::default()
    }
}

#[test]
fn planted_one_pixel_error_is_found_with_its_value_and_position() {
    let a = gradient(13, 9);
    let mut b = a.clone();
    let (px, py) = (11u32, 2u32);
    let mut v = b.get(px, py);
    v[1] += 0.0625;
    b.set(px, py, v);
    let expected = f64::from(b.get(px, py)[1]) - f64::from(a.get(px, py)[1]);
    assert!(
        expected > 0.06,
        "planted error survived f32 rounding: {expected}"
    );

    let m = compare(&a, &b, &no_flip()).expect("same size").metrics;
    assert_eq!((m.worst.x, m.worst.y), (px, py));
    assert_eq!(m.worst.error, expected);
    assert_eq!(m.worst.a, a.get(px, py));
    assert_eq!(m.worst.b, b.get(px, py));
    assert_eq!(m.per_channel.g.max_abs, expected);
    for c in [m.per_channel.r, m.per_channel.b, m.per_channel.a] {
        assert_eq!((c.max_abs, c.rmse), (0.0, 0.0));
    }
    let n = 13.0 * 9.0;
    approx::assert_abs_diff_eq!(
        m.per_channel.g.rmse,
        expected / f64::sqrt(n),
        epsilon = 1e-15
    );
    approx::assert_abs_diff_eq!(
        m.overall.rmse,
        expected / f64::sqrt(4.0 * n),
        epsilon = 1e-15
    );
    assert_eq!(m.overall.max_abs, expected);
    assert_eq!(m.over_threshold, 1);
    assert_eq!(m.over_threshold_fraction, 1.0 / n);
    let psnr = m.psnr_db.expect("not identical");
    let mse = expected * expected / (4.0 * n);
    assert!((psnr + 10.0 * mse.log10()).abs() < 1e-10, "{psnr}");
    assert_eq!(m.non_finite_pixels, 0);
}

#[test]
fn worst_pixel_is_the_largest_of_several_planted_errors() {
    let a = gradient(8, 8);
    let mut b = a.clone();
    for (x, y, c, d) in [
        (1u32, 1u32, 0usize, 0.01f32),
        (6, 5, 3, -0.2),
        (2, 7, 2, 0.05),
    ] {
        let mut v = b.get(x, y);
        v[c] += d;
        b.set(x, y, v);
    }
    let m = compare(&a, &b, &no_flip()).expect("same size").metrics;
    assert_eq!((m.worst.x, m.worst.y), (6, 5));
    let expected = (f64::from(b.get(6, 5)[3]) - f64::from(a.get(6, 5)[3])).abs();
    assert_eq!(m.worst.error, expected);
    assert_eq!(m.per_channel.a.max_abs, expected);
    assert_eq!(m.over_threshold, 3);
    let opts = CompareOptions {
        threshold: 0.02,
        ..no_flip()
    };
    assert_eq!(
        compare(&a, &b, &opts)
            .expect("same size")
            .metrics
            .over_threshold,
        2
    );
}

#[test]
fn threshold_is_strict() {
    let a = Image::new(2, 1);
    let mut b = a.clone();
    b.set(0, 0, [0.5, 0.0, 0.0, 0.0]);
    b.set(1, 0, [0.25, 0.0, 0.0, 0.0]);
    let opts = CompareOptions {
        threshold: 0.25,
        ..no_flip()
    };
    assert_eq!(
        compare(&a, &b, &opts).expect("ok").metrics.over_threshold,
        1
    );
}

#[test]
fn identical_images_have_zero_error_and_infinite_psnr() {
    let a = gradient(10, 6);
    let c = compare(&a, &a.clone(), &CompareOptions::default()).expect("same size");
    let m = &c.metrics;
    assert_eq!((m.overall.max_abs, m.overall.rmse), (0.0, 0.0));
    assert_eq!(m.psnr_db, None);
    assert_eq!(m.over_threshold, 0);
    assert_eq!(m.worst.error, 0.0);
    let f = c.flip.as_ref().expect("flip on by default");
    assert_eq!((f.mean, f.max), (0.0, 0.0));
    let json = serde_json::to_value(&c).expect("serialize");
    assert!(json["metrics"]["psnr_db"].is_null(), "{json}");
    assert_eq!(json["metrics"]["overall"]["max_abs"], 0.0);
}

#[test]
fn constant_offset_has_known_rmse_and_psnr() {
    // 0.25 and 0.5 are exact in f32, so every sample error is exactly 0.25.
    let mut a = Image::new(5, 4);
    let mut b = Image::new(5, 4);
    a.pixels.fill([0.25; 4]);
    b.pixels.fill([0.5; 4]);
    let m = compare(&a, &b, &no_flip()).expect("same size").metrics;
    for c in m.per_channel.to_array() {
        assert_eq!((c.max_abs, c.rmse), (0.25, 0.25));
    }
    assert_eq!(m.overall.rmse, 0.25);
    // 10·log10(1/0.0625) = 20·log10(4) = 12.041199826559248 dB
    approx::assert_abs_diff_eq!(
        m.psnr_db.expect("differs"),
        12.041_199_826_559_248,
        epsilon = 1e-12
    );
    assert_eq!(m.over_threshold, 20);

    // The offset in R alone: MSE over the 4 channels is a quarter.
    b.pixels.fill([0.5, 0.25, 0.25, 0.25]);
    let m = compare(&a, &b, &no_flip()).expect("same size").metrics;
    assert_eq!(m.per_channel.r.rmse, 0.25);
    assert_eq!(m.per_channel.g.rmse, 0.0);
    assert_eq!(m.overall.rmse, 0.125);
}

#[test]
fn flip_is_zero_for_identical_and_large_for_very_different_images() {
    let mut black = Image::new(32, 32);
    black.pixels.fill([0.0, 0.0, 0.0, 1.0]);
    let mut white = Image::new(32, 32);
    white.pixels.fill([1.0; 4]);
    let same = compare(&white, &white, &CompareOptions::default()).expect("ok");
    assert_eq!(same.flip.expect("flip").mean, 0.0);
    let diff = compare(&black, &white, &CompareOptions::default()).expect("ok");
    let f = diff.flip.expect("flip");
    assert!(f.mean > 0.5 && f.p50 > 0.5, "black vs white FLIP {f:?}");
    assert!(f.max <= 1.0);
}

#[test]
fn flip_sees_the_displayed_image_over_the_background() {
    // Transparent black and opaque black differ by 1 in alpha, yet look identical over
    // black; over white they are white and black.
    let clear = Image::new(16, 16);
    let mut opaque = Image::new(16, 16);
    opaque.pixels.fill([0.0, 0.0, 0.0, 1.0]);
    let on = |bg| CompareOptions {
        background: bg,
        ..CompareOptions::default()
    };
    let c = compare(&clear, &opaque, &on(Background::Black)).expect("ok");
    assert_eq!(c.metrics.per_channel.a.max_abs, 1.0);
    assert_eq!(c.flip.expect("flip").mean, 0.0);
    let c = compare(&clear, &opaque, &on(Background::White)).expect("ok");
    assert!(c.flip.expect("flip").mean > 0.5);
}

#[test]
fn flip_error_map_locates_a_planted_pixel() {
    let mut a = Image::new(24, 24);
    a.pixels.fill([0.2, 0.2, 0.2, 1.0]);
    let mut b = a.clone();
    b.set(17, 5, [1.0, 1.0, 1.0, 1.0]);
    let map = flip_error_map(&a, &b, Background::Black, 67.0).expect("ok");
    let (imax, vmax) = map
        .values
        .iter()
        .enumerate()
        .fold((0, 0.0f32), |m, (i, &v)| if v > m.1 { (i, v) } else { m });
    assert_eq!((imax % 24, imax / 24), (17, 5));
    assert!(vmax > 0.3, "{vmax}");
    // Far from the planted pixel the displayed images are equal.
    assert_eq!(map.values[0], 0.0);
}

#[test]
fn size_mismatch_is_an_error() {
    let e = compare(&Image::new(4, 3), &Image::new(3, 4), &no_flip()).expect_err("sizes");
    assert_eq!(
        e,
        CompareError::SizeMismatch {
            a: (4, 3),
            b: (3, 4)
        }
    );
    assert!(e.to_string().contains("4x3 vs 3x4"), "{e}");
    assert!(difference_image(&Image::new(1, 1), &Image::new(2, 1)).is_err());
    let broken = Image {
        width: 2,
        height: 2,
        pixels: vec![[0.0; 4]; 3],
    };
    assert!(matches!(
        compare(&broken, &broken, &no_flip()),
        Err(CompareError::PixelCount { .. })
    ));
    assert_eq!(
        compare(&Image::new(0, 5), &Image::new(0, 5), &no_flip()),
        Err(CompareError::Empty)
    );
}

#[test]
fn nan_is_an_infinite_error_not_a_hidden_one() {
    let a = gradient(4, 4);
    let mut b = a.clone();
    let mut v = b.get(3, 1);
    v[0] = f32::NAN;
    b.set(3, 1, v);
    let c = compare(&a, &b, &no_flip()).expect("ok");
    let m = &c.metrics;
    assert_eq!(m.non_finite_pixels, 1);
    assert_eq!((m.worst.x, m.worst.y), (3, 1));
    assert_eq!(m.per_channel.r.max_abs, f64::INFINITY);
    assert_eq!(m.over_threshold, 1);
    let json = serde_json::to_value(&c).expect("serialize");
    assert_eq!(json["metrics"]["overall"]["max_abs"], "inf");
    assert_eq!(json["metrics"]["worst"]["b"][0], "nan");
}

#[test]
fn difference_image_holds_exact_absolute_differences() {
    let a = gradient(5, 3);
    let mut b = a.clone();
    b.set(4, 2, [0.0, 1.0, 0.5, 0.0]);
    let d = difference_image(&a, &b).expect("ok");
    let pa = a.get(4, 2);
    let expected = [pa[0], 1.0 - pa[1], (0.5 - pa[2]).abs(), pa[3]];
    assert_eq!(d.get(4, 2), expected);
    assert_eq!(d.get(0, 0), [0.0; 4]);
    assert_eq!(d.pixels.iter().filter(|p| **p != [0.0; 4]).count(), 1);
    let m = max_abs_map(&d);
    assert_eq!(
        m.values[2 * 5 + 4],
        expected.iter().copied().fold(0.0, f32::max)
    );
}

#[test]
fn heat_map_scale_zero_is_black_and_scale_is_brightest() {
    let lut = magma();
    assert_eq!(lut.len(), 256);
    // Magma runs from near black to a pale yellow, brightening monotonically.
    let luma = |c: [u8; 3]| 0.2126 * c[0] as f32 + 0.7152 * c[1] as f32 + 0.0722 * c[2] as f32;
    assert!(
        luma(lut[0]) < 10.0 && luma(lut[255]) > 200.0,
        "{:?} {:?}",
        lut[0],
        lut[255]
    );
    assert!(lut.windows(2).all(|w| luma(w[1]) >= luma(w[0]) - 0.5));

    let map = ErrorMap {
        width: 5,
        height: 1,
        values: vec![0.0, 0.5, 1.0, 4.0, f32::INFINITY],
    };
    let h = heat_map(&map, 1.0);
    assert_eq!(h.get_pixel(0, 0).0, [0, 0, 0]);
    assert_eq!(h.get_pixel(1, 0).0, lut[128]); // round(127.5)
    assert_eq!(h.get_pixel(2, 0).0, lut[255]);
    assert_eq!(h.get_pixel(3, 0).0, lut[255]);
    assert_eq!(h.get_pixel(4, 0).0, lut[255]);
    // Automatic scale: the largest finite error is the brightest.
    let h = heat_map(&map, 0.0);
    assert_eq!(h.get_pixel(3, 0).0, lut[255]);
    assert_eq!(h.get_pixel(2, 0).0, lut[64]); // round(255/4)
}

#[test]
fn error_maps_for_a_failed_case_hold_the_planted_pixel() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("compare_metrics");
    std::fs::create_dir_all(&dir).expect("dir");
    let a = gradient(6, 5);
    let mut b = a.clone();
    b.set(2, 3, [0.0; 4]);
    let files = ptkit::compare::write_error_maps(
        &dir.join("case1"),
        &a,
        &b,
        &CompareOptions::default(),
        0.0,
    )
    .expect("write");
    assert_eq!(files.diff, dir.join("case1_diff.exr"));
    let d = ptkit::image_io::read_exr(&files.diff).expect("diff").image;
    assert_eq!(d.get(2, 3), a.get(2, 3));
    assert_eq!(ptkit::image_io::read_exr(&files.b).expect("b").image, b);
    assert_eq!(
        files.heat_scale,
        a.get(2, 3).iter().copied().fold(0.0, f32::max)
    );
    let heat = image::open(&files.heat).expect("heat").into_rgb8();
    assert_eq!(heat.get_pixel(2, 3).0, magma()[255]);
    assert_eq!(heat.get_pixel(0, 0).0, [0, 0, 0]);
    assert!(files.flip.expect("flip on").exists());
    let e =
        ptkit::compare::write_error_maps(&dir.join("x"), &a, &Image::new(1, 1), &no_flip(), 0.0)
            .expect_err("size");
    assert!(e.to_string().contains("6x5 vs 1x1"), "{e}");
}
