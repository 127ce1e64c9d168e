//! The exact oracle's pixels in f64 against the series form of its integral
//! (`exact_segment_series`, the oracle's arithmetic before the short-piece polynomials),
//! on the scene `ptkit render --backend cpu --method exact` draws: default camera, the
//! default rainbow TF's 256-node table, exact per-ray order.
//!
//! Bound: each segment's components agree to 32·ε·α_segment
//! (`integrate_accuracy::exact_segment_matches_its_series_form`); a pixel is
//! Σ_j T_j·C_j with T_j = Π_{i<j}(1 − α_i), and the T_j carry the α_i's relative
//! differences, so |Δpixel| ≤ 32·ε·(Σ_j T_j·α_j + Σ_j T_j·C_j·Σ_{i<j} α_i/(1 − α_i)).
//! The first sum is the pixel's opacity (≤ 1); the second is bounded by the ray's optical
//! depth, 0.4–4 for the default TF (`tf_io::default_tf`): 32·ε·5 ≈ 3.6e-14.
//!
//! Meshes: `builtin:marschner-lobb:13` at 64² always; the NASA sets at 128² when the
//! data sets are present. `PTKIT_ORACLE_F64=SPEC[,SPEC…]@SIZE` measures others (the
//! figures in docs/performance.md, "The oracle's exact render against VTK's ray caster").

use ptkit::reference::integrate::{exact_segment, exact_segment_series, front_to_back, Rgba};
use ptkit::reference::raycast::per_pixel;
use ptkit::reference::{Camera, Method};
use std::sync::Mutex;

/// (max |f64 difference| over pixels and channels, pixels whose f32 image differs,
/// max |f32 difference|, pixels).
fn measure(spec: &str, size: u32) -> (f64, usize, f32, usize) {
    let mesh = ptkit::io::read_mesh(spec, &Default::default())
        .unwrap_or_else(|e| panic!("{spec}: {e}"))
        .mesh;
    let bounds = mesh.bounds();
    let cam = Camera::fit(bounds, 30.0, 20.0, 1.0, size, size, false);
    let tf = ptkit::tf_io::default_tf(mesh.scalar_range(), bounds).unwrap();
    let tf = Method::Exact.seen_tf(&tf, 256).unwrap();
    let stats = Mutex::new((0.0f64, 0usize, 0.0f32));
    per_pixel(&mesh, &cam, |segs| {
        segs.sort_unstable_by(|a, b| a.1.t_front.total_cmp(&b.1.t_front).then(a.0.cmp(&b.0)));
        let mut new: Rgba = [0.0; 4];
        let mut old: Rgba = [0.0; 4];
        for (_, s) in segs.iter() {
            new = front_to_back(new, exact_segment(&tf, s.length(), s.s_front, s.s_back));
            old = front_to_back(
                old,
                exact_segment_series(&tf, s.length(), s.s_front, s.s_back),
            );
        }
        let mut st = stats.lock().unwrap();
        let mut f32_differs = false;
        for c in 0..4 {
            st.0 = st.0.max((new[c] - old[c]).abs());
            let d32 = (new[c] as f32 - old[c] as f32).abs();
            st.2 = st.2.max(d32);
            f32_differs |= d32 != 0.0;
        }
        st.1 += usize::from(f32_differs);
        [0.0; 4]
    });
    let (max64, px32, max32) = stats.into_inner().unwrap();
    (max64, px32, max32, (size * size) as usize)
}

#[test]
fn oracle_exact_f64_pixels_match_the_series_form() {
    let mut cases: Vec<(String, u32)> = vec![("builtin:marschner-lobb:13".into(), 64)];
    if let Ok(spec) = std::env::var("PTKIT_ORACLE_F64") {
        let (meshes, size) = spec
            .split_once('@')
            .expect("PTKIT_ORACLE_F64=SPEC[,SPEC…]@SIZE");
        let size: u32 = size.parse().expect("size");
        cases = meshes.split(',').map(|m| (m.to_string(), size)).collect();
    } else if ptkit::io::datasets_dir().is_some() {
        for m in ["nasa:comb", "nasa:bluntfin", "nasa:post"] {
            cases.push((m.into(), 128));
        }
    } else {
        eprintln!("NASA data sets not found (set PTKIT_DATASETS): only the built-in mesh");
    }
    let bound = 32.0 * f64::EPSILON * 5.0;
    for (spec, size) in cases {
        let (max64, px32, max32, px) = measure(&spec, size);
        println!(
            "{spec} {size}²: f64 max-abs {max64:.3e}; f32 image: {px32} of {px} pixels differ, max-abs {max32:.3e}"
        );
        assert!(
            max64 <= bound,
            "{spec}: f64 difference {max64:e} over {bound:e}"
        );
    }
}
