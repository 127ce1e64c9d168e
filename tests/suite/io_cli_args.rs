//! `--size`, camera flags, camera files and `--tf` argument groups.

use clap::Parser;
use ptkit::cli::common::{CameraArgs, Size, TfArgs};

#[derive(Parser)]
struct T {
    #[command(flatten)]
    cam: CameraArgs,
    #[command(flatten)]
    tf: TfArgs,
}

fn parse(a: &[&str]) -> Result<T, clap::Error> {
    T::try_parse_from(std::iter::once("t").chain(a.iter().copied()))
}

const BOX: ([f64; 3], [f64; 3]) = ([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]);

#[test]
fn sizes() {
    assert_eq!(
        "640x480".parse::<Size>(),
        Ok(Size {
            width: 640,
            height: 480
        })
    );
    // `N` alone is a square (`ptkit check --size 256`).
    assert_eq!(
        "5".parse::<Size>(),
        Ok(Size {
            width: 5,
            height: 5
        })
    );
    for bad in ["0x10", "10x0", "-5x5", "0", "axb", "100000x10", "5x5x5"] {
        assert!(bad.parse::<Size>().is_err(), "{bad}");
        assert!(parse(&["--size", bad]).is_err(), "{bad}");
    }
}

#[test]
fn fit_camera_defaults_and_flags() {
    let t = parse(&[]).unwrap();
    let c = t.cam.camera(BOX).unwrap();
    assert_eq!((c.width, c.height), (512, 512));
    assert!(c.is_orthographic());
    assert_eq!(c, ptkit::Camera::fit(BOX, 30.0, 20.0, 1.0, 512, 512, false));
    let t = parse(&[
        "--size",
        "300x200",
        "--azimuth",
        "-90",
        "--elevation",
        "10",
        "--zoom",
        "2",
        "--perspective",
    ])
    .unwrap();
    let c = t.cam.camera(BOX).unwrap();
    assert_eq!(c, ptkit::Camera::fit(BOX, -90.0, 10.0, 2.0, 300, 200, true));
    assert!(parse(&["--zoom", "0"]).unwrap().cam.camera(BOX).is_err());
}

#[test]
fn camera_file_round_trip_and_validation() {
    let dir = std::env::temp_dir().join(format!("ptkit-cam-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let c = ptkit::Camera::fit(BOX, 10.0, 5.0, 1.0, 64, 32, false);
    let p = dir.join("cam.json");
    std::fs::write(&p, serde_json::to_string(&c).unwrap()).unwrap();
    let t = parse(&["--camera", p.to_str().unwrap()]).unwrap();
    assert_eq!(t.cam.camera(BOX).unwrap(), c);
    let t = parse(&["--camera", p.to_str().unwrap(), "--size", "8x8"]).unwrap();
    assert_eq!(t.cam.camera(BOX).unwrap().width, 8);
    let mut bad = c;
    bad.up = [0.0, 0.0, 1.0];
    std::fs::write(&p, serde_json::to_string(&bad).unwrap()).unwrap();
    let e = format!(
        "{:#}",
        parse(&["--camera", p.to_str().unwrap()])
            .unwrap()
            .cam
            .camera(BOX)
            .unwrap_err()
    );
    assert!(e.contains("cam.json"), "{e}");
    std::fs::write(&p, "{\"eye\": [0,0").unwrap();
    assert!(parse(&["--camera", p.to_str().unwrap()])
        .unwrap()
        .cam
        .camera(BOX)
        .is_err());
}

#[test]
fn tf_args() {
    // Built-ins default to unit distance = diagonal / 4 = √12 / 4.
    let t = parse(&["--tf", "builtin:grey-ramp"]).unwrap();
    let tf = t.tf.load((0.0, 2.0), BOX).unwrap();
    let d = 12f64.sqrt() / 4.0;
    approx::assert_abs_diff_eq!(tf.eval(2.0).1, 1.0 / d, epsilon = 1e-12);
    let t = parse(&["--tf", "builtin:grey-ramp", "--unit-distance", "0.5"]).unwrap();
    assert_eq!(t.tf.load((0.0, 2.0), BOX).unwrap().eval(2.0).1, 2.0);
    assert_eq!(parse(&[]).unwrap().tf.tf_table_size, 256);
    assert!(parse(&["--tf-table-size", "1"])
        .unwrap()
        .tf
        .load((0.0, 1.0), BOX)
        .is_err());
}
