//! `ptkit compare` end to end through the binary: a planted one-pixel error is reported
//! with its exact value and position in the JSON, and the files it writes hold it.

use ptkit::image_io::{read_exr, read_png, write_exr};
use ptkit::Image;
use std::path::PathBuf;
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("compare_cli");
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir.join(name)
}

fn ptkit(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .arg("compare")
        .args(args)
        .output()
        .expect("run ptkit")
}

fn os<S: AsRef<std::ffi::OsStr> + ?Sized>(s: &S) -> &std::ffi::OsStr {
    s.as_ref()
}

fn base(w: u32, h: u32) -> Image {
    let mut im = Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let a = 0.5 + 0.04 * x as f32;
            im.set(x, y, [0.3 * a, 0.6 * a * (y as f32 / h as f32), 0.1, a]);
        }
    }
    im
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "exit {:?}, stderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

#[test]
fn planted_pixel_found_by_the_cli_with_value_and_position() {
    let a = base(12, 7);
    let mut b = a.clone();
    let (px, py) = (9u32, 4u32);
    let mut v = b.get(px, py);
    v[2] -= 0.09375;
    b.set(px, py, v);
    let expected = f64::from(a.get(px, py)[2]) - f64::from(b.get(px, py)[2]);
    let (pa, pb) = (tmp("planted_a.exr"), tmp("planted_b.exr"));
    write_exr(&pa, &a).expect("write a");
    write_exr(&pb, &b).expect("write b");
    let (diff, heat, flip) = (
        tmp("planted_diff.exr"),
        tmp("planted_heat.png"),
        tmp("planted_flip.png"),
    );
    for p in [&diff, &heat, &flip] {
        let _ = std::fs::remove_file(p);
    }
    let out = ptkit(&[
        os(&pa),
        os(&pb),
        os("--json"),
        os("--diff"),
        os(&diff),
        os("--heat"),
        os(&heat),
        os("--flip-map"),
        os(&flip),
    ]);
    let j = json(&out);
    let worst = &j["metrics"]["worst"];
    assert_eq!(worst["x"], px);
    assert_eq!(worst["y"], py);
    assert_eq!(worst["error"].as_f64(), Some(expected));
    assert_eq!(
        worst["b"][2].as_f64().map(|v| v as f32),
        Some(b.get(px, py)[2])
    );
    assert_eq!(
        j["metrics"]["per_channel"]["b"]["max_abs"].as_f64(),
        Some(expected)
    );
    assert_eq!(
        j["metrics"]["per_channel"]["r"]["max_abs"].as_f64(),
        Some(0.0)
    );
    assert_eq!(j["metrics"]["over_threshold"], 1);
    assert!(j["flip"]["mean"].as_f64().expect("flip mean") > 0.0);
    assert_eq!(
        j["heat_scale"].as_f64().map(|s| s as f32),
        Some(expected as f32)
    );

    // The difference EXR holds the exact difference at that pixel and zero elsewhere.
    let d = read_exr(&diff).expect("diff exr").image;
    assert_eq!(d.get(px, py), [0.0, 0.0, expected as f32, 0.0]);
    assert_eq!(d.pixels.iter().filter(|p| **p != [0.0; 4]).count(), 1);
    // The heat map: the planted pixel at full scale, everything else black.
    let h = read_png(&heat).expect("heat png").image;
    assert_eq!((h.width, h.height), (12, 7));
    let lit: Vec<usize> = (0..h.pixels.len())
        .filter(|&i| h.pixels[i][..3] != [0.0; 3])
        .collect();
    assert_eq!(lit, vec![(py * 12 + px) as usize]);
    assert!(flip.exists());
}

#[test]
fn identical_images_report_zero_and_null_psnr() {
    let a = base(6, 6);
    let pa = tmp("same.exr");
    write_exr(&pa, &a).expect("write");
    let j = json(&ptkit(&[os(&pa), os(&pa), os("--json")]));
    assert!(j["metrics"]["psnr_db"].is_null());
    assert_eq!(j["metrics"]["overall"]["rmse"].as_f64(), Some(0.0));
    assert_eq!(j["flip"]["mean"].as_f64(), Some(0.0));
    // The table form says so too.
    let out = ptkit(&[os(&pa), os(&pa)]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("inf (identical)"), "{text}");
}

#[test]
fn fail_above_turns_the_measurement_into_a_gate() {
    let a = base(4, 4);
    let mut b = a.clone();
    b.set(0, 0, [0.0, 0.0, 0.0, 0.0]);
    let (pa, pb) = (tmp("gate_a.exr"), tmp("gate_b.exr"));
    write_exr(&pa, &a).expect("write");
    write_exr(&pb, &b).expect("write");
    let err = f64::from(a.get(0, 0)[3]); // alpha is the largest channel there
    assert!(
        ptkit(&[os(&pa), os(&pb)]).status.success(),
        "measures, no gate"
    );
    let above = ptkit(&[
        os(&pa),
        os(&pb),
        os("--fail-above"),
        os(&(err / 2.0).to_string()),
    ]);
    assert_eq!(above.status.code(), Some(1));
    let below = ptkit(&[
        os(&pa),
        os(&pb),
        os("--fail-above"),
        os(&(err * 2.0).to_string()),
    ]);
    assert_eq!(below.status.code(), Some(0));
}

#[test]
fn mismatched_sizes_and_channels_are_clear_errors() {
    let (p43, p34) = (tmp("size_4x3.exr"), tmp("size_3x4.exr"));
    write_exr(&p43, &Image::new(4, 3)).expect("write");
    write_exr(&p34, &Image::new(3, 4)).expect("write");
    let diff = tmp("mismatch_diff.exr");
    let _ = std::fs::remove_file(&diff);
    let out = ptkit(&[os(&p43), os(&p34), os("--diff"), os(&diff)]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("4x3 vs 3x4"), "{err}");
    assert!(!diff.exists(), "no partial output on error");

    let rgb = tmp("rgb_4x3.exr");
    exr::prelude::write_rgb_file(&rgb, 4, 3, |_, _| (0.0f32, 0.0f32, 0.0f32)).expect("write");
    let out = ptkit(&[os(&p43), os(&rgb)]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("channel counts differ") && err.contains("rgb_4x3.exr"),
        "{err}"
    );

    let out = ptkit(&[os(&p43), os(&tmp("nowhere.exr"))]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nowhere.exr"));
}

#[test]
fn png_inputs_compare_as_linear_values() {
    // Two PNGs that differ in one pixel by one 8-bit code.
    let (pa, pb) = (tmp("a.png"), tmp("b.png"));
    let mut a = image::RgbImage::new(3, 2);
    a.pixels_mut()
        .for_each(|p| *p = image::Rgb([188, 188, 188]));
    let mut b = a.clone();
    b.put_pixel(2, 1, image::Rgb([188, 189, 188]));
    a.save(&pa).expect("save");
    b.save(&pb).expect("save");
    let j = json(&ptkit(&[os(&pa), os(&pb), os("--json")]));
    let dec = |c: f32| ptkit::image_io::srgb_decode(c / 255.0);
    let expected = f64::from(dec(189.0)) - f64::from(dec(188.0));
    assert_eq!(j["metrics"]["worst"]["x"], 2);
    assert_eq!(j["metrics"]["worst"]["y"], 1);
    assert_eq!(
        j["metrics"]["per_channel"]["g"]["max_abs"].as_f64(),
        Some(expected)
    );
    assert_eq!(j["a"]["format"], "png");
    assert_eq!(j["a"]["channels"], 3);
}
