//! The built-in corpora (docs/tolerances.md "The corpus"): the single-tet families,
//! the limits and degenerate tets, and the meshes in their views, assembled by size.

use super::{
    class_boundary_cases, constant_field_views, degenerate_cases, eye_inside, eye_inside_sized,
    eye_plane_cases, face_plane_case, far_vertex_cases, limit_cases, mesh_views,
    near_equal_depth_cases, negative_domain_case, perspective_tet_cases, single_tet_cases,
    straddle_slack_case, straddler_case, viewport_edge_cases, Case, View, COMPACTION_EDGE_MESH,
    COMPACTION_EDGE_TETS, CONSTANT_FIELD_MESH, EYE_INSIDE_MESH, KEYS_MESH, KEYS_NUDGE,
    PERSPECTIVE_DEPTHS,
};
use crate::io::{read_mesh, MeshIoError, ReadOptions};

/// A built-in case that cannot be assembled: its mesh cannot be read, or its default
/// TF cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum CorpusError {
    #[error(transparent)]
    Mesh(#[from] MeshIoError),
    #[error(transparent)]
    Tf(#[from] crate::tf_io::TfError),
}

/// The built-in corpora, smallest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CorpusKind {
    Sample,
    Quick,
    Full,
}

/// The built-in corpus `kind` less the cases corpus `skip` also has (`ptkit mutants`
/// ran those in its previous stage); `width`×`height` is the fitted mesh views' size.
pub fn builtin_cases(
    kind: CorpusKind,
    skip: Option<CorpusKind>,
    seed: u64,
    width: u32,
    height: u32,
) -> Result<Vec<Case>, CorpusError> {
    let mut cases = builtin_corpus(kind, seed, width, height)?;
    if let Some(skip) = skip {
        let seen: std::collections::HashSet<String> = builtin_corpus(skip, seed, width, height)?
            .into_iter()
            .map(|c| c.name)
            .collect();
        cases.retain(|c| !seen.contains(&c.name));
    }
    Ok(cases)
}

