//! The oracle result cache: a hit is the rendered image bit for bit and renders
//! nothing; any change of any input is a miss; concurrent runs never see a partial
//! entry; the directory stays within its bound; the environment picks the directory.

use ptkit_reference::cache::{cache_key, OracleCache, Outcome};
use ptkit_reference::integrate::PsiSource;
use ptkit_reference::preint::PreIntTable;
use ptkit_reference::psi::{PsiLookup, PsiTable};
use ptkit_reference::raycast::{render, RayOrder, RenderSettings};
use ptkit_reference::{Camera, Method, TetMesh, TfPoint, TransferFunction};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh, empty directory under the system temp dir (removed by the test).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ptkit-cache-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn scene() -> (TetMesh, Camera, TransferFunction) {
    // Two tets sharing a face, with distinct scalars.
    let mesh = TetMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ],
        vec![0.0, 0.3, 0.6, 1.0, 0.5],
        vec![[0, 1, 2, 3], [1, 2, 3, 4]],
    )
    .unwrap()
    .0;
    let cam = Camera::fit(mesh.bounds(), 25.0, 15.0, 1.0, 24, 20, false);
    let tf = TransferFunction::new(vec![
        TfPoint {
            s: 0.0,
            k: [1.0, 0.2, 0.0],
            tau: 2.0,
        },
        TfPoint {
            s: 1.0,
            k: [0.0, 0.4, 1.0],
            tau: 6.0,
        },
    ])
    .unwrap();
    (mesh, cam, tf)
}

