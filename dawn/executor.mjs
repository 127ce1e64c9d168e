// A generic WebGPU command executor on Dawn's node binding (npm `webgpu`).
//
//   node executor.mjs --backend vulkan|opengles [--reply-fd N]
//
// Protocol
// - Requests arrive on stdin as JSON lines, one op object each (`{"op": ...}`).
//   An op with `"bytes": N` (N > 0) is followed, right after its newline, by
//   exactly N raw bytes: that op's data.
// - Replies (the hello line, and the replies to mapRead, popErrorScope and
//   wait) are written to FILE DESCRIPTOR 3, not to stdout. dawn.node prints
//   diagnostics (e.g. uncaptured validation errors, via its default handler)
//   to stdout on its own, so stdout cannot carry the protocol safely. The
//   parent must open fd 3 as a pipe; stdout should go to stderr or a log.
//   `--reply-fd 1` selects stdout instead (only for manual runs).
// - Every reply is one JSON line; a mapRead reply is followed by its bytes.
//   Each reply carries `uncaptured`: the error messages gathered since the
//   previous reply. An op that fails on the JS side (unknown id, exception)
//   adds "<op>: <message>" there and the stream goes on.
// - EOF on stdin: the device is destroyed and the process exits 0.
import fs from 'node:fs';
import { create, globals } from 'webgpu';

const args = process.argv.slice(2);
const argValue = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : dflt;
};
const backend = argValue('--backend', 'vulkan');
const REPLY_FD = Number(argValue('--reply-fd', '3'));

const log = (...a) => console.error('[executor]', ...a);

try { fs.fstatSync(REPLY_FD); } catch {
  log(`reply fd ${REPLY_FD} is not open; the parent must pass a pipe on it`);
  process.exit(2);
}

// Writes all of `bytes` to the reply fd. The fd may be non-blocking (a parent
// may hand over a non-blocking pipe or socket), so EAGAIN is retried after a
// 1 ms sleep. Any other write failure means the parent is gone: exit.
const sleeper = new Int32Array(new SharedArrayBuffer(4));
function writeAll(bytes) {
  let off = 0;
  while (off < bytes.length) {
    try {
      off += fs.writeSync(REPLY_FD, bytes, off, bytes.length - off);
    } catch (e) {
      if (e.code !== 'EAGAIN') {
        log('reply write failed:', e.message);
        process.exit(1);
      }
      Atomics.wait(sleeper, 0, 0, 1);
    }
  }
}
const writeLine = (obj) => writeAll(Buffer.from(JSON.stringify(obj) + '\n'));

// Buffered binary reader over stdin: `line()` gives the next line without its
// '\n' (null at EOF), `exact(n)` the next n bytes as a fresh Uint8Array (null
// if EOF comes first). Chunks are consumed in place; nothing is re-copied
// except the pieces of a line that spans chunks.
class Reader {
  constructor(stream) {
    this.it = stream[Symbol.asyncIterator]();
    this.buf = Buffer.alloc(0);
    this.pos = 0;
  }
  async fill() {
    const r = await this.it.next();
    if (r.done) return false;
    this.buf = r.value;
    this.pos = 0;
    return true;
  }
  async line() {
    const parts = [];
    for (;;) {
      if (this.pos >= this.buf.length && !(await this.fill())) {
        return parts.length ? Buffer.concat(parts).toString('utf8') : null;
      }
      const nl = this.buf.indexOf(10, this.pos);
      if (nl >= 0) {
        parts.push(this.buf.subarray(this.pos, nl));
        this.pos = nl + 1;
        return Buffer.concat(parts).toString('utf8');
      }
      parts.push(this.buf.subarray(this.pos));
      this.pos = this.buf.length;
    }
  }
  async exact(n) {
    const out = new Uint8Array(n);
    let got = 0;
    while (got < n) {
      if (this.pos >= this.buf.length && !(await this.fill())) return null;
      const k = Math.min(n - got, this.buf.length - this.pos);
      out.set(this.buf.subarray(this.pos, this.pos + k), got);
      got += k;
      this.pos += k;
    }
    return out;
  }
}

