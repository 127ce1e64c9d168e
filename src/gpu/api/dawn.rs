//! The executor on Dawn, Chromium's WebGPU implementation: `dawn/executor.mjs` run by
//! node in a child process, on Dawn's node binding (npm `webgpu`), so the same WGSL
//! goes through Tint, the browser's compiler, instead of naga.
//!
//! Ops go to the child's stdin as JSON lines (with their bytes after the line);
//! replies come back on the child's fd 3, because dawn.node writes to its own
//! stdout. A shell starts node with fd 3 on the pipe ptkit reads and fd 1 on
//! stderr, which ptkit keeps the tail of for its error messages. A reader thread
//! takes the replies, so that a child that hangs is timed out
//! (`PTKIT_DAWN_TIMEOUT`, seconds) instead of hanging ptkit.

use super::ops::{Op, Reply};
use super::{ExecError, Executor};
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A Dawn adapter ptkit knows how to open on a machine without a GPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DawnAdapter {
    /// Dawn's Vulkan backend on SwiftShader (Tint → SPIR-V).
    SwiftShader,
    /// Dawn's OpenGL ES backend on Mesa (Tint → GLSL), compatibility mode.
    Gles,
}

impl DawnAdapter {
    pub const ALL: [DawnAdapter; 2] = [DawnAdapter::SwiftShader, DawnAdapter::Gles];

    /// The name `--adapter` takes.
    pub fn name(self) -> &'static str {
        match self {
            DawnAdapter::SwiftShader => "dawn:swiftshader",
            DawnAdapter::Gles => "dawn:gles",
        }
    }

    /// The adapter `--adapter NAME` names, if it is a Dawn one.
    pub fn named(name: &str) -> Option<DawnAdapter> {
        let n = name.to_lowercase();
        let rest = n.strip_prefix("dawn:")?;
        // `dawn:gles`, a prefix of it (`dawn:g`), or a listed name (`dawn:gles (…)`).
        DawnAdapter::ALL.into_iter().find(|a| {
            let key = &a.name()["dawn:".len()..];
            !rest.is_empty() && (key.starts_with(rest) || rest.starts_with(key))
        })
    }

    fn backend(self) -> &'static str {
        match self {
            DawnAdapter::SwiftShader => "vulkan",
            DawnAdapter::Gles => "opengles",
        }
    }

    /// The environment the child needs: SwiftShader's ICD as its only Vulkan
    /// driver; EGL without a display for GLES.
    fn env(self) -> Vec<(&'static str, String)> {
        let mut env = vec![("NODEVICE_SELECT", "1".to_string())];
        match self {
            DawnAdapter::SwiftShader => env.push((
                "VK_ICD_FILENAMES",
                crate::gpu::adapters::SWIFTSHADER_ICD.to_string(),
            )),
            DawnAdapter::Gles => env.push(("EGL_PLATFORM", "surfaceless".to_string())),
        }
        env
    }
}

/// The summary `ptkit adapters` lists for `adapter` before it is opened.
pub fn listed(adapter: DawnAdapter) -> crate::gpu::AdapterSummary {
    crate::gpu::AdapterSummary {
        name: adapter.name().to_string(),
        backend: format!("Dawn {}", adapter.backend()),
        driver: String::new(),
        driver_info: String::new(),
        device_type: "Cpu".into(),
    }
}

/// What the child said when it started: its adapter, features and limits.
#[derive(Clone, Debug)]
pub struct Hello {
    pub backend: String,
    pub description: String,
    pub vendor: String,
    pub architecture: String,
    pub features: Vec<String>,
    pub limits: serde_json::Map<String, serde_json::Value>,
}

/// Where `executor.mjs` and its `node_modules` live: `PTKIT_DAWN_DIR`, else the
/// checkout's `dawn/`.
pub fn dawn_dir() -> PathBuf {
    std::env::var_os("PTKIT_DAWN_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/dawn")))
}

/// The node program: `PTKIT_NODE`, else `node` on the PATH.
fn node() -> String {
    std::env::var("PTKIT_NODE").unwrap_or_else(|_| "node".to_string())
}

/// Why Dawn cannot run here, with what to install; `None` when node and the
/// `webgpu` package are both present.
pub fn missing() -> Option<String> {
    let dir = dawn_dir();
    let node_ok = Command::new(node())
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !node_ok {
        return Some(format!(
            "the Dawn runtime needs Node.js (20 or later; `{} --version` did not run): install it (e.g. `apt-get install -y nodejs`), then `npm ci --prefix {}`",
            node(),
            dir.display()
        ));
    }
    if !dir.join("node_modules/webgpu/package.json").is_file() {
        return Some(format!(
            "Dawn's node binding is not installed in {}: run `npm ci --prefix {}`",
            dir.display(),
            dir.display()
        ));
    }
    None
}

/// Lines of the child's stderr kept for error messages.
const STDERR_LINES: usize = 40;

type ReplyFrame = Result<(serde_json::Value, Vec<u8>), String>;

