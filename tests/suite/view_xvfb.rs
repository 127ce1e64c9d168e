//! `ptkit view` in a real X window under Xvfb on lavapipe: a script opens the default
//! mesh, rotates, edits the TF, toggles the L2 heat map and takes screenshots with
//! `xwd -root` (the X server's pixels: what the window presented). Each screenshot's
//! image region must equal `ptkit render` of the same view and TF, composited over
//! black and sRGB-encoded as `ptkit render --png` does, to within one 8-bit step
//! (docs/viewer.md "What the screenshot test shows"). Skips loudly without Xvfb unless
//! PTKIT_REQUIRE_XVFB=1.

use ptkit::compare::{heat_map, max_abs_map};
use ptkit::image_io::{display_rgb8, read_exr, Background};
use ptkit::view::capture::{read_xwd, XwdImage};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The default mesh's signal on a coarser lattice (8 640 tets), so that the three oracle
/// renders take seconds.
const MESH: &str = "builtin:marschner-lobb:13";
const SIZE: &str = "160x120";
/// One 8-bit step: the display path is 8-bit UNORM end to end (bytes unchanged on a
/// UNORM surface); an sRGB-only surface would re-encode in f32, within one step.
const TOLERANCE: u8 = 1;

fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts Xvfb on a free display number (`-displayfd` prints the one it took).
fn start_xvfb(bin: &Path) -> Xvfb {
    let mut child = Command::new(bin)
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1024x768x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start Xvfb");
    let mut line = String::new();
    let stdout = child.stdout.take().expect("Xvfb stdout");
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("read Xvfb display number");
    let n: u32 = line.trim().parse().unwrap_or_else(|_| {
        let _ = child.kill();
        panic!("Xvfb printed `{line}` instead of a display number")
    });
    Xvfb {
        child,
        display: format!(":{n}"),
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ptkit-view-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn run_with_timeout(mut cmd: Command, limit: Duration, what: &str) -> std::process::Output {
    let child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let id = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(limit) {
        Ok(out) => out.unwrap_or_else(|e| panic!("{what}: {e}")),
        Err(_) => {
            let _ = Command::new("kill").arg(id.to_string()).status();
            panic!("{what} did not finish within {limit:?}");
        }
    }
}

struct Shot {
    xwd: XwdImage,
    meta: serde_json::Value,
    dir: PathBuf,
    name: String,
}

impl Shot {
    fn load(dir: &Path, name: &str) -> Shot {
        let xwd = read_xwd(&dir.join(format!("{name}.xwd"))).expect("screenshot");
        let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).expect("sidecar");
        Shot {
            xwd,
            meta: serde_json::from_str(&text).expect("sidecar JSON"),
            dir: dir.to_path_buf(),
            name: name.into(),
        }
    }

    fn rect(&self) -> [u32; 4] {
        let r = self.meta["image_rect"].as_array().expect("image_rect");
        let v: Vec<u32> = r.iter().map(|x| x.as_u64().expect("rect") as u32).collect();
        assert!(v[0] + v[2] <= self.xwd.width && v[1] + v[3] <= self.xwd.height);
        [v[0], v[1], v[2], v[3]]
    }

    /// `ptkit render` of the shot's view, TF, method and order with `extra` flags.
    fn render(&self, tag: &str, extra: &[&str]) -> ptkit::Image {
        let order = self.meta["order"].as_str().expect("order").to_string();
        let method = self.meta["method"].as_str().expect("method").to_string();
        self.render_as(tag, &method, &order, extra)
    }

    /// As [`Shot::render`] with another method and order.
    fn render_as(&self, tag: &str, method: &str, order: &str, extra: &[&str]) -> ptkit::Image {
        let cam = self.dir.join(format!("{}-{tag}-camera.json", self.name));
        std::fs::write(&cam, self.meta["camera"].to_string()).expect("camera file");
        let out = self.dir.join(format!("{}-{tag}.exr", self.name));
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_ptkit"));
        cmd.args(["render", MESH, "--camera"])
            .arg(&cam)
            .arg("--tf")
            .arg(self.meta["tf"].as_str().expect("tf path"))
            .args(["--method", method])
            .args(["--order", order])
            // The viewer sorts on the CPU (`order::visibility_order`); so does this.
            .args(["--sort", "cpu"])
            .args(extra)
            .arg("--out")
            .arg(&out);
        let o = run_with_timeout(cmd, Duration::from_secs(300), "ptkit render");
        assert!(
            o.status.success(),
            "ptkit render: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        read_exr(&out).expect("render EXR").image
    }

    /// Largest channel difference between the screen region and `expected`, skipping
    /// pixels where `skip` is true; and how many region pixels are not black.
    fn diff(&self, expected: &image::RgbImage, skip: impl Fn(u32, u32) -> bool) -> (u8, usize) {
        let [x0, y0, w, h] = self.rect();
        assert_eq!((w, h), expected.dimensions(), "{}: image size", self.name);
        let (mut worst, mut lit) = (0u8, 0usize);
        for y in 0..h {
            for x in 0..w {
                let s = self.xwd.get(x0 + x, y0 + y);
                if s != [0, 0, 0] {
                    lit += 1;
                }
                if skip(x, y) {
                    continue;
                }
                let e = expected.get_pixel(x, y).0;
                for c in 0..3 {
                    worst = worst.max(s[c].abs_diff(e[c]));
                }
            }
        }
        (worst, lit)
    }
}

/// The screen region of `shot` must be the heat map of |first − second| (max over
/// channels), outside the ring the viewer draws around the worst pixel, and must not
/// look like `image`.
fn check_heat_map(
    shot: &Shot,
    first: &ptkit::Image,
    second: &ptkit::Image,
    image: &image::RgbImage,
) {
    let diff = ptkit::compare::difference_image(first, second).expect("same size");
    let map = max_abs_map(&diff);
    // The last of equal maxima, as the viewer picks it.
    let (worst_i, worst_v) = map
        .values
        .iter()
        .enumerate()
        .fold((0, 0.0f32), |m, (i, &v)| if v >= m.1 { (i, v) } else { m });
    let over = map.values.iter().filter(|&&v| v > 1e-4).count();
    eprintln!(
        "{} ({}): max-abs {worst_v:.3e} at pixel {worst_i}; {over} pixels above 1e-4",
        shot.name, shot.meta["heatmap"]
    );
    assert!(
        worst_v > 0.0,
        "{}: error map is all zero: the heat map would be black",
        shot.name
    );
    let heat = heat_map(&map, 0.0);
    let w = first.width;
    let (wx, wy) = (worst_i as u32 % w, worst_i as u32 / w);
    // The worst pixel carries a ring of radius 6 px drawn over the map.
    let ring = |x: u32, y: u32| x.abs_diff(wx) <= 9 && y.abs_diff(wy) <= 9;
    let (worst, _) = shot.diff(&heat, ring);
    eprintln!("{} (heat map): max channel difference {worst}", shot.name);
    assert!(
        worst <= TOLERANCE,
        "{}: heat map on screen differs by {worst}/255",
        shot.name
    );
    let (cross, _) = shot.diff(image, ring);
    assert!(
        cross > 16,
        "{}: heat map screenshot looks like the image",
        shot.name
    );
}

#[test]
fn scripted_view_matches_ptkit_render_on_screen() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("\n*** SKIPPED view_xvfb: PTKIT_SKIP_GPU=1 ***\n");
        return;
    }
    let (Some(xvfb), Some(_)) = (on_path("Xvfb"), on_path("xwd")) else {
        if std::env::var("PTKIT_REQUIRE_XVFB").as_deref() == Ok("1") {
            panic!("PTKIT_REQUIRE_XVFB=1 but Xvfb or xwd is not on PATH (apt-get install -y xvfb x11-apps)");
        }
        eprintln!("\n*** SKIPPED view_xvfb: no Xvfb/xwd on PATH (apt-get install -y xvfb x11-apps libxkbcommon-x11-0) ***\n");
        return;
    };
    let mesh = ptkit::io::read_mesh(MESH, &Default::default())
        .expect("default mesh")
        .mesh;
    let (s0, s1) = mesh.scalar_range();
    let dir = tmp("xvfb");
    // A three-point TF whose middle point the script then moves and recolours.
    let tf0 = serde_json::json!({"points": [
        {"s": s0, "r": 0.1, "g": 0.2, "b": 1.0, "tau": 0.5},
        {"s": 0.5 * (s0 + s1), "r": 1.0, "g": 1.0, "b": 0.2, "tau": 4.0},
        {"s": s1, "r": 1.0, "g": 0.1, "b": 0.0, "tau": 1.5},
    ]});
    let tf_path = dir.join("tf0.json");
    std::fs::write(&tf_path, tf0.to_string()).expect("tf file");
    let p = |name: &str| dir.join(name).display().to_string();
    let script = format!(
        "tf-load {tf}\nscreenshot {a}\nrotate 40 15\ntf-point 1 {s} 0.2 1 0.3 9\nscreenshot {b}\n\
         heatmap l2\nscreenshot {c}\nheatmap l4\nscreenshot {e}\nheatmap off\nscreenshot {d}\nquit\n",
        tf = tf_path.display(),
        a = p("a.xwd"),
        b = p("b.xwd"),
        c = p("c.xwd"),
        d = p("d.xwd"),
        e = p("e.xwd"),
        s = s0 + 0.7 * (s1 - s0),
    );
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).expect("script");

    let x = start_xvfb(&xvfb);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ptkit"));
    cmd.args(["view", MESH, "--size", SIZE, "--script"])
        .arg(&script_path)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY");
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // Mesa's window-system code complains on every frame without one.
        let run = dir.join("xdg-runtime");
        std::fs::create_dir_all(&run).expect("runtime dir");
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&run, std::fs::Permissions::from_mode(0o700));
        cmd.env("XDG_RUNTIME_DIR", &run);
    }
    let t = Instant::now();
    let out = run_with_timeout(cmd, Duration::from_secs(400), "ptkit view");
    eprintln!(
        "ptkit view ran {:.1} s:\n{}",
        t.elapsed().as_secs_f64(),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "ptkit view failed: {}", out.status);
    drop(x);

    let [a, b, c, d, e] = ["a", "b", "c", "d", "e"].map(|n| Shot::load(&dir, n));
    eprintln!("display: {}", a.meta["display"]);
    let (w, h) = (160u32, 120u32);
    let ref_a = display_rgb8(&a.render("gpu", &[]), Background::Black);
    let gpu_b = b.render("gpu", &[]);
    let ref_b = display_rgb8(&gpu_b, Background::Black);
    for (shot, reference) in [(&a, &ref_a), (&b, &ref_b), (&d, &ref_b)] {
        let (worst, lit) = shot.diff(reference, |_, _| false);
        eprintln!(
            "{}: max channel difference {worst}, {lit} of {} pixels lit",
            shot.name,
            w * h
        );
        assert!(
            worst <= TOLERANCE,
            "{}: screen differs from ptkit render by {worst}/255",
            shot.name
        );
        assert!(
            lit > (w * h / 10) as usize,
            "{}: only {lit} lit pixels: nothing drawn?",
            shot.name
        );
    }
    // The comparison tells views apart: the rotated, re-coloured view is not the first.
    let (cross, _) = b.diff(&ref_a, |_, _| false);
    assert!(
        cross > 16,
        "screenshots a and b are alike (max difference {cross})"
    );
    assert_eq!(b.meta["camera"], d.meta["camera"]);
    assert_ne!(a.meta["camera"], b.meta["camera"]);

    // The heat maps: per-pixel max-abs differences computed here from independent
    // `ptkit render` runs (docs/viewer.md "The oracle key"), mapped by the same magma
    // scale. L2: GPU vs. the oracle in the GPU's order with the table Ψ.
    assert_eq!(c.meta["heatmap"], "l2");
    assert_eq!(c.meta["heat_alpha"], 1.0);
    let given = c.render("oracle", &["--backend", "cpu", "--psi", "table"]);
    // Gating L2 (with its projected-edge allowance) is `ptkit check`'s job; here the map
    // only has to be non-trivial so that its picture on screen means something.
    check_heat_map(&c, &gpu_b, &given, &ref_b);
    // L4: the oracle in the exact per-ray order with method M vs. the exact integral.
    assert_eq!(e.meta["heatmap"], "l4");
    assert_eq!(e.meta["camera"], c.meta["camera"]);
    let method = e.meta["method"].as_str().expect("method");
    let exact_order = e.render_as(
        "exact-order",
        method,
        "exact",
        &["--backend", "cpu", "--psi", "table"],
    );
    let exact = e.render_as("exact", "exact", "exact", &["--backend", "cpu"]);
    check_heat_map(&e, &exact_order, &exact, &ref_b);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_display_is_a_clear_error_with_exit_code_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(["view", "builtin:tet"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .expect("run ptkit view");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(
        err.contains("cannot open a window") && err.contains("Xvfb"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_bad_script_names_its_line_before_any_window_opens() {
    let dir = tmp("bad-script");
    let script = dir.join("s.txt");
    std::fs::write(&script, "rotate 10 5\nzoom 0\n").expect("script");
    let out = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(["view", "builtin:tet", "--script"])
        .arg(&script)
        .env_remove("DISPLAY")
        .output()
        .expect("run ptkit view");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    assert!(
        err.contains(&format!(
            "{}:2: zoom factor must be positive",
            script.display()
        )),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
