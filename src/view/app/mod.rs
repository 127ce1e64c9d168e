//! The window thread: winit events, the egui controls, the request/response loop with
//! the render thread, the oracle job and the script runner.

use super::camera::OrbitCamera;
use super::display::Display;
use super::oracle_worker::{self, Level, OracleResult, Progress};
use super::render_worker::{self, Frame, FrameTimes, RenderEvent, RenderRequest};
use super::script::{Line, Step};
use super::tf_editor::TfEditor;
use super::{NoDisplay, ViewOptions};
use crate::order::Order;
use crate::{Method, TetMesh};
use egui::{Color32, Pos2, Rect, Sense, Vec2};
use std::collections::VecDeque;
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::window::WindowId;

/// Width of the control panel in points.
const PANEL_WIDTH: f32 = 360.0;
/// The camera counts as moving this long after the last drag or scroll.
const MOVING_GRACE: Duration = Duration::from_millis(300);
/// Presents of an unchanged image before a scripted screenshot (the swap chain holds
/// up to three images; after three presents of the same content every one shows it).
const STABLE_PRESENTS: u32 = 3;

/// Wakes the window from the worker threads.
#[derive(Debug, Clone, Copy)]
enum Wake {
    Render,
    Oracle,
}

struct OracleJob {
    serial: u64,
    progress: Arc<Progress>,
    rx: Receiver<anyhow::Result<OracleResult>>,
}

/// A scripted `frames N` run: rotate, wait for the frame, repeat.
struct TimingRun {
    remaining: usize,
    /// Rotate between frames (moving order); otherwise edit the TF (camera still).
    rotate: bool,
    degrees: f64,
    sent_at: Option<Instant>,
    frame_s: Vec<f64>,
    worker: Vec<FrameTimes>,
}

struct App {
    mesh: Arc<TetMesh>,
    source: String,
    tf_texels: usize,
    method: Method,
    still_order: Order,
    moving_order: Order,
    fixed_size: Option<(u32, u32)>,
    orbit: OrbitCamera,
    home: OrbitCamera,
    editor: TfEditor,
    gpu_adapter: String,
    display: Option<Display>,
    egui_ctx: egui::Context,
    egui_state: Option<egui_winit::State>,
    req_tx: Sender<RenderRequest>,
    ev_rx: Receiver<RenderEvent>,
    proxy: EventLoopProxy<Wake>,
    next_serial: u64,
    sent: Option<RenderRequest>,
    in_flight: bool,
    shown: Option<Arc<Frame>>,
    texture: Option<egui::TextureHandle>,
    heat_texture: Option<(egui::TextureHandle, Level, u64)>,
    /// Image size the panel offers (physical pixels).
    panel_size: (u32, u32),
    /// Where the image was last drawn, in window pixels: x, y, w, h.
    image_rect_px: Option<[u32; 4]>,
    moving_until: Option<Instant>,
    oracle: Option<OracleJob>,
    oracle_result: Option<Arc<OracleResult>>,
    heatmap: Option<Level>,
    heat_alpha: f32,
    hover: Option<(u32, u32)>,
    message: String,
    script: VecDeque<Line>,
    scripted: bool,
    presents_since_change: u32,
    timing: Option<TimingRun>,
    last_frame_at: Option<Instant>,
    fps_interval: Option<f64>,
    fatal: Option<anyhow::Error>,
}