pub struct DawnExecutor {
    adapter: DawnAdapter,
    child: Child,
    /// `None` once closed (the child's cue to exit).
    stdin: Option<BufWriter<ChildStdin>>,
    replies: Receiver<ReplyFrame>,
    stderr: Arc<Mutex<VecDeque<String>>>,
    timeout: Duration,
    /// Set once the child is gone or timed out: every later op fails with it.
    dead: Option<String>,
}

impl DawnExecutor {
    /// Starts the child and reads its hello.
    pub fn spawn(adapter: DawnAdapter) -> Result<(DawnExecutor, Hello), String> {
        if let Some(why) = missing() {
            return Err(why);
        }
        let script = dawn_dir().join("executor.mjs");
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(r#"exec "$0" "$@" 3>&1 1>&2"#)
            .arg(node())
            .arg(&script)
            .args(["--backend", adapter.backend()])
            .envs(adapter.env())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start {} {}: {e}", node(), script.display()))?;
        let stdin = Some(BufWriter::with_capacity(
            1 << 20,
            child.stdin.take().expect("piped"),
        ));
        let replies = spawn_reply_reader(child.stdout.take().expect("piped"));
        let stderr = spawn_stderr_tail(child.stderr.take().expect("piped"));
        let timeout = std::env::var("PTKIT_DAWN_TIMEOUT")
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|&s| s > 0.0)
            .map_or(Duration::from_secs(300), Duration::from_secs_f64);
        let mut exec = DawnExecutor {
            adapter,
            child,
            stdin,
            replies,
            stderr,
            timeout,
            dead: None,
        };
        let (hello, _) = exec.reply("start-up").map_err(|e| match e {
            ExecError::Runtime(m) => m,
            ExecError::Raised(m) => m.join("; "),
        })?;
        if hello["ok"] != serde_json::Value::Bool(true) {
            let why = hello["error"]
                .as_str()
                .unwrap_or("no reason given")
                .to_string();
            let hint = match adapter {
                DawnAdapter::Gles => " (Dawn's OpenGL ES backend opens `libEGL.so`: apt-get install -y libegl-dev libegl-mesa0 libgl1-mesa-dri)",
                DawnAdapter::SwiftShader => " (SwiftShader's ICD comes with Debian's chromium: apt-get install -y chromium)",
            };
            return Err(format!(
                "{}: {why}{hint}{}",
                adapter.name(),
                exec.stderr_tail()
            ));
        }
        let text = |k: &str| hello["adapter"][k].as_str().unwrap_or_default().to_string();
        let hello = Hello {
            backend: hello["backend"].as_str().unwrap_or_default().to_string(),
            description: text("description"),
            vendor: text("vendor"),
            architecture: text("architecture"),
            features: hello["features"]
                .as_array()
                .map(|f| {
                    f.iter()
                        .filter_map(|s| s.as_str().map(String::from))
                        .collect()
                })
                .unwrap_or_default(),
            limits: hello["limits"].as_object().cloned().unwrap_or_default(),
        };
        Ok((exec, hello))
    }

    fn stderr_tail(&self) -> String {
        let lines = self.stderr.lock().expect("stderr");
        if lines.is_empty() {
            String::new()
        } else {
            let v: Vec<&str> = lines.iter().map(String::as_str).collect();
            format!("\nnode's stderr (last lines):\n  {}", v.join("\n  "))
        }
    }

    /// The child is gone or stuck: kill it and remember why.
    fn fail(&mut self, what: String) -> ExecError {
        let _ = self.child.kill();
        let status = self
            .child
            .wait()
            .map(|s| format!(" ({s})"))
            .unwrap_or_default();
        let message = format!(
            "{}: {what}{status}{}",
            self.adapter.name(),
            self.stderr_tail()
        );
        self.dead = Some(message.clone());
        ExecError::Runtime(message)
    }

    fn reply(&mut self, waiting_for: &str) -> Result<(serde_json::Value, Vec<u8>), ExecError> {
        match self.replies.recv_timeout(self.timeout) {
            Ok(Ok(frame)) => Ok(frame),
            Ok(Err(broken)) => Err(self.fail(format!("reply to {waiting_for}: {broken}"))),
            Err(RecvTimeoutError::Disconnected) => Err(self.fail(format!(
                "the node executor ended before replying to {waiting_for}"
            ))),
            Err(RecvTimeoutError::Timeout) => Err(self.fail(format!(
                "the node executor did not reply to {waiting_for} within {:.0} s (PTKIT_DAWN_TIMEOUT)",
                self.timeout.as_secs_f64()
            ))),
        }
    }

    fn send(&mut self, op: &Op, data: &[u8]) -> std::io::Result<()> {
        let mut line = serde_json::to_string(op).map_err(std::io::Error::other)?;
        if !data.is_empty() {
            line.pop();
            line.push_str(&format!(",\"bytes\":{}}}", data.len()));
        }
        line.push('\n');
        let stdin = self
            .stdin
            .as_mut()
            .ok_or_else(|| std::io::Error::other("stdin closed"))?;
        stdin.write_all(line.as_bytes())?;
        stdin.write_all(data)?;
        if op.replies() {
            stdin.flush()?;
        }
        Ok(())
    }
}