// Limit names of the WebGPU spec (plus Dawn's). dawn.node exposes limits as
// prototype getters, which for..in does enumerate; this list is the fallback.
const LIMIT_NAMES = `maxTextureDimension1D maxTextureDimension2D maxTextureDimension3D maxTextureArrayLayers
  maxBindGroups maxBindGroupsPlusVertexBuffers maxBindingsPerBindGroup maxDynamicUniformBuffersPerPipelineLayout
  maxDynamicStorageBuffersPerPipelineLayout maxSampledTexturesPerShaderStage maxSamplersPerShaderStage
  maxStorageBuffersPerShaderStage maxStorageBuffersInVertexStage maxStorageBuffersInFragmentStage
  maxStorageTexturesPerShaderStage maxStorageTexturesInVertexStage maxStorageTexturesInFragmentStage
  maxUniformBuffersPerShaderStage maxUniformBufferBindingSize maxStorageBufferBindingSize
  minUniformBufferOffsetAlignment minStorageBufferOffsetAlignment maxVertexBuffers maxBufferSize
  maxVertexAttributes maxVertexBufferArrayStride maxInterStageShaderVariables maxColorAttachments
  maxColorAttachmentBytesPerSample maxComputeWorkgroupStorageSize maxComputeInvocationsPerWorkgroup
  maxComputeWorkgroupSizeX maxComputeWorkgroupSizeY maxComputeWorkgroupSizeZ maxComputeWorkgroupsPerDimension
  maxImmediateSize`.split(/\s+/);
function numericLimits(limits) {
  const out = {};
  for (const k in limits) if (typeof limits[k] === 'number') out[k] = limits[k];
  for (const k of LIMIT_NAMES) if (!(k in out) && typeof limits[k] === 'number') out[k] = limits[k];
  return out;
}

// ---- start-up ----------------------------------------------------------
// GLES is only offered at the compatibility feature level. The device gets
// every limit the adapter has (compatibility defaults are far lower, e.g. 0
// storage buffers in the vertex stage) and the two optional features used.
let gpu;
async function start() {
  gpu = create([`backend=${backend}`]);
  const adapter = await gpu.requestAdapter(backend === 'opengles' ? { featureLevel: 'compatibility' } : {});
  if (!adapter) throw new Error(`no WebGPU adapter for backend '${backend}'`);
  const device = await adapter.requestDevice({
    requiredFeatures: ['float32-blendable', 'timestamp-query'].filter((f) => adapter.features.has(f)),
    requiredLimits: numericLimits(adapter.limits),
  }).catch((e) => { throw new Error(`requestDevice refused: ${e.message}`); });
  return [adapter, device];
}
const [adapter, device] = await start().catch((e) => {
  writeLine({ ok: false, error: e.message });
  process.exit(1);
});

// Messages for the next reply. preventDefault() stops dawn.node from also
// printing each error on stdout.
let uncaptured = [];
device.addEventListener('uncapturederror', (ev) => {
  ev.preventDefault();
  uncaptured.push(ev.error.message);
});
device.lost.then((info) => {
  if (info.reason === 'destroyed') return;
  log('device lost:', info.message);
  uncaptured.push(`device lost: ${info.message}`);
});

const info = adapter.info;
writeLine({
  ok: true,
  backend,
  adapter: { vendor: info.vendor, architecture: info.architecture, device: info.device, description: info.description },
  features: [...device.features].sort(),
  limits: numericLimits(device.limits),
});

// ---- objects -----------------------------------------------------------
const objects = new Map();
const get = (id) => {
  const o = objects.get(id);
  if (o === undefined) throw new Error(`unknown id ${id}`);
  return o;
};
// A pipeline layout id, or 'auto' when the field is absent or "auto".
const layoutOf = (id) => (id === undefined || id === 'auto' ? 'auto' : get(id));
const constantsOf = (c) => (c && c.length ? { constants: Object.fromEntries(c) } : {});
const timestampsOf = (t) => (t ? { timestampWrites: { ...t, querySet: get(t.querySet) } } : {});

