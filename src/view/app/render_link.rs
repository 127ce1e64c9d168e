//! The window thread's side of the render thread: what was asked, what is on screen.

use super::super::render_worker::{Frame, RenderEvent, RenderRequest};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::Arc;
use std::time::Instant;

pub(super) struct RenderLink {
    tx: Sender<RenderRequest>,
    pub rx: Receiver<RenderEvent>,
    next_serial: u64,
    /// The last request sent.
    pub sent: Option<RenderRequest>,
    /// A request is out and its answer has not come back (one at a time).
    pub in_flight: bool,
    /// The frame on screen.
    pub shown: Option<Arc<Frame>>,
    pub last_frame_at: Option<Instant>,
    /// Time between the last two frames received.
    pub fps_interval: Option<f64>,
}

impl RenderLink {
    pub fn new(tx: Sender<RenderRequest>, rx: Receiver<RenderEvent>) -> Self {
        RenderLink {
            tx,
            rx,
            next_serial: 1,
            sent: None,
            in_flight: false,
            shown: None,
            last_frame_at: None,
            fps_interval: None,
        }
    }

    fn same_request(a: &RenderRequest, b: &RenderRequest) -> bool {
        a.camera == b.camera
            && a.tf == b.tf
            && a.method == b.method
            && a.order == b.order
            && a.tf_texels == b.tf_texels
    }

    /// The last request sent is `desired`.
    pub fn up_to_date(&self, desired: Option<&RenderRequest>) -> bool {
        match (desired, &self.sent) {
            (Some(d), Some(s)) => Self::same_request(d, s),
            _ => false,
        }
    }

    /// Sends `desired` unless a request is in flight or it was the last one sent; true
    /// when it went out.
    pub fn send_if_needed(&mut self, desired: Option<RenderRequest>) -> bool {
        if self.in_flight {
            return false;
        }
        let Some(mut d) = desired else { return false };
        if self
            .sent
            .as_ref()
            .is_some_and(|s| Self::same_request(&d, s))
        {
            return false;
        }
        d.serial = self.next_serial;
        self.next_serial += 1;
        if self.tx.send(d.clone()).is_ok() {
            self.in_flight = true;
            self.sent = Some(d);
            return true;
        }
        false
    }

    /// The frame on screen is the answer to the last request sent.
    pub fn frame_current(&self) -> bool {
        !self.in_flight
            && self.shown.as_ref().map(|f| f.request.serial) == self.sent.as_ref().map(|s| s.serial)
    }
}
