//! The quick report's HTML in headless Chromium: it loads and paints its images and
//! charts. Skips loudly when no Chromium is installed, unless PTKIT_REQUIRE_CHROMIUM=1.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ptkit-report-shot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn screenshot(browser: &Path, html: &Path, png: &Path) {
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1400,2400",
        ])
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("file://{}", html.display()))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start chromium");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait chromium") {
            assert!(status.success(), "chromium exited with {status}");
            return;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("chromium did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

#[test]
fn report_html_paints_its_images_and_charts_in_headless_chromium() {
    let Some(browser) = chromium() else {
        if std::env::var("PTKIT_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!("PTKIT_REQUIRE_CHROMIUM=1 but no chromium on PATH");
        }
        eprintln!("SKIPPED report_screenshot: no chromium on PATH (apt-get install -y chromium)");
        return;
    };
    let out = tmp("html");
    let status = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(["report", "--quick", "--no-gpu", "--out"])
        .arg(&out)
        .status()
        .expect("run ptkit");
    assert!(status.success());
    let html = out.join("report.html").canonicalize().expect("report.html");
    let png = out.join("shot.png");
    screenshot(&browser, &html, &png);
    let shot = image::open(&png).expect("screenshot PNG").to_rgb8();
    assert_eq!((shot.width(), shot.height()), (1400, 2400));
    let n = (shot.width() * shot.height()) as f64;
    let mut colours = std::collections::HashSet::new();
    let (mut white, mut dark, mut coloured) = (0usize, 0usize, 0usize);
    for p in shot.pixels() {
        let [r, g, b] = p.0;
        colours.insert(p.0);
        if r > 245 && g > 245 && b > 245 {
            white += 1;
        }
        if r < 20 && g < 20 && b < 20 {
            dark += 1;
        }
        let (mx, mn) = (r.max(g).max(b), r.min(g).min(b));
        if mx - mn > 60 {
            coloured += 1;
        }
    }
    // A page of text on white has almost no dark area and few colours: the black
    // image backgrounds, the heat maps' magma ramp and the charts' series supply both.
    assert!(
        (white as f64) < 0.95 * n,
        "page is blank ({white} white of {n})"
    );
    assert!(
        dark as f64 > 0.01 * n,
        "no image areas painted ({dark} dark pixels)"
    );
    assert!(
        coloured as f64 > 0.002 * n,
        "no colour painted ({coloured} pixels)"
    );
    assert!(
        colours.len() > 200,
        "only {} distinct colours",
        colours.len()
    );
    let _ = std::fs::remove_dir_all(&out);
}
