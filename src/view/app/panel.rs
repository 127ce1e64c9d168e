//! The egui side of the window: the control panel, the image with its heat map, and
//! the mouse on the image (orbit, pan, zoom, hover).

use super::super::oracle_worker::{Level, OracleResult};
use super::{rgb_texture_image, App, MOVING_GRACE, PANEL_WIDTH};
use crate::order::Order;
use crate::Method;
use egui::{Color32, Pos2, Rect, Sense, Vec2};
use std::sync::Arc;
use std::time::Instant;

impl App {
    /// The oracle result for the frame on screen, if there is one.
    pub(super) fn current_oracle(&self) -> Option<&Arc<OracleResult>> {
        let serial = self.render.shown.as_ref()?.request.serial;
        self.oracle.for_serial(serial)
    }

    pub(super) fn update_heat_texture(&mut self) {
        let Some(level) = self.panel.heatmap else {
            return;
        };
        let Some(r) = self.current_oracle().cloned() else {
            return;
        };
        if self
            .panel
            .heat_texture
            .as_ref()
            .is_some_and(|(_, l, s)| *l == level && *s == r.serial)
        {
            return;
        }
        let rgb = crate::compare::heat_map(&r.level(level).map, 0.0);
        let img = rgb_texture_image(&rgb);
        let tex = self
            .egui_ctx
            .load_texture("heat map", img, egui::TextureOptions::NEAREST);
        self.panel.heat_texture = Some((tex, level, r.serial));
        self.script.changed();
    }

    pub(super) fn heat_visible(&self) -> bool {
        match (
            self.panel.heatmap,
            self.current_oracle(),
            &self.panel.heat_texture,
        ) {
            (Some(l), Some(r), Some((_, tl, ts))) => *tl == l && *ts == r.serial,
            _ => false,
        }
    }

    pub(super) fn ui(&mut self, ui: &mut egui::Ui) {
        let ppp = ui.ctx().pixels_per_point();
        egui::Panel::left("controls")
            .exact_size(PANEL_WIDTH)
            .resizable(false)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::CentralPanel::no_frame().show(ui, |ui| self.image_panel(ui, ppp));
        let keys_free = !ui.ctx().egui_wants_keyboard_input();
        if keys_free && ui.input(|i| i.key_pressed(egui::Key::O)) {
            self.start_oracle();
            self.panel.heatmap = Some(self.panel.heatmap.unwrap_or(Level::L2));
        }
        if keys_free && ui.input(|i| i.key_pressed(egui::Key::H)) {
            self.panel.heatmap = match self.panel.heatmap {
                None => Some(Level::L2),
                Some(_) => None,
            };
        }
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        self.settings_controls(ui);
        ui.separator();
        self.frame_info(ui);
        ui.separator();
        self.oracle_controls(ui);
        ui.separator();
        ui.label("transfer function");
        let _ = self.editor.ui(ui);
        if !self.panel.message.is_empty() {
            ui.separator();
            ui.colored_label(Color32::LIGHT_RED, &self.panel.message);
        }
    }

