//! The window's state beyond the render settings, in plain structs (a leaf: the
//! `impl App` blocks of `panel.rs` and `script_runner.rs` work on it): what the panel
//! shows and the user set in it, the script's progress, the worker threads' wake-up.

use super::super::oracle_worker::Level;
use super::super::render_worker::FrameTimes;
use super::super::script::Line;
use std::collections::VecDeque;
use std::time::Instant;

/// Wakes the window from the worker threads.
#[derive(Debug, Clone, Copy)]
pub(super) enum Wake {
    Render,
    Oracle,
}

/// What the window shows and the user set in it, beyond the render settings.
pub(super) struct Panel {
    pub texture: Option<egui::TextureHandle>,
    pub heat_texture: Option<(egui::TextureHandle, Level, u64)>,
    /// Image size the panel offers (physical pixels).
    pub size: (u32, u32),
    /// Where the image was last drawn, in window pixels: x, y, w, h.
    pub image_rect_px: Option<[u32; 4]>,
    pub moving_until: Option<Instant>,
    pub heatmap: Option<Level>,
    pub heat_alpha: f32,
    pub hover: Option<(u32, u32)>,
    pub message: String,
}

impl Panel {
    pub fn new(size: (u32, u32)) -> Self {
        Panel {
            texture: None,
            heat_texture: None,
            size,
            image_rect_px: None,
            moving_until: None,
            heatmap: None,
            heat_alpha: 1.0,
            hover: None,
            message: String::new(),
        }
    }
}

/// Presents of an unchanged image before a scripted screenshot (the swap chain holds
/// up to three images; after three presents of the same content every one shows it).
const STABLE_PRESENTS: u32 = 3;

/// A scripted `frames N` run: rotate, wait for the frame, repeat.
pub(super) struct TimingRun {
    pub remaining: usize,
    /// Rotate between frames (moving order); otherwise edit the TF (camera still).
    pub rotate: bool,
    pub degrees: f64,
    pub sent_at: Option<Instant>,
    pub frame_s: Vec<f64>,
    pub worker: Vec<FrameTimes>,
}

pub(super) struct ScriptRunner {
    pub lines: VecDeque<Line>,
    /// A script drives the window: errors end the session instead of showing.
    pub scripted: bool,
    /// Presents since what is on screen last changed.
    pub presents: u32,
    pub timing: Option<TimingRun>,
}

impl ScriptRunner {
    pub fn new(script: Option<Vec<Line>>) -> Self {
        ScriptRunner {
            scripted: script.is_some(),
            lines: script.unwrap_or_default().into(),
            presents: 0,
            timing: None,
        }
    }

    /// What is on screen changed: the count of stable presents starts again.
    pub fn changed(&mut self) {
        self.presents = 0;
    }

    pub fn stable(&self) -> bool {
        self.presents >= STABLE_PRESENTS
    }
}