function runSteps(pass, steps) {
  for (const s of steps ?? []) {
    switch (s.step) {
      case 'setPipeline': pass.setPipeline(get(s.pipeline)); break;
      case 'setBindGroup': pass.setBindGroup(s.index, get(s.bindGroup)); break;
      case 'dispatchWorkgroups': pass.dispatchWorkgroups(s.x, s.y ?? 1, s.z ?? 1); break;
      case 'setIndexBuffer': pass.setIndexBuffer(get(s.buffer), s.format, s.offset ?? 0, ...(s.size === undefined ? [] : [s.size])); break;
      case 'draw': pass.draw(s.vertexCount, s.instanceCount ?? 1, s.firstVertex ?? 0, s.firstInstance ?? 0); break;
      case 'drawIndexedIndirect': pass.drawIndexedIndirect(get(s.buffer), s.offset ?? 0); break;
      default: throw new Error(`unknown step '${s.step}'`);
    }
  }
  pass.end();
}

function encode(encoder, c) {
  switch (c.cmd) {
    case 'copyBufferToBuffer':
      encoder.copyBufferToBuffer(get(c.source), c.sourceOffset, get(c.destination), c.destinationOffset, c.size);
      break;
    case 'copyTextureToBuffer':
      encoder.copyTextureToBuffer({ texture: get(c.texture) },
        { buffer: get(c.buffer), offset: c.offset ?? 0, bytesPerRow: c.bytesPerRow, rowsPerImage: c.rowsPerImage }, c.size);
      break;
    case 'resolveQuerySet':
      encoder.resolveQuerySet(get(c.querySet), c.firstQuery, c.queryCount, get(c.destination), c.destinationOffset);
      break;
    case 'computePass':
      runSteps(encoder.beginComputePass({ ...timestampsOf(c.timestampWrites) }), c.steps);
      break;
    case 'renderPass': {
      // No clear value: draw over what the view holds.
      const attachment = c.clearValue
        ? { clearValue: { r: c.clearValue[0], g: c.clearValue[1], b: c.clearValue[2], a: c.clearValue[3] }, loadOp: 'clear' }
        : { loadOp: 'load' };
      runSteps(encoder.beginRenderPass({
        colorAttachments: [{ view: get(c.view), ...attachment, storeOp: 'store' }],
        ...timestampsOf(c.timestampWrites),
      }), c.steps);
      break;
    }
    default: throw new Error(`unknown cmd '${c.cmd}'`);
  }
}

// Uncaptured errors that Dawn raises at an API call arrive synchronously, the
// ones found while executing submitted work later: wait for the queue and let
// one macrotask pass so that every error an earlier op caused is collected.
async function settle() {
  await device.queue.onSubmittedWorkDone();
  await new Promise((r) => setImmediate(r));
}
function takeUncaptured() {
  const u = uncaptured;
  uncaptured = [];
  return u;
}

// Ops that reply. Each returns the reply's extra fields, plus `data` for bytes.
const replying = {
  async mapRead(o) {
    const buf = get(o.buffer);
    await buf.mapAsync(globals.GPUMapMode.READ, 0, o.size);
    const data = new Uint8Array(buf.getMappedRange(0, o.size)).slice();
    buf.unmap();
    return { data };
  },
  async popErrorScope() {
    const err = await device.popErrorScope();
    return { error: err ? err.message : null };
  },
  async wait() { return {}; },
};

