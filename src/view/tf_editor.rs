//! The transfer-function editor: τ control points dragged on a plot over the histogram
//! of the mesh's scalars, colours picked per point, files loaded and saved. Every edit
//! yields a new [`TransferFunction`]; the render thread then rebuilds only the 1-D TF
//! table (and, for pre-integration, the 3-D table), never pass 1 or the Ψ table.

use super::tf_file::{self, TfFormat};
use crate::{TetMesh, TfPoint, TransferFunction};
use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};

/// Bins of the scalar histogram.
pub const HISTOGRAM_BINS: usize = 128;
const POINT_RADIUS: f32 = 5.0;

/// Counts of the mesh's per-vertex scalars in `bins` equal bins over `range` (values
/// outside it are clamped into the end bins).
pub fn histogram(scalars: &[f32], range: (f64, f64), bins: usize) -> Vec<u32> {
    let mut h = vec![0u32; bins.max(1)];
    let width = range.1 - range.0;
    for &s in scalars {
        let t = if width > 0.0 {
            (s as f64 - range.0) / width
        } else {
            0.0
        };
        let i = ((t * h.len() as f64).floor().max(0.0) as usize).min(h.len() - 1);
        h[i] += 1;
    }
    h
}

pub struct TfEditor {
    points: Vec<TfPoint>,
    selected: Option<usize>,
    histogram: Vec<u32>,
    /// The plot's x range: the mesh's scalar range widened to the TF's points.
    scalar_range: (f64, f64),
    mesh_range: (f64, f64),
    /// Top of the τ axis.
    tau_max: f64,
    /// World units per opacity unit for ParaView presets (load and save).
    pub unit_distance: f64,
    /// `--unit-distance` as given: without it built-ins use diagonal / 4, as in
    /// `ptkit render` (`cli::common::TfArgs`).
    explicit_unit_distance: Option<f64>,
    bounds: ([f64; 3], [f64; 3]),
    pub path: String,
    pub status: String,
}

impl TfEditor {
    pub fn new(
        mesh: &TetMesh,
        tf: &TransferFunction,
        explicit_unit_distance: Option<f64>,
    ) -> TfEditor {
        let mesh_range = mesh.scalar_range();
        let mut e = TfEditor {
            points: tf.points().to_vec(),
            selected: None,
            histogram: histogram(&mesh.scalars, mesh_range, HISTOGRAM_BINS),
            scalar_range: mesh_range,
            mesh_range,
            tau_max: 1.0,
            unit_distance: explicit_unit_distance.unwrap_or(1.0),
            explicit_unit_distance,
            bounds: mesh.bounds(),
            path: "tf.json".into(),
            status: String::new(),
        };
        e.fit_axes();
        e
    }

    /// Loads a TF spec with the rules of `ptkit render --tf` for this mesh.
    pub fn load_spec(&self, spec: &str) -> Result<TransferFunction, crate::tf_io::TfError> {
        let d = match self.explicit_unit_distance {
            Some(d) => d,
            None if spec.starts_with("builtin:") => {
                crate::tf_io::default_unit_distance(self.bounds)
            }
            None => 1.0,
        };
        crate::tf_io::load_tf(spec, self.mesh_range, d)
    }

    pub fn tf(&self) -> super::Result<TransferFunction> {
        Ok(TransferFunction::new(self.points.clone())?)
    }

    /// Replaces the TF (script `tf-load`, the Load button).
    pub fn set_tf(&mut self, tf: &TransferFunction) {
        self.points = tf.points().to_vec();
        self.selected = None;
        self.fit_axes();
    }

    /// Sets point `i` (script `tf-point`), refusing an edit that breaks the TF's rules.
    pub fn set_point(&mut self, i: usize, p: TfPoint) -> super::Result<()> {
        let mut pts = self.points.clone();
        if i < pts.len() {
            pts[i] = p;
        } else if i == pts.len() {
            pts.push(p);
        } else {
            return Err(super::ViewError::NoSuchPoint {
                index: i,
                points: pts.len(),
            });
        }
        TransferFunction::new(pts.clone())
            .map_err(|cause| super::ViewError::BadPoint { index: i, cause })?;
        self.points = pts;
        self.fit_axes();
        Ok(())
    }

    fn fit_axes(&mut self) {
        let (mut lo, mut hi) = self.mesh_range;
        for p in &self.points {
            lo = lo.min(p.s);
            hi = hi.max(p.s);
        }
        if hi <= lo {
            hi = lo + 1.0;
        }
        self.scalar_range = (lo, hi);
        let tmax = self.points.iter().map(|p| p.tau).fold(0.0, f64::max);
        self.tau_max = if tmax > 0.0 { tmax * 1.25 } else { 1.0 };
    }

