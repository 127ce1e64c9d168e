//! Which pixel centres a projected fan reaches: inside a polygon, or within a distance
//! of an edge (the coverage term's pixels, docs/tolerances.md "Coverage").

use crate::reference::Camera;
use glam::DVec2;

/// Calls `hit(pixel index)` for every pixel whose centre lies inside the convex polygon
/// `poly` or within `delta` of it, inside the image.
pub(super) fn pixels_inside(poly: &[DVec2], delta: f64, cam: &Camera, mut hit: impl FnMut(u32)) {
    if poly.is_empty() || !poly.iter().all(|p| p.is_finite()) {
        return;
    }
    let (lo, hi) = poly
        .iter()
        .fold((poly[0], poly[0]), |(a, b), p| (a.min(*p), b.max(*p)));
    let x0 = ((lo.x - delta - 0.5).ceil() as i64).max(0);
    let y0 = ((lo.y - delta - 0.5).ceil() as i64).max(0);
    let x1 = ((hi.x + delta - 0.5).floor() as i64).min(cam.width as i64 - 1);
    let y1 = ((hi.y + delta - 0.5).floor() as i64).min(cam.height as i64 - 1);
    let n = poly.len();
    let area: f64 = (0..n).map(|i| poly[i].perp_dot(poly[(i + 1) % n])).sum();
    for y in y0..=y1 {
        for x in x0..=x1 {
            let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let inside = n >= 3
                && (0..n).all(|i| {
                    let (a, b) = (poly[i], poly[(i + 1) % n]);
                    (b - a).perp_dot(c - a) * area.signum() >= 0.0
                });
            let near = (0..n).any(|i| segment_distance(c, poly[i], poly[(i + 1) % n]) <= delta);
            if inside || near {
                hit((y * cam.width as i64 + x) as u32);
            }
        }
    }
}

/// The centre of pixel `pix` (row-major index), in pixels.
pub(super) fn pixel_centre(cam: &Camera, pix: u32) -> DVec2 {
    DVec2::new(
        (pix % cam.width) as f64 + 0.5,
        (pix / cam.width) as f64 + 0.5,
    )
}

/// Distance from point `c` to segment ab.
pub(super) fn segment_distance(c: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((c - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + t * ab - c).length()
}

/// Calls `hit(pixel index)` for every pixel whose centre lies within `delta` of segment
/// ab, inside the image.
pub(super) fn pixels_near(a: DVec2, b: DVec2, delta: f64, cam: &Camera, mut hit: impl FnMut(u32)) {
    let (w, h) = (cam.width as i64, cam.height as i64);
    if !(a.is_finite() && b.is_finite()) {
        return;
    }
    let d = b - a;
    // Walk the major axis: below half a pixel, each column (row) centre has at most
    // two row (column) centres within delta of the segment, the two around it.
    let major_x = d.x.abs() >= d.y.abs();
    let (lo, hi) = if major_x {
        (a.x.min(b.x), a.x.max(b.x))
    } else {
        (a.y.min(b.y), a.y.max(b.y))
    };
    let limit = if major_x { w } else { h };
    let first = ((lo - delta - 0.5).ceil() as i64).max(0);
    let last = ((hi + delta - 0.5).floor() as i64).min(limit - 1);
    // The minor coordinate of the segment's point at major coordinate c, clamped to
    // the segment's ends.
    let minor_at = |c: f64| {
        let t = if major_x {
            if d.x != 0.0 {
                ((c - a.x) / d.x).clamp(0.0, 1.0)
            } else {
                0.0
            }
        } else if d.y != 0.0 {
            ((c - a.y) / d.y).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let on = a + t * d;
        if major_x {
            on.y
        } else {
            on.x
        }
    };
    for i in first..=last {
        let centre = i as f64 + 0.5;
        // Minor coordinate on the segment's line at this centre (clamped to the
        // segment), then the nearest centres on either side of it.
        let minor = minor_at(centre);
        // Below half a pixel only the two centres around the line can be within delta;
        // a wider delta (a far-off corner's rounding) takes the minor coordinate's range
        // over the major-axis window ±delta and tests every centre in it.
        let (j0, j1) = if delta < 0.5 {
            let j0 = (minor - 0.5).floor() as i64;
            (j0, j0 + 1)
        } else {
            let (m0, m1) = (minor_at(centre - delta), minor_at(centre + delta));
            let (lo, hi) = (m0.min(m1).min(minor), m0.max(m1).max(minor));
            (
                ((lo - delta - 0.5).floor() as i64).max(-1),
                ((hi + delta - 0.5).ceil() as i64).min(if major_x { h } else { w }),
            )
        };
        for j in j0..=j1 {
            let (px, py) = if major_x { (i, j) } else { (j, i) };
            if px < 0 || py < 0 || px >= w || py >= h {
                continue;
            }
            let c = DVec2::new(px as f64 + 0.5, py as f64 + 0.5);
            if segment_distance(c, a, b) <= delta {
                hit((py * w + px) as u32);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_near_finds_exactly_the_centres_within_delta() {
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            16,
            16,
            crate::reference::Projection::Orthographic { half_height: 8.0 },
        );
        for (a, b) in [
            (DVec2::new(0.3, 2.5), DVec2::new(12.7, 2.5)),
            (DVec2::new(3.5, 0.2), DVec2::new(3.5, 9.0)),
            (DVec2::new(0.5, 0.5), DVec2::new(10.5, 5.5)),
            (DVec2::new(7.1, 1.0), DVec2::new(2.0, 14.2)),
        ] {
            for delta in [0.01, 0.49, 0.5, 1.7, 3.2] {
                let mut found = Vec::new();
                pixels_near(a, b, delta, &cam, |p| found.push(p));
                found.sort();
                let mut brute = Vec::new();
                for y in 0..16u32 {
                    for x in 0..16u32 {
                        let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                        if segment_distance(c, a, b) <= delta {
                            brute.push(y * 16 + x);
                        }
                    }
                }
                found.dedup();
                assert_eq!(found, brute, "{a:?} {b:?} delta {delta}");
            }
        }
    }
}
