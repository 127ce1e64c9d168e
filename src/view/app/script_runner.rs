//! Scripted sessions (`--script`): one step each time the screen has settled, timing
//! runs (`frames N`), screenshots with their sidecar.

use super::super::oracle_worker::Level;
use super::super::render_worker::FrameTimes;
use super::super::script::Step;
use super::super::{Result, ViewError};
use super::state::TimingRun;
use super::App;
use crate::file_error::FileError;
use winit::event_loop::ActiveEventLoop;

impl App {
    /// The state on screen is the state asked for: frame drawn, oracle and heat map
    /// ready where wanted, and presented a few times.
    fn settled(&self) -> bool {
        let frame_current =
            self.render.frame_current() && self.render.up_to_date(self.desired().as_ref());
        frame_current
            && self.oracle.job.is_none()
            && (self.panel.heatmap.is_none() || self.heat_visible())
            && self.script.stable()
    }

    pub(super) fn step_script(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(t) = &mut self.script.timing {
            // The previous frame has arrived (or none was sent yet).
            if self.render.in_flight || t.sent_at.is_some() {
                return;
            }
            if t.remaining == 0 {
                if let Some(t) = self.script.timing.take() {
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
        let Some(line) = self.script.lines.pop_front() else {
            return;
        };
        eprintln!("script line {}: {:?}", line.number, line.step);
        if let Err(e) = self.apply(event_loop, &line.step) {
            self.fail(
                event_loop,
                ViewError::ScriptStep {
                    line: line.number,
                    cause: Box::new(e),
                },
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

    fn apply(&mut self, event_loop: &ActiveEventLoop, step: &Step) -> Result<()> {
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
            Step::TfSave(path) => super::super::tf_file::save(
                path,
                &self.editor.tf()?,
                super::super::tf_file::TfFormat::Ptkit,
                1.0,
            )?,
            Step::Oracle => self.start_oracle(),
            Step::Heatmap(l) => {
                self.panel.heatmap = *l;
                self.panel.heat_alpha = 1.0;
                if l.is_some() {
                    self.start_oracle();
                }
            }
            Step::Frames(n, rotate) => {
                self.script.timing = Some(TimingRun {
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

    /// The X screen as an xwd file, the frame's TF beside it, and a JSON sidecar that
    /// says where the image is and what made it.
    fn screenshot(&mut self, path: &std::path::Path) -> Result<()> {
        let (Some(display), Some(frame), Some(rect)) =
            (&self.display, &self.render.shown, self.panel.image_rect_px)
        else {
            return Err(ViewError::ScreenshotTooEarly);
        };
        display.wait();
        super::super::capture::xwd_root(path)?;
        let origin = display
            .window
            .inner_position()
            .map(|p| [p.x, p.y])
            .unwrap_or([0, 0]);
        let tf_path = path.with_extension("tf.json");
        super::super::tf_file::save(
            &tf_path,
            &frame.request.tf,
            super::super::tf_file::TfFormat::Ptkit,
            1.0,
        )?;
        let heat = self.heat_visible().then_some(self.panel.heatmap).flatten();
        let sidecar = serde_json::json!({
            "xwd": path,
            "image_rect": [origin[0] + rect[0] as i32, origin[1] + rect[1] as i32, rect[2], rect[3]],
            "camera": frame.request.camera,
            "tf": tf_path,
            "method": frame.request.method.name(),
            "order": frame.request.order.name(),
            "tf_texels": frame.request.tf_texels,
            "heatmap": heat.map(|l| match l { Level::L2 => "l2", Level::L3 => "l3", Level::L4 => "l4" }),
            "heat_alpha": self.panel.heat_alpha,
            "exact_bytes": display.exact_bytes,
            "display": display.summary,
            "adapter": self.gpu_adapter,
        });
        let json_path = path.with_extension("json");
        let text = match serde_json::to_string_pretty(&sidecar) {
            Ok(t) => t,
            Err(cause) => {
                return Err(FileError::Encode {
                    path: json_path,
                    cause,
                }
                .into())
            }
        };
        std::fs::write(&json_path, text + "\n").map_err(|cause| FileError::Write {
            path: json_path.clone(),
            cause,
        })?;
        Ok(())
    }
}