    /// Draws the editor; true when the TF changed.
    pub fn ui(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = self.plot(ui);
        let (s0, s1) = self.scalar_range;
        ui.label(format!(
            "s from {s0:.4} to {s1:.4}, τ axis 0..{:.4} per unit; histogram: log counts of {} vertex scalars",
            self.tau_max,
            self.histogram.iter().map(|&c| c as u64).sum::<u64>()
        ));
        ui.small("drag points; double-click adds one");
        changed |= self.point_controls(ui);
        changed |= self.file_controls(ui);
        if !self.status.is_empty() {
            ui.small(&self.status);
        }
        if changed && self.tf().is_err() {
            // A drag can only produce valid points; anything else is refused here.
            self.status = "edit refused: the TF would be invalid".into();
        }
        changed
    }

    /// The plot: histogram, τ polyline, draggable points, double-click to add one;
    /// true when the points changed.
    fn plot(&mut self, ui: &mut egui::Ui) -> bool {
        let width = ui.available_width();
        let (resp, painter) = ui.allocate_painter(Vec2::new(width, 150.0), Sense::click());
        let ax = Axes {
            rect: resp.rect,
            s: self.scalar_range,
            tau_max: self.tau_max,
        };
        painter.rect_filled(ax.rect, 0.0, Color32::from_gray(24));
        self.paint_histogram(&painter, &ax);
        for w in self.points.windows(2) {
            painter.line_segment(
                [
                    Pos2::new(ax.x_of(w[0].s), ax.y_of(w[0].tau)),
                    Pos2::new(ax.x_of(w[1].s), ax.y_of(w[1].tau)),
                ],
                Stroke::new(2.0, colour(w[1].k)),
            );
        }
        let drag = self.points_ui(ui, &painter, &resp, &ax);
        if let Some((i, pos)) = drag {
            self.drag_point(i, ax.rect.clamp(pos), &ax);
            true
        } else if resp.double_clicked() {
            // Double click on the plot: a new point there, coloured by the current TF.
            resp.interact_pointer_pos()
                .is_some_and(|pos| self.add_point(pos, &ax))
        } else {
            false
        }
    }

    /// Histogram (log counts) behind, over the mesh's scalar range.
    fn paint_histogram(&self, painter: &egui::Painter, ax: &Axes) {
        let rect = ax.rect;
        let hmax = self.histogram.iter().copied().max().unwrap_or(0).max(1) as f32;
        let n = self.histogram.len() as f64;
        let (m0, m1) = self.mesh_range;
        for (i, &c) in self.histogram.iter().enumerate() {
            if c == 0 {
                continue;
            }
            let a = ax.x_of(m0 + (m1 - m0) * i as f64 / n);
            let b = ax.x_of(m0 + (m1 - m0) * (i + 1) as f64 / n);
            let h = (1.0 + c as f32).ln() / (1.0 + hmax).ln() * rect.height();
            painter.rect_filled(
                Rect::from_min_max(
                    Pos2::new(a, rect.bottom() - h),
                    Pos2::new(b.max(a + 1.0), rect.bottom()),
                ),
                0.0,
                Color32::from_gray(70),
            );
        }
    }

    /// Draws the points and takes their clicks; the point being dragged, and where to.
    fn points_ui(
        &mut self,
        ui: &egui::Ui,
        painter: &egui::Painter,
        resp: &egui::Response,
        ax: &Axes,
    ) -> Option<(usize, Pos2)> {
        let mut drag = None;
        for (i, p) in self.points.iter().enumerate() {
            let centre = Pos2::new(ax.x_of(p.s), ax.y_of(p.tau.min(ax.tau_max)));
            let id = resp.id.with(("tf point", i));
            let r = ui.interact(
                Rect::from_center_size(centre, Vec2::splat(4.0 * POINT_RADIUS)),
                id,
                Sense::click_and_drag(),
            );
            if r.clicked() || r.drag_started() {
                self.selected = Some(i);
            }
            if r.dragged() {
                if let Some(pos) = r.interact_pointer_pos() {
                    drag = Some((i, pos));
                }
            }
            let stroke = if self.selected == Some(i) {
                Color32::WHITE
            } else {
                Color32::from_gray(140)
            };
            painter.circle_filled(centre, POINT_RADIUS, colour(p.k));
            painter.circle_stroke(centre, POINT_RADIUS, Stroke::new(1.5, stroke));
        }
        drag
    }

    fn drag_point(&mut self, i: usize, pos: Pos2, ax: &Axes) {
        let (s0, s1) = ax.s;
        let mut s = ax.s_at(pos.x);
        // Keep the scalars strictly increasing: a point cannot pass its neighbours.
        let span = (s1 - s0) * 1e-6;
        if i > 0 {
            s = s.max(self.points[i - 1].s + span);
        }
        if i + 1 < self.points.len() {
            s = s.min(self.points[i + 1].s - span);
        }
        self.points[i].s = s;
        self.points[i].tau = ax.tau_at(pos.y).max(0.0);
    }

    /// A new point at `pos`, coloured by the current TF; false where one exists at
    /// that scalar or the TF is invalid.
    fn add_point(&mut self, pos: Pos2, ax: &Axes) -> bool {
        let s = ax.s_at(pos.x);
        let Ok(tf) = self.tf() else {
            return false;
        };
        let (k, _) = tf.eval(s);
        let at = self.points.partition_point(|p| p.s < s);
        if self.points.get(at).is_some_and(|p| p.s == s) {
            return false;
        }
        self.points.insert(
            at,
            TfPoint {
                s,
                k,
                tau: ax.tau_at(pos.y).max(0.0),
            },
        );
        self.selected = Some(at);
        true
    }

