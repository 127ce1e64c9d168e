//! The window thread: winit events, the request/response loop with the render thread
//! (`render_link.rs`), the oracle job (`oracle_link.rs`), the egui controls and image
//! (`panel.rs`) and the script runner (`script_runner.rs`).

mod oracle_link;
mod panel;
mod render_link;
mod script_runner;
mod state;

use super::camera::OrbitCamera;
use super::display::Display;
use super::render_worker::{self, RenderEvent, RenderRequest};
use super::tf_editor::TfEditor;
use super::{NoDisplay, Result, ViewError, ViewOptions};
use crate::order::Order;
use crate::{Method, TetMesh};
use oracle_link::OracleLink;
use render_link::RenderLink;
use state::{Panel, ScriptRunner, Wake};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

/// Width of the control panel in points.
const PANEL_WIDTH: f32 = 360.0;
/// The camera counts as moving this long after the last drag or scroll.
const MOVING_GRACE: Duration = Duration::from_millis(300);

struct App {
    // What is rendered.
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
    // The window.
    display: Option<Display>,
    egui_ctx: egui::Context,
    egui_state: Option<egui_winit::State>,
    fatal: Option<ViewError>,
    // The render thread, the oracle job, the controls and image, the script.
    render: RenderLink,
    oracle: OracleLink,
    panel: Panel,
    script: ScriptRunner,
}

pub fn run(opts: ViewOptions) -> Result<()> {
    let event_loop = EventLoop::<Wake>::with_user_event()
        .build()
        .map_err(|e| NoDisplay {
            detail: without_source_location(&e.to_string()),
        })?;
    let ctx = crate::gpu::GpuContext::new().map_err(crate::gpu::GpuError::from)?;
    let gpu_adapter = ctx.adapter.to_string();
    let mesh = Arc::new(opts.mesh);
    let (req_tx, req_rx) = mpsc::channel();
    let (ev_tx, ev_rx) = mpsc::channel();
    let proxy = event_loop.create_proxy();
    let wake = proxy.clone();
    let m = mesh.clone();
    let render_thread = std::thread::Builder::new()
        .name("ptkit-view-render".into())
        .spawn(move || {
            render_worker::run(ctx, m, req_rx, ev_tx, move || {
                let _ = wake.send_event(Wake::Render);
            })
        })
        .map_err(|cause| ViewError::Thread {
            thread: "render",
            cause,
        })?;
    let bounds = mesh.bounds();
    let mut orbit = OrbitCamera::new(bounds, opts.perspective);
    orbit.azimuth = opts.azimuth;
    orbit.elevation = opts.elevation;
    orbit.zoom = opts.zoom;
    let editor = TfEditor::new(&mesh, &opts.tf, opts.unit_distance);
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
        fatal: None,
        render: RenderLink::new(req_tx, ev_rx),
        oracle: OracleLink::new(proxy),
        panel: Panel::new(opts.size.unwrap_or((512, 512))),
        script: ScriptRunner::new(opts.script),
        mesh,
    };
    let ran = event_loop
        .run_app(&mut app)
        .map_err(|cause| ViewError::EventLoop { cause });
    let fatal = app.fatal.take();
    // The render thread may be inside a frame on the GPU. Returning would run the
    // process's exit while it is, and the driver's teardown then races it (a SIGSEGV
    // on quit, seen in CI under load). Dropping the app closes its
    // request channel, so the thread leaves its loop after that frame; wait for it.
    drop(app);
    let _ = render_thread.join();
    ran?;
    match fatal {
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
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: ViewError) {
        self.fatal = Some(e);
        event_loop.exit();
    }

    fn image_size(&self) -> (u32, u32) {
        self.fixed_size.unwrap_or(self.panel.size)
    }

    fn moving(&self) -> bool {
        self.script.timing.as_ref().is_some_and(|t| t.rotate)
            || self.panel.moving_until.is_some_and(|t| Instant::now() < t)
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

    fn send_if_needed(&mut self) {
        if self.render.send_if_needed(self.desired()) {
            if let Some(t) = &mut self.script.timing {
                t.sent_at = Some(Instant::now());
            }
        }
    }

    /// Takes what the render thread and the oracle job sent.
    fn receive(&mut self, event_loop: &ActiveEventLoop) {
        while let Ok(ev) = self.render.rx.try_recv() {
            self.render.in_flight = false;
            match ev {
                RenderEvent::Frame(f) => {
                    let now = Instant::now();
                    if let Some(prev) = self.render.last_frame_at {
                        self.render.fps_interval = Some((now - prev).as_secs_f64());
                    }
                    self.render.last_frame_at = Some(now);
                    if let Some(t) = &mut self.script.timing {
                        if let Some(sent) = t.sent_at.take() {
                            t.frame_s.push((now - sent).as_secs_f64());
                            t.worker.push(f.times);
                        }
                    }
                    let rgb =
                        crate::image_io::display_rgb8(&f.image, crate::image_io::Background::Black);
                    let img = rgb_texture_image(&rgb);
                    match &mut self.panel.texture {
                        Some(t) => t.set(img, egui::TextureOptions::NEAREST),
                        None => {
                            self.panel.texture = Some(self.egui_ctx.load_texture(
                                "volume",
                                img,
                                egui::TextureOptions::NEAREST,
                            ))
                        }
                    }
                    self.render.shown = Some(Arc::from(f));
                    self.script.changed();
                    self.panel.message.clear();
                }
                RenderEvent::Error { serial, error } => {
                    let e = ViewError::Render {
                        serial,
                        cause: Box::new(error),
                    };
                    if self.script.scripted {
                        self.fail(event_loop, e);
                        return;
                    }
                    self.panel.message = format!("{e:#}");
                }
            }
        }
        match self.oracle.poll() {
            Some(Ok(())) => self.script.changed(),
            Some(Err(e)) => {
                if self.script.scripted {
                    self.fail(event_loop, ViewError::OracleJob { cause: Box::new(e) });
                    return;
                }
                self.panel.message = format!("oracle: {e:#}");
            }
            None => {}
        }
    }

    fn start_oracle(&mut self) {
        let Some(frame) = self.render.shown.clone() else {
            self.panel.message = "no frame to check yet".into();
            return;
        };
        if let Err(e) = self.oracle.start(&self.mesh, frame) {
            self.panel.message = e;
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
                Ok(true) => self.script.presents += 1,
                Ok(false) => {}
                Err(e) => return self.fail(event_loop, e),
            }
        }
        self.send_if_needed();
        if self.script.scripted {
            self.step_script(event_loop);
        }
        if repaint_now {
            window.request_redraw();
        }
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
            if self.panel.moving_until.is_some_and(|t| Instant::now() >= t) {
                // The camera came to rest: redraw with the still order.
                self.panel.moving_until = None;
            }
            self.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let mut next: Option<Instant> = self.panel.moving_until;
        // The render and oracle threads wake the window when they finish, so ticks are
        // needed only for the oracle's progress bar and for script steps that wait on
        // presents. No tick while a frame renders: on a CPU rasterizer (lavapipe) every
        // repaint of the window takes cores from pass 2.
        let tick = if self.oracle.job.is_some() {
            Some(Duration::from_millis(250))
        } else if self.script.scripted && !self.render.in_flight {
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