pub fn run(opts: ViewOptions) -> anyhow::Result<()> {
    let event_loop = EventLoop::<Wake>::with_user_event()
        .build()
        .map_err(|e| NoDisplay {
            detail: without_source_location(&e.to_string()),
        })?;
    let ctx = crate::gpu::GpuContext::new()?;
    let gpu_adapter = ctx.adapter.to_string();
    let mesh = Arc::new(opts.mesh);
    let (req_tx, req_rx) = mpsc::channel();
    let (ev_tx, ev_rx) = mpsc::channel();
    let proxy = event_loop.create_proxy();
    let wake = proxy.clone();
    let m = mesh.clone();
    std::thread::Builder::new()
        .name("ptkit-view-render".into())
        .spawn(move || {
            render_worker::run(ctx, m, req_rx, ev_tx, move || {
                let _ = wake.send_event(Wake::Render);
            })
        })?;
    let bounds = mesh.bounds();
    let mut orbit = OrbitCamera::new(bounds, opts.perspective);
    orbit.azimuth = opts.azimuth;
    orbit.elevation = opts.elevation;
    orbit.zoom = opts.zoom;
    let editor = TfEditor::new(&mesh, &opts.tf, opts.unit_distance);
    let scripted = opts.script.is_some();
    let mut app = App {
        source: opts.source,
        tf_texels: opts.tf_texels,
        method: opts.method,
        still_order: opts.still_order,
        moving_order: opts.moving_order,
        fixed_size: opts.size,
        orbit,
        home: orbit,
        editor,
        gpu_adapter,
        display: None,
        egui_ctx: egui::Context::default(),
        egui_state: None,
        req_tx,
        ev_rx,
        proxy,
        next_serial: 1,
        sent: None,
        in_flight: false,
        shown: None,
        texture: None,
        heat_texture: None,
        panel_size: opts.size.unwrap_or((512, 512)),
        image_rect_px: None,
        moving_until: None,
        oracle: None,
        oracle_result: None,
        heatmap: None,
        heat_alpha: 1.0,
        hover: None,
        message: String::new(),
        script: opts.script.unwrap_or_default().into(),
        scripted,
        presents_since_change: 0,
        timing: None,
        last_frame_at: None,
        fps_interval: None,
        fatal: None,
        mesh,
    };
    event_loop.run_app(&mut app)?;
    match app.fatal.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// winit's OS errors read "os error at FILE.rs:LINE: message"; users need the message.
fn without_source_location(text: &str) -> String {
    let msg = text
        .find(".rs:")
        .and_then(|i| text[i..].find(": ").map(|j| &text[i + j + 2..]))
        .unwrap_or(text);
    msg.trim_end_matches('.').to_string()
}

fn rgb_texture_image(rgb: &image::RgbImage) -> egui::ColorImage {
    egui::ColorImage::from_rgb([rgb.width() as usize, rgb.height() as usize], rgb.as_raw())
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.fatal = Some(e);
        event_loop.exit();
    }

    fn image_size(&self) -> (u32, u32) {
        self.fixed_size.unwrap_or(self.panel_size)
    }

    fn moving(&self) -> bool {
        self.timing.as_ref().is_some_and(|t| t.rotate)
            || self.moving_until.is_some_and(|t| Instant::now() < t)
    }

    /// The request the current state asks for (`None` while the TF is invalid).
    fn desired(&self) -> Option<RenderRequest> {
        let (w, h) = self.image_size();
        Some(RenderRequest {
            serial: 0,
            camera: self.orbit.camera(w, h),
            tf: self.editor.tf().ok()?,
            method: self.method,
            order: if self.moving() {
                self.moving_order
            } else {
                self.still_order
            },
            tf_texels: self.tf_texels,
        })
    }

    fn same_request(a: &RenderRequest, b: &RenderRequest) -> bool {
        a.camera == b.camera
            && a.tf == b.tf
            && a.method == b.method
            && a.order == b.order
            && a.tf_texels == b.tf_texels
    }

    fn up_to_date(&self) -> bool {
        match (self.desired(), &self.sent) {
            (Some(d), Some(s)) => Self::same_request(&d, s),
            _ => false,
        }
    }

    fn send_if_needed(&mut self) {
        if self.in_flight {
            return;
        }
        let Some(mut d) = self.desired() else { return };
        if self
            .sent
            .as_ref()
            .is_some_and(|s| Self::same_request(&d, s))
        {
            return;
        }
        d.serial = self.next_serial;
        self.next_serial += 1;
        if self.req_tx.send(d.clone()).is_ok() {
            self.in_flight = true;
            if let Some(t) = &mut self.timing {
                t.sent_at = Some(Instant::now());
            }
            self.sent = Some(d);
        }
    }

    fn receive(&mut self, event_loop: &ActiveEventLoop) {
        while let Ok(ev) = self.ev_rx.try_recv() {
            self.in_flight = false;
            match ev {
                RenderEvent::Frame(f) => {
                    let now = Instant::now();
                    if let Some(prev) = self.last_frame_at {
                        self.fps_interval = Some((now - prev).as_secs_f64());
                    }
                    self.last_frame_at = Some(now);
                    if let Some(t) = &mut self.timing {
                        if let Some(sent) = t.sent_at.take() {
                            t.frame_s.push((now - sent).as_secs_f64());
                            t.worker.push(f.times);
                        }
                    }
                    let rgb =
                        crate::image_io::display_rgb8(&f.image, crate::image_io::Background::Black);
                    let img = rgb_texture_image(&rgb);
                    match &mut self.texture {
                        Some(t) => t.set(img, egui::TextureOptions::NEAREST),
                        None => {
                            self.texture = Some(self.egui_ctx.load_texture(
                                "volume",
                                img,
                                egui::TextureOptions::NEAREST,
                            ))
                        }
                    }
                    self.shown = Some(Arc::from(f));
                    self.presents_since_change = 0;
                    self.message.clear();
                }
                RenderEvent::Error { serial, message } => {
                    let e = anyhow::anyhow!("render {serial}: {message}");
                    if self.scripted {
                        self.fail(event_loop, e);
                        return;
                    }
                    self.message = format!("{e:#}");
                }
            }
        }
        if let Some(job) = &self.oracle {
            if let Ok(r) = job.rx.try_recv() {
                self.oracle = None;
                match r {
                    Ok(r) => {
                        self.oracle_result = Some(Arc::new(r));
                        self.presents_since_change = 0;
                    }
                    Err(e) => {
                        if self.scripted {
                            self.fail(event_loop, e.context("oracle"));
                            return;
                        }
                        self.message = format!("oracle: {e:#}");
                    }
                }
            }
        }
    }

    fn start_oracle(&mut self) {
        let Some(frame) = self.shown.clone() else {
            self.message = "no frame to check yet".into();
            return;
        };
        let serial = frame.request.serial;
        if self.oracle.as_ref().is_some_and(|j| j.serial == serial)
            || self
                .oracle_result
                .as_ref()
                .is_some_and(|r| r.serial == serial)
        {
            return;
        }
        let progress = Arc::new(Progress::default());
        let (tx, rx) = mpsc::channel();
        let wake = self.proxy.clone();
        match oracle_worker::spawn(self.mesh.clone(), frame, progress.clone(), move |r| {
            let _ = tx.send(r);
            let _ = wake.send_event(Wake::Oracle);
        }) {
            Ok(_) => {
                self.oracle = Some(OracleJob {
                    serial,
                    progress,
                    rx,
                })
            }
            Err(e) => self.message = format!("cannot start the oracle thread: {e}"),
        }
    }

    /// The oracle result for the frame on screen, if there is one.
    fn current_oracle(&self) -> Option<&Arc<OracleResult>> {
        let serial = self.shown.as_ref()?.request.serial;
        self.oracle_result.as_ref().filter(|r| r.serial == serial)
    }

    fn update_heat_texture(&mut self) {
        let Some(level) = self.heatmap else { return };
        let Some(r) = self.current_oracle().cloned() else {
            return;
        };
        if self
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
        self.heat_texture = Some((tex, level, r.serial));
        self.presents_since_change = 0;
    }

    fn heat_visible(&self) -> bool {
        match (self.heatmap, self.current_oracle(), &self.heat_texture) {
            (Some(l), Some(r), Some((_, tl, ts))) => *tl == l && *ts == r.serial,
            _ => false,
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui) {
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
            self.heatmap = Some(self.heatmap.unwrap_or(Level::L2));
        }
        if keys_free && ui.input(|i| i.key_pressed(egui::Key::H)) {
            self.heatmap = match self.heatmap {
                None => Some(Level::L2),
                Some(_) => None,
            };
        }
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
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
        ui.separator();
        match &self.shown {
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
                if let Some(dt) = self.fps_interval {
                    ui.small(format!("between frames: {:.1} ms", 1e3 * dt));
                }
            }
            None => {
                ui.label("rendering the first frame…");
            }
        }
        if self.in_flight {
            ui.small("rendering…");
        }
        ui.separator();
        ui.horizontal(|ui| {
            if ui.button("oracle (O)").clicked() {
                self.start_oracle();
                self.heatmap = Some(self.heatmap.unwrap_or(Level::L2));
            }
            ui.selectable_value(&mut self.heatmap, None, "image");
            for l in Level::ALL {
                ui.selectable_value(&mut self.heatmap, Some(l), &l.name()[..2]);
            }
        });
        if let Some(job) = &self.oracle {
            ui.add(egui::ProgressBar::new(job.progress.fraction()).text("oracle: 3 ray casts"));
        }
        if let Some(level) = self.heatmap {
            ui.add(egui::Slider::new(&mut self.heat_alpha, 0.0..=1.0).text("heat map opacity"));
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
                if let Some((x, y)) = self.hover {
                    if x < a.width && y < a.height {
                        ui.small(format!(
                            "hover ({x}, {y}): {:.3e}\n  {:?}\n  {:?}",
                            e.map.values[(y * a.width + x) as usize],
                            a.get(x, y),
                            b.get(x, y)
                        ));
                    }
                }
            } else if self.oracle.is_none() {
                ui.small("press O to run the oracle for this view");
            }
        } else if let (Some((x, y)), Some(f)) = (self.hover, &self.shown) {
            if x < f.image.width && y < f.image.height {
                ui.small(format!("({x}, {y}) GPU RGBA {:?}", f.image.get(x, y)));
            }
        }
        ui.separator();
        ui.label("transfer function");
        let _ = self.editor.ui(ui);
        if !self.message.is_empty() {
            ui.separator();
            ui.colored_label(Color32::LIGHT_RED, &self.message);
        }
    }

    fn image_panel(&mut self, ui: &mut egui::Ui, ppp: f32) {
        let avail = ui.available_rect_before_wrap();
        self.panel_size = (
            ((avail.width() * ppp).floor() as u32).max(1),
            ((avail.height() * ppp).floor() as u32).max(1),
        );
        let (w, h) = match &self.shown {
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
        let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
        if let Some(t) = &self.texture {
            ui.painter().image(t.id(), rect, uv, Color32::WHITE);
        }
        if self.heat_visible() {
            if let Some((t, _, _)) = &self.heat_texture {
                let a = (self.heat_alpha.clamp(0.0, 1.0) * 255.0).round() as u8;
                ui.painter()
                    .image(t.id(), rect, uv, Color32::from_white_alpha(a));
            }
            if let (Some(level), Some(r)) = (self.heatmap, self.current_oracle()) {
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
        self.image_rect_px = Some([
            (rect.min.x * ppp).round() as u32,
            (rect.min.y * ppp).round() as u32,
            w,
            h,
        ]);
        self.hover = resp.hover_pos().map(|p| {
            let q = (p - rect.min) * ppp;
            (q.x.max(0.0) as u32, q.y.max(0.0) as u32)
        });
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
            self.moving_until = Some(Instant::now() + MOVING_GRACE);
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.receive(event_loop);
        self.update_heat_texture();
        let (Some(display), Some(state)) = (self.display.as_ref(), self.egui_state.as_mut()) else {
            return;
        };
        let window = display.window.clone();
        let input = state.take_egui_input(&window);
        let ctx = self.egui_ctx.clone();
        let mut output = ctx.run_ui(input, |ui| self.ui(ui));
        let platform = std::mem::take(&mut output.platform_output);
        if let Some(state) = self.egui_state.as_mut() {
            state.handle_platform_output(&window, platform);
        }
        let repaint_now = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        if let Some(display) = self.display.as_mut() {
            match display.paint(&ctx, output) {
                Ok(true) => self.presents_since_change += 1,
                Ok(false) => {}
                Err(e) => return self.fail(event_loop, e),
            }
        }
        self.send_if_needed();
        if self.scripted {
            self.step_script(event_loop);
        }
        if repaint_now {
            window.request_redraw();
        }
    }

    /// The state on screen is the state asked for: frame drawn, oracle and heat map
    /// ready where wanted, and presented a few times.
    fn settled(&self) -> bool {
        let frame_current = !self.in_flight
            && self.up_to_date()
            && self.shown.as_ref().map(|f| f.request.serial)
                == self.sent.as_ref().map(|s| s.serial);
        frame_current
            && self.oracle.is_none()
            && (self.heatmap.is_none() || self.heat_visible())
            && self.presents_since_change >= STABLE_PRESENTS
    }

    fn step_script(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(t) = &mut self.timing {
            // The previous frame has arrived (or none was sent yet).
            if self.in_flight || t.sent_at.is_some() {
                return;
            }
            if t.remaining == 0 {
                if let Some(t) = self.timing.take() {
                    self.report_timing(&t);
                }
                return;
            }
            t.remaining -= 1;
            if t.rotate {
                let deg = t.degrees;
                self.orbit.rotate(deg, 0.0);
            } else if let Ok(tf) = self.editor.tf().and_then(|tf| Ok(tf.scale_tau(1.01)?)) {
                self.editor.set_tf(&tf);
            }
            return;
        }
        if !self.settled() {
            return;
        }
        let Some(line) = self.script.pop_front() else {
            return;
        };
        eprintln!("script line {}: {:?}", line.number, line.step);
        if let Err(e) = self.apply(event_loop, &line.step) {
            self.fail(
                event_loop,
                e.context(format!("script line {}", line.number)),
            );
        }
    }

    fn report_timing(&self, t: &TimingRun) {
        let mut v = t.frame_s.clone();
        v.sort_by(f64::total_cmp);
        let median = v.get(v.len() / 2).copied().unwrap_or(f64::NAN);
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        let med = |f: fn(&FrameTimes) -> f64| {
            let mut w: Vec<f64> = t.worker.iter().map(f).collect();
            w.sort_by(f64::total_cmp);
            w.get(w.len() / 2).copied().unwrap_or(f64::NAN)
        };
        let (w, h) = self.image_size();
        let report = serde_json::json!({
            "timing": {
                "mesh": self.source,
                "tets": self.mesh.num_tets(),
                "size": [w, h],
                "method": self.method.name(),
                "edit": if t.rotate { "rotate" } else { "tf" },
                "order": if t.rotate { self.moving_order.name() } else { self.still_order.name() },
                "pass1_reused": t.worker.iter().filter(|w| w.pass1_reused).count(),
                "frames": v.len(),
                "frame_s": { "median": median, "mean": mean,
                             "min": v.first(), "max": v.last() },
                "tets_per_s": self.mesh.num_tets() as f64 / median,
                "median_stage_s": { "sort": med(|x| x.sort), "pass1": med(|x| x.pass1),
                    "tables": med(|x| x.tables), "pass2": med(|x| x.pass2),
                    "readback": med(|x| x.readback) },
                "adapter": self.gpu_adapter,
            }
        });
        println!("{report}");
    }

    fn apply(&mut self, event_loop: &ActiveEventLoop, step: &Step) -> anyhow::Result<()> {
        match step {
            Step::Rotate(a, e) => self.orbit.rotate(*a, *e),
            Step::Zoom(f) => self.orbit.zoom_by(*f),
            Step::Pan(dx, dy) => {
                let (w, h) = self.image_size();
                self.orbit.pan_pixels(*dx, *dy, w, h);
            }
            Step::Method(m) => self.method = *m,
            Step::Order(o) => self.still_order = *o,
            Step::MovingOrder(o) => self.moving_order = *o,
            Step::TfLoad(spec) => {
                let tf = self.editor.load_spec(spec)?;
                self.editor.set_tf(&tf);
            }
            Step::TfPoint(i, p) => self.editor.set_point(*i, *p)?,
            Step::TfSave(path) => super::tf_file::save(
                path,
                &self.editor.tf()?,
                super::tf_file::TfFormat::Ptkit,
                1.0,
            )?,
            Step::Oracle => self.start_oracle(),
            Step::Heatmap(l) => {
                self.heatmap = *l;
                self.heat_alpha = 1.0;
                if l.is_some() {
                    self.start_oracle();
                }
            }
            Step::Frames(n, rotate) => {
                self.timing = Some(TimingRun {
                    remaining: *n,
                    rotate: *rotate,
                    degrees: 360.0 / *n as f64,
                    sent_at: None,
                    frame_s: Vec::new(),
                    worker: Vec::new(),
                });
            }
            Step::Screenshot(path) => self.screenshot(path)?,
            Step::Quit => event_loop.exit(),
        }
        if let Some(w) = self.display.as_ref().map(|d| d.window.clone()) {
            w.request_redraw();
        }
        Ok(())
    }

    fn screenshot(&mut self, path: &std::path::Path) -> anyhow::Result<()> {
        let (Some(display), Some(frame), Some(rect)) =
            (&self.display, &self.shown, self.image_rect_px)
        else {
            anyhow::bail!("screenshot before the first frame");
        };
        display.wait();
        super::capture::xwd_root(path)?;
        let origin = display
            .window
            .inner_position()
            .map(|p| [p.x, p.y])
            .unwrap_or([0, 0]);
        let tf_path = path.with_extension("tf.json");
        super::tf_file::save(
            &tf_path,
            &frame.request.tf,
            super::tf_file::TfFormat::Ptkit,
            1.0,
        )?;
        let heat = self.heat_visible().then_some(self.heatmap).flatten();
        let sidecar = serde_json::json!({
            "xwd": path,
            "image_rect": [origin[0] + rect[0] as i32, origin[1] + rect[1] as i32, rect[2], rect[3]],
            "camera": frame.request.camera,
            "tf": tf_path,
            "method": frame.request.method.name(),
            "order": frame.request.order.name(),
            "tf_texels": frame.request.tf_texels,
            "heatmap": heat.map(|l| match l { Level::L2 => "l2", Level::L3 => "l3", Level::L4 => "l4" }),
            "heat_alpha": self.heat_alpha,
            "exact_bytes": display.exact_bytes,
            "display": display.summary,
            "adapter": self.gpu_adapter,
        });
        let json_path = path.with_extension("json");
        std::fs::write(&json_path, serde_json::to_string_pretty(&sidecar)? + "\n")
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", json_path.display()))?;
        Ok(())
    }
}

impl ApplicationHandler<Wake> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.display.is_some() {
            return;
        }
        let (w, h) = self.image_size();
        let attrs = winit::window::Window::default_attributes()
            .with_title(format!("ptkit view — {}", self.source))
            .with_inner_size(winit::dpi::PhysicalSize::new(
                PANEL_WIDTH as u32 + w,
                h.max(720),
            ));
        match Display::new(event_loop, attrs) {
            Ok(d) => {
                self.egui_state = Some(egui_winit::State::new(
                    self.egui_ctx.clone(),
                    egui::ViewportId::ROOT,
                    &d.window,
                    Some(d.window.scale_factor() as f32),
                    None,
                    None,
                ));
                d.window.request_redraw();
                self.display = Some(d);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: Wake) {
        if let Some(d) = &self.display {
            d.window.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(display) = self.display.as_mut() else {
            return;
        };
        let window = display.window.clone();
        if let Some(state) = self.egui_state.as_mut() {
            let r = state.on_window_event(&window, &event);
            if r.repaint {
                window.request_redraw();
            }
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                display.resize(size.width, size.height);
                window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: winit::event::StartCause) {
        if let winit::event::StartCause::ResumeTimeReached { .. } = cause {
            if self.moving_until.is_some_and(|t| Instant::now() >= t) {
                // The camera came to rest: redraw with the still order.
                self.moving_until = None;
            }
            self.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let mut next: Option<Instant> = self.moving_until;
        // The render and oracle threads wake the window when they finish, so ticks are
        // needed only for the oracle's progress bar and for script steps that wait on
        // presents. No tick while a frame renders: on a CPU rasterizer (lavapipe) every
        // repaint of the window takes cores from pass 2.
        let tick = if self.oracle.is_some() {
            Some(Duration::from_millis(250))
        } else if self.scripted && !self.in_flight {
            Some(Duration::from_millis(15))
        } else {
            None
        };
        if let Some(d) = tick {
            let t = now + d;
            next = Some(next.map_or(t, |n| n.min(t)));
        }
        event_loop.set_control_flow(match next {
            Some(t) => ControlFlow::WaitUntil(t),
            None => ControlFlow::Wait,
        });
    }
}

impl App {
    fn request_redraw(&self) {
        if let Some(d) = &self.display {
            d.window.request_redraw();
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn os_errors_lose_winits_source_location() {
        assert_eq!(
            super::without_source_location(
                "os error at /x/winit-0.30.13/src/platform_impl/linux/mod.rs:788: Failed to open connection to X server."
            ),
            "Failed to open connection to X server"
        );
        assert_eq!(super::without_source_location("plain"), "plain");
    }
}