// Ops without a reply. `data` is the op's trailing bytes, or null.
const silent = {
  createBuffer(o, data) {
    const buf = device.createBuffer({ label: o.label, size: o.size, usage: o.usage, mappedAtCreation: !!data });
    objects.set(o.id, buf);
    if (data) {
      new Uint8Array(buf.getMappedRange()).set(data);
      buf.unmap();
    }
  },
  createTexture(o) {
    objects.set(o.id, device.createTexture({
      label: o.label, size: o.size, dimension: o.dimension ?? '2d', format: o.format, usage: o.usage,
    }));
  },
  createView(o) { objects.set(o.id, get(o.texture).createView()); },
  async createShaderModule(o) {
    const module = device.createShaderModule({ label: o.label, code: o.code });
    objects.set(o.id, module);
    const info = await module.getCompilationInfo();
    for (const m of info.messages) {
      const text = `${o.label ?? ''}:${m.lineNum}:${m.linePos}: ${m.message}`;
      if (m.type === 'error') uncaptured.push(text);
      else log(`shader ${m.type}: ${text}`);
    }
  },
  createBindGroupLayout(o) {
    objects.set(o.id, device.createBindGroupLayout({ label: o.label, entries: o.entries }));
  },
  createPipelineLayout(o) {
    objects.set(o.id, device.createPipelineLayout({ label: o.label, bindGroupLayouts: o.bindGroupLayouts.map(get) }));
  },
  createComputePipeline(o) {
    objects.set(o.id, device.createComputePipeline({
      label: o.label,
      layout: layoutOf(o.layout),
      compute: { module: get(o.module), entryPoint: o.entryPoint, ...constantsOf(o.constants) },
    }));
  },
  createRenderPipeline(o) {
    const module = get(o.module);
    const t = o.target;
    const target = { format: t.format, writeMask: t.writeMask ?? 0xf, ...(t.blend ? { blend: t.blend } : {}) };
    objects.set(o.id, device.createRenderPipeline({
      label: o.label,
      layout: layoutOf(o.layout),
      vertex: { module, entryPoint: o.vertexEntry, ...constantsOf(o.constants) },
      fragment: { module, entryPoint: o.fragmentEntry, ...constantsOf(o.constants), targets: [target] },
      ...(o.primitive ? { primitive: o.primitive } : {}),
    }));
  },
  createBindGroup(o) {
    const entries = o.entries.map((e) => {
      if (e.view !== undefined) return { binding: e.binding, resource: get(e.view) };
      const resource = { buffer: get(e.buffer), offset: e.offset ?? 0 };
      if (e.size !== undefined) resource.size = e.size;
      return { binding: e.binding, resource };
    });
    objects.set(o.id, device.createBindGroup({ label: o.label, layout: get(o.layout), entries }));
  },
  createQuerySet(o) {
    objects.set(o.id, device.createQuerySet({ label: o.label, type: 'timestamp', count: o.count }));
  },
  writeBuffer(o, data) {
    if (!data) throw new Error('no bytes');
    device.queue.writeBuffer(get(o.buffer), o.offset ?? 0, data);
  },
  writeTexture(o, data) {
    if (!data) throw new Error('no bytes');
    device.queue.writeTexture({ texture: get(o.texture) }, data,
      { bytesPerRow: o.bytesPerRow, rowsPerImage: o.rowsPerImage }, o.size);
  },
  submit(o) {
    const encoder = device.createCommandEncoder();
    for (const c of o.commands ?? []) encode(encoder, c);
    device.queue.submit([encoder.finish()]);
  },
  pushErrorScope() { device.pushErrorScope('validation'); },
  release(o) {
    const obj = get(o.id);
    if (typeof obj.destroy === 'function') obj.destroy(); // buffers, textures, query sets
    objects.delete(o.id);
  },
};

// ---- main loop ---------------------------------------------------------
const reader = new Reader(process.stdin);
for (;;) {
  const line = await reader.line();
  if (line === null) break;
  if (line.trim() === '') continue;
  // null fields count as absent, so that optional fields may be sent as null.
  // A line that is no op object is reported; bytes it announced cannot be
  // skipped, since their count is unknown.
  let o;
  try {
    o = JSON.parse(line, (k, v) => (v === null ? undefined : v));
    if (typeof o !== 'object' || o === undefined || Array.isArray(o)) throw new Error('not an op object');
  } catch (e) {
    uncaptured.push(`parse: ${e.message}`);
    continue;
  }
  const data = o.bytes > 0 ? await reader.exact(o.bytes) : null;
  if (o.bytes > 0 && data === null) break; // EOF inside the op's data
  const name = String(o.op);
  if (Object.hasOwn(replying, name)) {
    // A replying op always gets exactly one reply, also when it fails:
    // {"ok":false,"error":...}, with "bytes":0 for mapRead.
    try {
      const { data: out, ...fields } = await replying[name](o);
      await settle();
      writeLine({ ok: true, ...fields, ...(out ? { bytes: out.length } : {}), uncaptured: takeUncaptured() });
      if (out) writeAll(out);
    } catch (e) {
      uncaptured.push(`${name}: ${e.message}`);
      await settle().catch(() => {});
      writeLine({ ok: false, error: `${name}: ${e.message}`, ...(name === 'mapRead' ? { bytes: 0 } : {}), uncaptured: takeUncaptured() });
    }
  } else if (Object.hasOwn(silent, name)) {
    try {
      await silent[name](o, data);
    } catch (e) {
      uncaptured.push(`${name}: ${e.message}`);
    }
  } else {
    uncaptured.push(`${name}: unknown op`);
  }
}
device.destroy();
process.exit(0);
