//! Why the oracle's record takes classes 3 and 4 from the vertices instead of the clip,
//! and that the record agrees with the clip wherever the clip does answer.

use ptkit_reference::clip::clip_ray_tet;
use ptkit_reference::record::tet_record;
use ptkit_reference::{Camera, Projection};

fn top_down() -> Camera {
    Camera::look_at(
        [0.0, 0.0, 10.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        64,
        64,
        Projection::Orthographic { half_height: 32.0 },
    )
}

#[test]
fn class3_thick_ray_lies_in_a_face_plane_and_the_clip_drops_one_side() {
    let cam = top_down();
    // Vertex 3 above the middle of edge 01; the apex 2 on either side of that edge.
    let mut dropped = 0;
    for apex_y in [2.0, -2.0] {
        let p = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, apex_y, 0.0],
            [1.0, 0.0, 2.0],
        ];
        let s = [0.0, 4.0, 0.0, 8.0];
        let r = tet_record(&p, &s, &cam);
        assert_eq!(r.class_id, 3);
        // The segment runs from vertex 3 (depth 8) to edge 01's midpoint (depth 10).
        assert!((r.t_front - 8.0).abs() < 1e-12 && (r.t_back - 10.0).abs() < 1e-12);
        assert!((r.s_front - 8.0).abs() < 1e-12 && (r.s_back - 2.0).abs() < 1e-12);
        let ray = cam.pixel_ray(r.thick_vertex[0], r.thick_vertex[1]);
        match clip_ray_tet(&ray, &p, &s) {
            None => dropped += 1,
            Some(g) => assert!((g.length() - r.thickness).abs() < 1e-12),
        }
    }
    // The shared-face tie-break gives the in-plane ray to exactly one of the two sides.
    assert_eq!(dropped, 1);
}