    /// The mesh, the adapter, the method, both orders and the camera.
    fn settings_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("ptkit view");
        ui.label(format!("{} — {} tets", self.source, self.mesh.num_tets()));
        ui.small(format!("GPU: {}", self.gpu_adapter));
        if let Some(d) = &self.display {
            ui.small(format!("display: {}", d.summary));
        }
        ui.separator();
        egui::ComboBox::from_label("method")
            .selected_text(self.method.name())
            .show_ui(ui, |ui| {
                for m in Method::GPU {
                    ui.selectable_value(&mut self.method, m, m.name());
                }
            });
        for (label, order) in [
            ("order when still", &mut self.still_order),
            ("order while moving", &mut self.moving_order),
        ] {
            egui::ComboBox::from_label(label)
                .selected_text(order.name())
                .show_ui(ui, |ui| {
                    for o in Order::ALL {
                        ui.selectable_value(order, o, o.name());
                    }
                });
        }
        ui.horizontal(|ui| {
            ui.label(format!(
                "az {:.1}°  el {:.1}°  zoom {:.2}",
                self.orbit.azimuth, self.orbit.elevation, self.orbit.zoom
            ));
            if ui.button("reset view").clicked() {
                self.orbit = self.home;
            }
        });
    }

    /// The frame on screen: its time per stage, tets/s, time between frames.
    fn frame_info(&self, ui: &mut egui::Ui) {
        match &self.render.shown {
            Some(f) => {
                let t = f.times;
                ui.label(format!(
                    "frame {}: {:.1} ms, {:.0} tets/s ({}, {})",
                    f.request.serial,
                    1e3 * t.total,
                    f.tets as f64 / t.total.max(1e-9),
                    f.request.order.name(),
                    f.request.method.name()
                ));
                ui.small(format!(
                    "sort {:.1} ms, pass 1 {}, tables {:.1} ms, pass 2 {:.1} ms, read-back {:.1} ms",
                    1e3 * t.sort,
                    if t.pass1_reused {
                        "reused".to_string()
                    } else {
                        format!("{:.1} ms", 1e3 * t.pass1)
                    },
                    1e3 * t.tables,
                    1e3 * t.pass2,
                    1e3 * t.readback
                ));
                if let Some(dt) = self.render.fps_interval {
                    ui.small(format!("between frames: {:.1} ms", 1e3 * dt));
                }
            }
            None => {
                ui.label("rendering the first frame…");
            }
        }
        if self.render.in_flight {
            ui.small("rendering…");
        }
    }

    /// The oracle button, the heat-map choice, the oracle's errors at the worst and the
    /// hovered pixel (or the GPU's value there).
    fn oracle_controls(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if ui.button("oracle (O)").clicked() {
                self.start_oracle();
                self.panel.heatmap = Some(self.panel.heatmap.unwrap_or(Level::L2));
            }
            ui.selectable_value(&mut self.panel.heatmap, None, "image");
            for l in Level::ALL {
                ui.selectable_value(&mut self.panel.heatmap, Some(l), &l.name()[..2]);
            }
        });
        if let Some(job) = &self.oracle.job {
            ui.add(egui::ProgressBar::new(job.progress.fraction()).text("oracle: 3 ray casts"));
        }
        if let Some(level) = self.panel.heatmap {
            ui.add(
                egui::Slider::new(&mut self.panel.heat_alpha, 0.0..=1.0).text("heat map opacity"),
            );
            if let Some(r) = self.current_oracle().cloned() {
                let e = r.level(level);
                let scale = crate::compare::effective_scale(&e.map, 0.0);
                ui.label(format!(
                    "{}: max-abs {:.3e} (heat map scale), oracle {:.1} s",
                    level.name(),
                    scale,
                    r.seconds
                ));
                let (a, b) = r.pair(level);
                if let Some((x, y, v)) = e.worst {
                    ui.small(format!(
                        "worst ({x}, {y}): {v:.3e}\n  {:?}\n  {:?}",
                        a.get(x, y),
                        b.get(x, y)
                    ));
                }
                if let Some((x, y)) = self.panel.hover {
                    if x < a.width && y < a.height {
                        ui.small(format!(
                            "hover ({x}, {y}): {:.3e}\n  {:?}\n  {:?}",
                            e.map.values[(y * a.width + x) as usize],
                            a.get(x, y),
                            b.get(x, y)
                        ));
                    }
                }
            } else if self.oracle.job.is_none() {
                ui.small("press O to run the oracle for this view");
            }
        } else if let (Some((x, y)), Some(f)) = (self.panel.hover, &self.render.shown) {
            if x < f.image.width && y < f.image.height {
                ui.small(format!("({x}, {y}) GPU RGBA {:?}", f.image.get(x, y)));
            }
        }
    }

    fn image_panel(&mut self, ui: &mut egui::Ui, ppp: f32) {
        let avail = ui.available_rect_before_wrap();
        self.panel.size = (
            ((avail.width() * ppp).floor() as u32).max(1),
            ((avail.height() * ppp).floor() as u32).max(1),
        );
        let (w, h) = match &self.render.shown {
            Some(f) => (f.image.width, f.image.height),
            None => self.image_size(),
        };
        // Whole window pixels, so that each image pixel is one screen pixel.
        let min = Pos2::new(
            (avail.min.x * ppp).ceil() / ppp,
            (avail.min.y * ppp).ceil() / ppp,
        );
        let rect = Rect::from_min_size(min, Vec2::new(w as f32 / ppp, h as f32 / ppp));
        let resp = ui.allocate_rect(rect, Sense::click_and_drag());
        self.paint_image(ui, rect, ppp);
        self.panel.image_rect_px = Some([
            (rect.min.x * ppp).round() as u32,
            (rect.min.y * ppp).round() as u32,
            w,
            h,
        ]);
        self.panel.hover = resp.hover_pos().map(|p| {
            let q = (p - rect.min) * ppp;
            (q.x.max(0.0) as u32, q.y.max(0.0) as u32)
        });
        self.pointer(ui, &resp, ppp);
    }

    /// The frame, and over it the heat map with a ring at its worst pixel.
    fn paint_image(&self, ui: &egui::Ui, rect: Rect, ppp: f32) {
        let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
        if let Some(t) = &self.panel.texture {
            ui.painter().image(t.id(), rect, uv, Color32::WHITE);
        }
        if self.heat_visible() {
            if let Some((t, _, _)) = &self.panel.heat_texture {
                let a = (self.panel.heat_alpha.clamp(0.0, 1.0) * 255.0).round() as u8;
                ui.painter()
                    .image(t.id(), rect, uv, Color32::from_white_alpha(a));
            }
            if let (Some(level), Some(r)) = (self.panel.heatmap, self.current_oracle()) {
                if let Some((x, y, _)) = r.level(level).worst {
                    let c = rect.min + Vec2::new((x as f32 + 0.5) / ppp, (y as f32 + 0.5) / ppp);
                    ui.painter().circle_stroke(
                        c,
                        6.0,
                        egui::Stroke::new(1.5, Color32::from_rgb(0, 255, 255)),
                    );
                }
            }
        }
    }

    /// Drag to orbit (primary) or pan (secondary, middle), scroll to zoom.
    fn pointer(&mut self, ui: &egui::Ui, resp: &egui::Response, ppp: f32) {
        let mut moved = false;
        let d = resp.drag_delta() * ppp;
        if resp.dragged_by(egui::PointerButton::Primary) && d != Vec2::ZERO {
            self.orbit.orbit(d.x as f64, d.y as f64);
            moved = true;
        } else if (resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle))
            && d != Vec2::ZERO
        {
            let (iw, ih) = self.image_size();
            self.orbit.pan_pixels(d.x as f64, d.y as f64, iw, ih);
            moved = true;
        }
        if resp.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.orbit.zoom_notches(scroll as f64 / 50.0);
                moved = true;
            }
        }
        if moved {
            self.panel.moving_until = Some(Instant::now() + MOVING_GRACE);
        }
    }
}