#[test]
fn hit_is_the_render_and_renders_nothing() {
    let dir = scratch("hit");
    let cache = OracleCache::at(&dir, 1 << 30);
    let (mesh, cam, tf) = scene();
    let settings = RenderSettings::exact();
    let want = render(&mesh, &cam, &tf, &settings, None).unwrap();
    let calls = AtomicUsize::new(0);
    let tick = |_: usize, _: usize| {
        calls.fetch_add(1, Ordering::Relaxed);
    };
    let first = cache
        .render(&mesh, &cam, &tf, &settings, Some(&tick))
        .unwrap();
    assert_eq!(first.outcome, Outcome::Miss);
    let rendered_calls = calls.load(Ordering::Relaxed);
    assert!(rendered_calls > 0);
    let second = cache
        .render(&mesh, &cam, &tf, &settings, Some(&tick))
        .unwrap();
    assert_eq!(second.outcome, Outcome::Hit);
    // The hit reports the first render's cost, as stored with it.
    assert_eq!(second.render_s.to_bits(), first.render_s.to_bits());
    assert!(first.render_s > 0.0);
    assert_eq!(
        calls.load(Ordering::Relaxed),
        rendered_calls,
        "a hit must not render"
    );
    // Bit for bit (PartialEq on f32 would let -0 == 0 pass).
    let bits = |i: &ptkit_reference::Image| -> Vec<u32> {
        i.pixels.iter().flatten().map(|c| c.to_bits()).collect()
    };
    assert_eq!(bits(&first.image), bits(&want));
    assert_eq!(bits(&second.image), bits(&want));
    assert!(
        want.pixels.iter().any(|p| p[3] > 0.1),
        "the scene must show something"
    );
    // A damaged entry (truncated, or another key's header) is a miss, not an image.
    let key = cache_key(&mesh, &cam, &tf, &settings);
    let path = dir.join(format!("{}.img", key.hex()));
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 4]).unwrap();
    assert!(cache.get(&key).is_none());
    let mut other = bytes.clone();
    other[8] ^= 1;
    std::fs::write(&path, &other).unwrap();
    assert!(cache.get(&key).is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn any_input_change_is_a_miss() {
    let (mesh, cam, tf) = scene();
    let psi = PsiTable::build(8);
    let psi2 = PsiTable::from_data(psi.n, {
        let mut d = psi.data.clone();
        d[5] = f32::from_bits(d[5].to_bits() ^ 1);
        d
    });
    let pre = PreIntTable::build(&tf, 4, 3, 1.0);
    let pre2 = PreIntTable::build(&tf, 4, 3, 1.5);
    let order = [0u32, 1];
    let order2 = [1u32, 0];
    let base = RenderSettings::exact();
    let base_key = cache_key(&mesh, &cam, &tf, &base);
    let mut keys = vec![base_key];
    // Mesh: one bit of a coordinate, of a scalar, one index.
    let mut m = mesh.clone();
    m.positions[4][1] = f32::from_bits(m.positions[4][1].to_bits() ^ 1);
    keys.push(cache_key(&m, &cam, &tf, &base));
    let mut m = mesh.clone();
    m.scalars[2] = f32::from_bits(m.scalars[2].to_bits() ^ 1);
    keys.push(cache_key(&m, &cam, &tf, &base));
    let mut m = mesh.clone();
    m.tets[1] = [1, 2, 4, 3];
    keys.push(cache_key(&m, &cam, &tf, &base));
    // Camera: eye, size, projection.
    let mut c = cam;
    c.eye[0] = f64::from_bits(c.eye[0].to_bits() ^ 1);
    keys.push(cache_key(&mesh, &c, &tf, &base));
    let mut c = cam;
    c.width += 1;
    keys.push(cache_key(&mesh, &c, &tf, &base));
    keys.push(cache_key(
        &mesh,
        &Camera::fit(mesh.bounds(), 25.0, 15.0, 1.0, 24, 20, true),
        &tf,
        &base,
    ));
    // TF: one bit of τ.
    let mut pts = tf.points().to_vec();
    pts[1].tau = f64::from_bits(pts[1].tau.to_bits() ^ 1);
    keys.push(cache_key(
        &mesh,
        &cam,
        &TransferFunction::new(pts).unwrap(),
        &base,
    ));
    // Method, Ψ source (exact, table, another table, another lookup), pre-int table,
    // order.
    let with = |method, psi, preint, order| RenderSettings {
        method,
        psi,
        preint,
        order,
    };
    let settings = [
        with(Method::PartialPre, PsiSource::Exact, None, RayOrder::Exact),
        with(
            Method::PartialPre,
            PsiSource::Table(&psi, PsiLookup::Bilinear),
            None,
            RayOrder::Exact,
        ),
        with(
            Method::PartialPre,
            PsiSource::Table(&psi2, PsiLookup::Bilinear),
            None,
            RayOrder::Exact,
        ),
        with(
            Method::PartialPre,
            PsiSource::Table(&psi, PsiLookup::Floor),
            None,
            RayOrder::Exact,
        ),
        with(
            Method::PreIntegrated,
            PsiSource::Exact,
            Some(&pre),
            RayOrder::Exact,
        ),
        with(
            Method::PreIntegrated,
            PsiSource::Exact,
            Some(&pre2),
            RayOrder::Exact,
        ),
        with(
            Method::Exact,
            PsiSource::Exact,
            None,
            RayOrder::Given(&order),
        ),
        with(
            Method::Exact,
            PsiSource::Exact,
            None,
            RayOrder::Given(&order2),
        ),
    ];
    for s in &settings {
        keys.push(cache_key(&mesh, &cam, &tf, s));
    }
    let n = keys.len();
    keys.sort_by_key(|k| k.0);
    keys.dedup();
    assert_eq!(keys.len(), n, "two different inputs gave one key");
    // The same inputs give the same key (no address or time in it).
    assert_eq!(cache_key(&mesh.clone(), &cam, &tf.clone(), &base), base_key);
    // And a changed input misses in a cache that holds the base image.
    let dir = scratch("miss");
    let cache = OracleCache::at(&dir, 1 << 30);
    cache.render(&mesh, &cam, &tf, &base, None).unwrap();
    let o = cache
        .render(&mesh, &cam, &tf, &settings[6], None)
        .unwrap()
        .outcome;
    assert_eq!(o, Outcome::Miss);
    let o = cache.render(&mesh, &cam, &tf, &base, None).unwrap().outcome;
    assert_eq!(o, Outcome::Hit);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn concurrent_runs_share_one_whole_entry() {
    let dir = scratch("concurrent");
    let (mesh, cam, tf) = scene();
    let settings = RenderSettings::exact();
    let want = render(&mesh, &cam, &tf, &settings, None).unwrap();
    let key = cache_key(&mesh, &cam, &tf, &settings);
    // Eight writers (separate cache handles, as separate runs have) and readers that
    // poll the entry while they write: every read is a miss or the whole image.
    std::thread::scope(|s| {
        for _ in 0..8 {
            s.spawn(|| {
                let cache = OracleCache::at(&dir, 1 << 30);
                for _ in 0..20 {
                    cache.put(&key, &want).unwrap();
                    if let Some(img) = cache.get(&key) {
                        assert_eq!(img, want);
                    }
                }
            });
        }
        for _ in 0..4 {
            s.spawn(|| {
                let cache = OracleCache::at(&dir, 1 << 30);
                for _ in 0..200 {
                    if let Some(img) = cache.get(&key) {
                        assert_eq!(img, want);
                    }
                }
            });
        }
    });
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        vec![format!("{}.img", key.hex())],
        "one entry, no temporaries"
    );
    let cache = OracleCache::at(&dir, 1 << 30);
    cache.clear().unwrap();
    assert!(cache.get(&key).is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn directory_stays_within_its_bound() {
    let dir = scratch("bound");
    let (mesh, cam, tf) = scene();
    let img = render(&mesh, &cam, &tf, &RenderSettings::exact(), None).unwrap();
    // The header (magic, key, size, seconds, pixel digest), then RGBA f32 pixels.
    let entry = 88 + 16 * img.pixels.len() as u64;
    // Room for three entries: the fourth write evicts the least recently used one.
    let cache = OracleCache::at(&dir, 3 * entry + entry / 2);
    let keys: Vec<_> = (0..4)
        .map(|i| {
            let mut c = cam;
            c.eye[2] += i as f64;
            cache_key(&mesh, &c, &tf, &RenderSettings::exact())
        })
        .collect();
    for k in &keys[..3] {
        cache.put(k, &img).unwrap();
        // Distinct modification times, whatever the file system's resolution.
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(cache.get(&keys[0]).is_some()); // refreshes entry 0
    std::thread::sleep(std::time::Duration::from_millis(20));
    cache.put(&keys[3], &img).unwrap();
    assert!(cache.size() <= 3 * entry + entry / 2);
    assert!(
        cache.get(&keys[1]).is_none(),
        "the least recently used entry goes"
    );
    for k in [&keys[0], &keys[2], &keys[3]] {
        assert!(cache.get(k).is_some());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn environment_names_the_directory() {
    let vars = |pairs: &'static [(&'static str, &'static str)]| {
        move |k: &str| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    };
    let dir = |pairs| OracleCache::from_vars(vars(pairs)).map(|c| c.dir().to_path_buf());
    assert_eq!(
        dir(&[
            ("PTKIT_CACHE_DIR", "/x/c"),
            ("XDG_CACHE_HOME", "/x/xdg"),
            ("HOME", "/h")
        ]),
        Some(PathBuf::from("/x/c"))
    );
    assert_eq!(
        dir(&[("XDG_CACHE_HOME", "/x/xdg"), ("HOME", "/h")]),
        Some(PathBuf::from("/x/xdg/ptkit/oracle"))
    );
    assert_eq!(
        dir(&[("HOME", "/h")]),
        Some(PathBuf::from("/h/.cache/ptkit/oracle"))
    );
    assert_eq!(dir(&[("PTKIT_NO_CACHE", "1"), ("HOME", "/h")]), None);
    assert_eq!(
        dir(&[("PTKIT_NO_CACHE", "0"), ("HOME", "/h")]),
        Some(PathBuf::from("/h/.cache/ptkit/oracle"))
    );
    assert_eq!(dir(&[]), None);
}

#[test]
fn preint_table_hit_is_the_built_table_and_its_inputs_are_in_the_key() {
    let dir = scratch("preint");
    let (_, _, tf) = scene();
    let cache = OracleCache::at(&dir, 1 << 30);
    let built = PreIntTable::build(&tf, 9, 5, 1.7);
    let first = cache.preint(&tf, 9, 5, 1.7); // a miss: built and stored
    let second = cache.preint(&tf, 9, 5, 1.7); // a hit: read back
    assert!(cache.size() > 0, "the miss stored the table");
    for t in [&first, &second] {
        assert_eq!(
            (t.n_s, t.n_l, t.s0, t.s1, t.l_max),
            (9, 5, built.s0, built.s1, 1.7)
        );
        let bits = |d: &[[f32; 4]]| d.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&t.data), bits(&built.data));
    }
    let key = ptkit_reference::cache::preint_key(&tf, 9, 5, 1.7);
    assert_ne!(key, ptkit_reference::cache::preint_key(&tf, 9, 5, 1.75));
    assert_ne!(key, ptkit_reference::cache::preint_key(&tf, 9, 6, 1.7));
    assert_ne!(key, ptkit_reference::cache::preint_key(&tf, 8, 5, 1.7));
    let other_tf = TransferFunction::new(vec![
        TfPoint {
            s: 0.0,
            k: [1.0, 0.0, 0.0],
            tau: 0.5,
        },
        TfPoint {
            s: 1.0,
            k: [0.0, 0.0, 1.0],
            tau: 0.5,
        },
    ])
    .unwrap();
    assert_ne!(
        key,
        ptkit_reference::cache::preint_key(&other_tf, 9, 5, 1.7)
    );
    // A stored entry of the wrong size for the key's axes is a miss, not a table.
    let wrong = ptkit_reference::Image {
        width: 2,
        height: 2,
        pixels: vec![[0.0; 4]; 4],
    };
    cache.put(&key, &wrong).unwrap();
    let rebuilt = cache.preint(&tf, 9, 5, 1.7);
    assert_eq!(rebuilt.data.len(), built.data.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_torn_entry_is_a_miss() {
    let dir = scratch("torn");
    let cache = OracleCache::at(&dir, 1 << 30);
    let (mesh, cam, tf) = scene();
    let settings = RenderSettings::exact();
    let key = cache_key(&mesh, &cam, &tf, &settings);
    cache.render(&mesh, &cam, &tf, &settings, None).unwrap();
    assert!(cache.get(&key).is_some());
    // One pixel byte changed, as a crash between write and rename could leave it
    // (entries are not synced): the header still matches, the pixel digest does not.
    let path = dir.join(format!("{}.img", key.hex()));
    let mut bytes = std::fs::read(&path).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x40;
    std::fs::write(&path, &bytes).unwrap();
    assert!(cache.get(&key).is_none(), "a torn entry must not be served");
    let again = cache.render(&mesh, &cam, &tf, &settings, None).unwrap();
    assert_eq!(again.outcome, Outcome::Miss);
    std::fs::remove_dir_all(&dir).unwrap();
}