    /// Colour, τ and delete for the selected point.
    fn point_controls(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        let tau_max = self.tau_max;
        if let Some(i) = self.selected.filter(|&i| i < self.points.len()) {
            ui.horizontal(|ui| {
                ui.label(format!("point {i}"));
                let p = &mut self.points[i];
                let mut rgb = [p.k[0] as f32, p.k[1] as f32, p.k[2] as f32];
                if ui.color_edit_button_rgb(&mut rgb).changed() {
                    p.k = [rgb[0] as f64, rgb[1] as f64, rgb[2] as f64];
                    changed = true;
                }
                ui.label("τ");
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut p.tau)
                            .speed(tau_max * 0.005)
                            .range(0.0..=f64::MAX),
                    )
                    .changed();
                if ui.button("delete").clicked() && self.points.len() > 1 {
                    self.points.remove(i);
                    self.selected = None;
                    changed = true;
                }
            });
        }
        changed
    }

    /// The file field with load, save and save-as-ParaView.
    fn file_controls(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        ui.horizontal(|ui| {
            ui.label("file");
            ui.text_edit_singleline(&mut self.path);
        });
        ui.horizontal(|ui| {
            if ui.button("load").clicked() {
                match self.load_spec(&self.path) {
                    Ok(tf) => {
                        self.set_tf(&tf);
                        self.status = format!("loaded {}", self.path);
                        changed = true;
                    }
                    Err(e) => self.status = format!("{e:#}"),
                }
            }
            for (label, format) in [
                ("save", TfFormat::Ptkit),
                ("save ParaView", TfFormat::ParaView),
            ] {
                if ui.button(label).clicked() {
                    self.status = match self.tf().and_then(|tf| {
                        tf_file::save(
                            std::path::Path::new(&self.path),
                            &tf,
                            format,
                            self.unit_distance,
                        )
                    }) {
                        Ok(()) => format!("saved {}", self.path),
                        Err(e) => format!("{e:#}"),
                    };
                }
            }
        });
        changed
    }
}

/// The plot's mapping between (scalar, τ) and screen points.
struct Axes {
    rect: Rect,
    /// The scalar axis, left to right.
    s: (f64, f64),
    /// τ at the top (0 at the bottom).
    tau_max: f64,
}

impl Axes {
    fn x_of(&self, s: f64) -> f32 {
        let (s0, s1) = self.s;
        self.rect.left() + ((s - s0) / (s1 - s0)) as f32 * self.rect.width()
    }
    fn s_at(&self, x: f32) -> f64 {
        let (s0, s1) = self.s;
        s0 + ((x - self.rect.left()) / self.rect.width()) as f64 * (s1 - s0)
    }
    fn y_of(&self, t: f64) -> f32 {
        self.rect.bottom() - (t / self.tau_max) as f32 * self.rect.height()
    }
    fn tau_at(&self, y: f32) -> f64 {
        ((self.rect.bottom() - y) / self.rect.height()) as f64 * self.tau_max
    }
}

/// A TF colour k as the sRGB colour the plot draws it in.
fn colour(k: [f64; 3]) -> Color32 {
    let c = |v: f64| (crate::image_io::srgb_encode(v.clamp(0.0, 1.0) as f32) * 255.0).round() as u8;
    Color32::from_rgb(c(k[0]), c(k[1]), c(k[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_as_ptkit_render_loads_them() {
        let mesh = crate::io::read_mesh("builtin:tet", &Default::default())
            .expect("built-in tet")
            .mesh;
        let tf = crate::tf_io::default_tf(mesh.scalar_range(), mesh.bounds()).expect("default TF");
        let d = crate::tf_io::default_unit_distance(mesh.bounds());
        assert!((d - 3f64.sqrt() / 4.0).abs() < 1e-12, "{d}");
        let implicit = TfEditor::new(&mesh, &tf, None);
        let want = crate::tf_io::load_tf("builtin:peaks", mesh.scalar_range(), d).expect("peaks");
        assert_eq!(implicit.load_spec("builtin:peaks").expect("load"), want);
        let explicit = TfEditor::new(&mesh, &tf, Some(2.0));
        let want = crate::tf_io::load_tf("builtin:peaks", mesh.scalar_range(), 2.0).expect("peaks");
        assert_eq!(explicit.load_spec("builtin:peaks").expect("load"), want);
    }

    #[test]
    fn histogram_counts_every_scalar_once() {
        let h = histogram(&[0.0, 0.49, 0.5, 1.0, 1.0, -3.0], (0.0, 1.0), 2);
        assert_eq!(h, vec![3, 3]);
        assert_eq!(histogram(&[2.0, 2.0], (2.0, 2.0), 4), vec![2, 0, 0, 0]);
    }
}