fn spawn_reply_reader(out: impl Read + Send + 'static) -> Receiver<ReplyFrame> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let mut r = BufReader::with_capacity(1 << 20, out);
        loop {
            let mut line = String::new();
            match r.read_line(&mut line) {
                Ok(0) => break,
                Ok(_) => {}
                Err(e) => {
                    let _ = tx.send(Err(e.to_string()));
                    break;
                }
            }
            let frame = serde_json::from_str::<serde_json::Value>(&line)
                .map_err(|e| format!("not a reply line ({e}): {:.200}", line.trim_end()))
                .and_then(|v| {
                    let n = v["bytes"].as_u64().unwrap_or(0) as usize;
                    let mut bytes = vec![0; n];
                    r.read_exact(&mut bytes)
                        .map_err(|e| format!("{n} reply bytes: {e}"))?;
                    Ok((v, bytes))
                });
            let broken = frame.is_err();
            if tx.send(frame).is_err() || broken {
                break;
            }
        }
    });
    rx
}

fn spawn_stderr_tail(err: impl Read + Send + 'static) -> Arc<Mutex<VecDeque<String>>> {
    let tail = Arc::new(Mutex::new(VecDeque::new()));
    let sink = tail.clone();
    std::thread::spawn(move || {
        for line in BufReader::new(err).lines().map_while(Result::ok) {
            let mut t = sink.lock().expect("stderr");
            if t.len() == STDERR_LINES {
                t.pop_front();
            }
            t.push_back(line);
        }
    });
    tail
}

impl Executor for DawnExecutor {
    fn execute(&mut self, op: &Op, data: &[u8]) -> Result<Reply, ExecError> {
        if let Some(why) = &self.dead {
            return Err(ExecError::Runtime(why.clone()));
        }
        let name = op.name();
        if let Err(e) = self.send(op, data) {
            return Err(self.fail(format!("writing {name}: {e}")));
        }
        if !op.replies() {
            return Ok(Reply::Done);
        }
        let (v, bytes) = self.reply(name)?;
        let mut errors: Vec<String> = v["uncaptured"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default();
        if v["ok"] != serde_json::Value::Bool(true) {
            let why = v["error"].as_str().unwrap_or("failed").to_string();
            if !errors.contains(&why) {
                errors.push(why);
            }
        }
        if !errors.is_empty() {
            return Err(ExecError::Raised(errors));
        }
        Ok(match op {
            Op::MapRead { .. } => Reply::Bytes(bytes),
            Op::PopErrorScope => Reply::Scope(v["error"].as_str().map(String::from)),
            _ => Reply::Done,
        })
    }
}

impl Drop for DawnExecutor {
    fn drop(&mut self) {
        // EOF on stdin ends the child; give it a second, then make sure.
        if let Some(mut stdin) = self.stdin.take() {
            let _ = stdin.flush();
        }
        for _ in 0..50 {
            if matches!(self.child.try_wait(), Ok(Some(_))) {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Hello {
    /// The device's limits as wgpu's struct: the WebGPU limits ptkit reads, from the
    /// child's device; the rest at wgpu's downlevel defaults.
    pub fn wgpu_limits(&self) -> wgpu::Limits {
        let mut l = wgpu::Limits::downlevel_defaults();
        let get = |k: &str| self.limits.get(k).and_then(serde_json::Value::as_u64);
        macro_rules! take {
            ($($name:literal => $field:ident),* $(,)?) => {$(
                if let Some(v) = get($name) {
                    l.$field = v.try_into().unwrap_or(l.$field);
                }
            )*};
        }
        take!(
            "maxTextureDimension1D" => max_texture_dimension_1d,
            "maxTextureDimension2D" => max_texture_dimension_2d,
            "maxTextureDimension3D" => max_texture_dimension_3d,
            "maxBindGroups" => max_bind_groups,
            "maxStorageBuffersPerShaderStage" => max_storage_buffers_per_shader_stage,
            "maxStorageBufferBindingSize" => max_storage_buffer_binding_size,
            "maxBufferSize" => max_buffer_size,
            "minStorageBufferOffsetAlignment" => min_storage_buffer_offset_alignment,
            "maxComputeWorkgroupStorageSize" => max_compute_workgroup_storage_size,
            "maxComputeInvocationsPerWorkgroup" => max_compute_invocations_per_workgroup,
            "maxComputeWorkgroupSizeX" => max_compute_workgroup_size_x,
            "maxComputeWorkgroupsPerDimension" => max_compute_workgroups_per_dimension,
            "maxInterStageShaderVariables" => max_inter_stage_shader_variables,
            "maxColorAttachmentBytesPerSample" => max_color_attachment_bytes_per_sample,
        );
        l
    }
}