/// The built-in corpus `kind` (docs/tolerances.md "The corpus").
fn builtin_corpus(
    kind: CorpusKind,
    seed: u64,
    width: u32,
    height: u32,
) -> Result<Vec<Case>, CorpusError> {
    let mut cases = Vec::new();
    if kind == CorpusKind::Sample {
        // One pose per row and projection: rotation 0, first variant, near distance.
        cases.extend(
            single_tet_cases(seed)
                .into_iter()
                .filter(|c| c.name.ends_with("-rot0-0")),
        );
        cases.extend(
            perspective_tet_cases(seed, 1)
                .into_iter()
                .filter(|c| c.name.contains("-rot0-")),
        );
    } else {
        cases.extend(single_tet_cases(seed));
        let distances = if kind == CorpusKind::Quick {
            1
        } else {
            PERSPECTIVE_DEPTHS.len()
        };
        cases.extend(perspective_tet_cases(seed, distances));
    }
    cases.extend(near_equal_depth_cases(seed));
    cases.extend(class_boundary_cases(seed));
    cases.extend(eye_plane_cases());
    cases.extend(straddler_case(seed));
    cases.extend(straddle_slack_case());
    cases.extend(face_plane_case());
    cases.extend(negative_domain_case());
    cases.extend(far_vertex_cases());
    cases.extend(viewport_edge_cases());
    cases.extend(limit_cases());
    cases.extend(degenerate_cases());
    // The centroid keys' integer edges, in every corpus (level `sort`; it kills the
    // key mutants #866, #896 and #898): the two's-complement negation of a product whose low
    // word is zero, and the quantisation of a coordinate just above 2^-37 frame units.
    cases.push(view_case_edited(
        KEYS_MESH,
        View::Axis {
            width: 64,
            height: 64,
        },
        Some("centre vertex 1.5*2^-36 off its plane"),
        |mesh| {
            if let Some(p) = mesh.positions.iter_mut().find(|p| **p == [0.0; 3]) {
                p[2] = KEYS_NUDGE;
            }
        },
    )?);
    if kind != CorpusKind::Full {
        // A small mesh with the eye inside, so the sample and quick corpora draw
        // straddlers (`CLASS_STRADDLE`) and a whole mesh's records in order.
        cases.push(view_case("builtin:jittered:6", eye_inside_sized(48, 32))?);
        return Ok(cases);
    }
    let fitted = |width: u32, height: u32| View::Fit {
        zoom: 1.0,
        width,
        height,
        perspective: false,
    };
    let mut specs: Vec<(&str, Vec<View>)> = vec![
        (
            "builtin:marschner-lobb",
            vec![
                fitted(width, height),
                // Tets smaller than a pixel.
                fitted(48, 48),
                // An odd size: the axis through the eye runs through pixel centres.
                View::Front {
                    width: 97,
                    height: 97,
                },
            ],
        ),
        ("builtin:jittered", {
            let mut v = vec![fitted(width, height)];
            v.extend(mesh_views());
            v
        }),
    ];
    if std::env::var_os("PTKIT_DATASETS").is_some() {
        for spec in ["nasa:bluntfin", "nasa:comb", "nasa:post"] {
            specs.push((spec, vec![fitted(width, height)]));
        }
    }
    for (spec, views) in specs {
        let loaded = read_mesh(spec, &ReadOptions::default())?;
        for (i, view) in views.iter().enumerate() {
            let camera = view.camera(loaded.mesh.bounds());
            let label = (i > 0).then(|| view.label());
            cases.push(mesh_case(loaded.clone(), camera, label)?);
        }
    }
    cases.push(view_case(EYE_INSIDE_MESH, eye_inside())?);
    // A constant scalar field: the default TF collapses to one node (`tf_s1 = tf_s0`),
    // and in perspective every fragment's scalar is exactly that node's (the gradient
    // is 0), so a lookup that divided by the domain's zero width would read 0/0.
    for view in constant_field_views() {
        cases.push(view_case_edited(
            CONSTANT_FIELD_MESH,
            view,
            Some("constant scalar"),
            |m| m.scalars.iter_mut().for_each(|s| *s = 1.0),
        )?);
    }
    // A chunk whose records reach the compaction's last scan invocation.
    let first = format!("first {} tets", COMPACTION_EDGE_TETS);
    cases.push(view_case_edited(
        COMPACTION_EDGE_MESH,
        fitted(64, 64),
        Some(&first),
        |m| m.tets.truncate(COMPACTION_EDGE_TETS),
    )?);
    Ok(cases)
}

/// Built-in mesh `spec` under `view`, the view's label in the case name.
fn view_case(spec: &str, view: View) -> Result<Case, CorpusError> {
    view_case_edited(spec, view, None, |_| {})
}

/// [`view_case`] on the mesh as `edit` changes it (before the camera is placed), `what`
/// naming the change ahead of the view's label.
fn view_case_edited(
    spec: &str,
    view: View,
    what: Option<&str>,
    edit: impl FnOnce(&mut crate::reference::TetMesh),
) -> Result<Case, CorpusError> {
    let mut loaded = read_mesh(spec, &ReadOptions::default())?;
    edit(&mut loaded.mesh);
    let camera = view.camera(loaded.mesh.bounds());
    let label = match what {
        Some(w) => format!("{w}, {}", view.label()),
        None => view.label(),
    };
    mesh_case(loaded, camera, Some(label))
}

/// The case of a mesh read from its source under `camera`, with the default TF; `view`
/// labels the view in its name.
pub fn mesh_case(
    loaded: crate::io::LoadedMesh,
    camera: crate::Camera,
    view: Option<String>,
) -> Result<Case, CorpusError> {
    let mesh = loaded.mesh;
    let tf = crate::tf_io::default_tf(mesh.scalar_range(), mesh.bounds())?;
    Ok(Case {
        name: match view {
            Some(v) => format!("{} ({v})", loaded.source),
            None => loaded.source,
        },
        mesh,
        camera,
        tf,
        row: None,
        preint_l_max: None,
    })
}
