//! The window thread's side of the oracle job: at most one ray-cast job, and the
//! result of the last one.

use super::super::oracle_worker::{self, OracleResult, Progress};
use super::super::render_worker::Frame;
use super::state::Wake;
use crate::TetMesh;
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use winit::event_loop::EventLoopProxy;

pub(super) struct OracleJob {
    pub serial: u64,
    pub progress: Arc<Progress>,
    rx: Receiver<super::super::Result<OracleResult>>,
}

pub(super) struct OracleLink {
    proxy: EventLoopProxy<Wake>,
    /// The job running now.
    pub job: Option<OracleJob>,
    /// The last job's result (for the frame of its serial).
    pub result: Option<Arc<OracleResult>>,
}

impl OracleLink {
    pub fn new(proxy: EventLoopProxy<Wake>) -> Self {
        OracleLink {
            proxy,
            job: None,
            result: None,
        }
    }

    /// Starts the oracle on `frame` unless it runs or ran for it already; the error
    /// says why no thread could start.
    pub fn start(&mut self, mesh: &Arc<TetMesh>, frame: Arc<Frame>) -> Result<(), String> {
        let serial = frame.request.serial;
        if self.job.as_ref().is_some_and(|j| j.serial == serial)
            || self.result.as_ref().is_some_and(|r| r.serial == serial)
        {
            return Ok(());
        }
        let progress = Arc::new(Progress::default());
        let (tx, rx) = mpsc::channel();
        let wake = self.proxy.clone();
        match oracle_worker::spawn(mesh.clone(), frame, progress.clone(), move |r| {
            let _ = tx.send(r);
            let _ = wake.send_event(Wake::Oracle);
        }) {
            Ok(_) => {
                self.job = Some(OracleJob {
                    serial,
                    progress,
                    rx,
                });
                Ok(())
            }
            Err(e) => Err(format!("cannot start the oracle thread: {e}")),
        }
    }

    /// The job's answer, once it has come: `Ok(())` when its result is stored.
    pub fn poll(&mut self) -> Option<super::super::Result<()>> {
        let r = self.job.as_ref()?.rx.try_recv().ok()?;
        self.job = None;
        Some(r.map(|r| self.result = Some(Arc::new(r))))
    }

    /// The result for the frame of `serial`, if there is one.
    pub fn for_serial(&self, serial: u64) -> Option<&Arc<OracleResult>> {
        self.result.as_ref().filter(|r| r.serial == serial)
    }
}
