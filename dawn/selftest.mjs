// Self-test of executor.mjs: spawns it per backend, sends a hand-written op
// stream and checks the replies.
//
//   node dawn/selftest.mjs [vulkan] [opengles]      (default: both)
//
// Sets VK_ICD_FILENAMES (SwiftShader), EGL_PLATFORM=surfaceless and
// NODEVICE_SELECT=1 for the executor unless they are already set.
// Exits 1 if any check fails.
import { spawn } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const EXECUTOR = fileURLToPath(new URL('./executor.mjs', import.meta.url));
const BU = { MAP_READ: 1, COPY_SRC: 4, COPY_DST: 8, INDEX: 0x10, STORAGE: 0x80, INDIRECT: 0x100, QUERY_RESOLVE: 0x200 };
const TU = { COPY_SRC: 1, COPY_DST: 2, RENDER_ATTACHMENT: 0x10 };
const STAGE = { VERTEX: 1, FRAGMENT: 2, COMPUTE: 4 };

// Line / exact-bytes reader over a readable stream (same idea as the executor's).
class Reader {
  constructor(stream) { this.it = stream[Symbol.asyncIterator](); this.buf = Buffer.alloc(0); }
  async need(n) {
    while (this.buf.length < n) {
      const r = await this.it.next();
      if (r.done) throw new Error('executor closed its reply pipe');
      this.buf = Buffer.concat([this.buf, r.value]);
    }
  }
  async line() {
    let nl;
    while ((nl = this.buf.indexOf(10)) < 0) await this.need(this.buf.length + 1);
    const s = this.buf.subarray(0, nl).toString('utf8');
    this.buf = this.buf.subarray(nl + 1);
    return s;
  }
  async exact(n) {
    await this.need(n);
    const out = Uint8Array.prototype.slice.call(this.buf, 0, n);
    this.buf = this.buf.subarray(n);
    return out;
  }
}

class Executor {
  constructor(backend) {
    const env = {
      VK_ICD_FILENAMES: '/usr/lib/chromium/vk_swiftshader_icd.json',
      EGL_PLATFORM: 'surfaceless', NODEVICE_SELECT: '1', ...process.env,
    };
    // fd 3 carries the replies; stdout only ever sees what Dawn prints itself.
    this.child = spawn(process.execPath, [EXECUTOR, '--backend', backend],
      { env, stdio: ['pipe', 'pipe', 'pipe', 'pipe'] });
    this.stdout = '';
    this.stderr = '';
    this.child.stdout.on('data', (d) => { this.stdout += d; });
    this.child.stderr.on('data', (d) => { this.stderr += d; });
    this.exited = new Promise((r) => this.child.on('exit', (code) => r(code)));
    this.reader = new Reader(this.child.stdio[3]);
  }
  send(op, bytes) {
    const o = bytes ? { ...op, bytes: bytes.byteLength } : op;
    this.child.stdin.write(JSON.stringify(o) + '\n');
    if (bytes) this.child.stdin.write(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
  }
  async reply() {
    const r = JSON.parse(await this.reader.line());
    if (r.bytes > 0) r.data = await this.reader.exact(r.bytes);
    return r;
  }
  async call(op) { this.send(op); return this.reply(); }
}

const results = [];
function check(name, ok, detail = '') {
  results.push({ name, ok: !!ok });
  console.log(`${ok ? 'PASS' : 'FAIL'} ${name}${ok || !detail ? '' : `: ${detail}`}`);
}
const near = (a, b) => Math.abs(a - b) < 1e-4;
const pixel = (data, x, y, bytesPerRow) => [...new Float32Array(data.buffer, y * bytesPerRow + x * 16, 4)];
const show = (v) => JSON.stringify(v);

const COMPUTE_WGSL = `
override k: f32 = 2.0;
@group(0) @binding(0) var<storage, read_write> u: array<u32>;
@group(0) @binding(1) var<storage, read_write> f: array<f32>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) g: vec3u) {
  if (g.x < arrayLength(&u)) { u[g.x] = u[g.x] * u32(k); f[g.x] = f[g.x] * k; }
}`;
const RENDER_WGSL = `
override red: f32 = 0.0;
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
  var p = array<vec2f, 3>(vec2f(-1, -1), vec2f(1, -1), vec2f(-1, 1));
  return vec4f(p[i], 0, 1);
}
@fragment fn fs() -> @location(0) vec4f { return vec4f(red, 0.25, 0.0, 0.5); }`;
const VERTEX_STORAGE_WGSL = `
@group(0) @binding(0) var<storage, read> pos: array<vec2f>;
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f { return vec4f(pos[i], 0, 1); }
@fragment fn fs() -> @location(0) vec4f { return vec4f(1, 0, 0, 1); }`;

async function testBackend(backend) {
  const ex = new Executor(backend);
  const T = `[${backend}]`;
  const hello = JSON.parse(await ex.reader.line());
  check(`${T} hello`, hello.ok && hello.backend === backend && hello.limits.maxBufferSize > 0, show(hello));
  if (!hello.ok) return;
  const L = hello.limits;
  console.log(`${T} adapter: ${hello.adapter.description}; features: ${hello.features.join(' ')}`);
  console.log(`${T} limits: maxStorageBuffersPerShaderStage=${L.maxStorageBuffersPerShaderStage}` +
    ` maxStorageBuffersInVertexStage=${L.maxStorageBuffersInVertexStage}` +
    ` maxStorageBuffersInFragmentStage=${L.maxStorageBuffersInFragmentStage}`);

  // (a) compute: double a u32 and an f32 storage buffer, read back via MAP_READ staging.
  const N = 64;
  const u0 = Uint32Array.from({ length: N }, (_, i) => i + 1);
  const f0 = Float32Array.from({ length: N }, (_, i) => i * 0.5);
  ex.send({ op: 'createBuffer', id: 1, label: 'u', size: N * 4, usage: BU.STORAGE | BU.COPY_SRC | BU.COPY_DST }, u0);
  ex.send({ op: 'createBuffer', id: 2, label: 'f', size: N * 4, usage: BU.STORAGE | BU.COPY_SRC | BU.COPY_DST }, f0);
  ex.send({ op: 'createBuffer', id: 3, label: 'stage u', size: N * 4, usage: BU.MAP_READ | BU.COPY_DST });
  ex.send({ op: 'createBuffer', id: 4, label: 'stage f', size: N * 4, usage: BU.MAP_READ | BU.COPY_DST });
  ex.send({ op: 'createShaderModule', id: 10, label: 'double.wgsl', code: COMPUTE_WGSL });
  const storage = { type: 'storage' };
  ex.send({ op: 'createBindGroupLayout', id: 11, label: 'bgl', entries: [
    { binding: 0, visibility: STAGE.COMPUTE, buffer: storage }, { binding: 1, visibility: STAGE.COMPUTE, buffer: storage }] });
  ex.send({ op: 'createPipelineLayout', id: 12, label: 'pl', bindGroupLayouts: [11] });
  ex.send({ op: 'createComputePipeline', id: 13, label: 'double', layout: 12, module: 10, entryPoint: 'main', constants: [] });
  ex.send({ op: 'createComputePipeline', id: 14, label: 'triple', layout: 12, module: 10, entryPoint: 'main', constants: [['k', 3]] });
  ex.send({ op: 'createBindGroup', id: 15, label: 'bg', layout: 11, entries: [
    { binding: 0, buffer: 1, offset: 0 }, { binding: 1, buffer: 2, offset: 0, size: N * 4 }] });
  const runCompute = (pipeline) => ex.send({ op: 'submit', commands: [
    { cmd: 'computePass', steps: [{ step: 'setPipeline', pipeline }, { step: 'setBindGroup', index: 0, bindGroup: 15 },
      { step: 'dispatchWorkgroups', x: 1, y: 1, z: 1 }] },
    { cmd: 'copyBufferToBuffer', source: 1, sourceOffset: 0, destination: 3, destinationOffset: 0, size: N * 4 },
    { cmd: 'copyBufferToBuffer', source: 2, sourceOffset: 0, destination: 4, destinationOffset: 0, size: N * 4 }] });
  const readU32 = async (id) => { const r = await ex.call({ op: 'mapRead', buffer: id, size: N * 4 }); return [r, r.ok ? [...new Uint32Array(r.data.buffer)] : []]; };
  const readF32 = async (id) => { const r = await ex.call({ op: 'mapRead', buffer: id, size: N * 4 }); return [r, r.ok ? [...new Float32Array(r.data.buffer)] : []]; };
  runCompute(13);
  let [ru, u] = await readU32(3);
  let [rf, f] = await readF32(4);
  check(`${T} (a) compute doubles u32`, ru.ok && u.every((v, i) => v === 2 * (i + 1)) && ru.uncaptured.length === 0, show([ru.uncaptured, u.slice(0, 4)]));
  check(`${T} (a) compute doubles f32`, rf.ok && f.every((v, i) => v === i) && rf.uncaptured.length === 0, show([rf.uncaptured, f.slice(0, 4)]));

  // (c) override constant k = 3, after resetting u with writeBuffer.
  ex.send({ op: 'writeBuffer', buffer: 1, offset: 0 }, u0);
  runCompute(14);
  [ru, u] = await readU32(3);
  [rf, f] = await readF32(4);
  check(`${T} (c) override constant k=3`, ru.ok && rf.ok && u.every((v, i) => v === 3 * (i + 1)) && f.every((v, i) => v === 3 * i),
    show([ru.uncaptured, rf.uncaptured, u.slice(0, 4), f.slice(0, 4)]));

  // Timestamp queries, where the device has them.
  if (hello.features.includes('timestamp-query')) {
    ex.send({ op: 'createQuerySet', id: 20, label: 'ts', count: 2 });
    ex.send({ op: 'createBuffer', id: 21, label: 'ts resolve', size: 16, usage: BU.QUERY_RESOLVE | BU.COPY_SRC });
    ex.send({ op: 'createBuffer', id: 22, label: 'ts stage', size: 16, usage: BU.MAP_READ | BU.COPY_DST });
    ex.send({ op: 'submit', commands: [
      { cmd: 'computePass', timestampWrites: { querySet: 20, beginningOfPassWriteIndex: 0, endOfPassWriteIndex: 1 },
        steps: [{ step: 'setPipeline', pipeline: 13 }, { step: 'setBindGroup', index: 0, bindGroup: 15 }, { step: 'dispatchWorkgroups', x: 1 }] },
      { cmd: 'resolveQuerySet', querySet: 20, firstQuery: 0, queryCount: 2, destination: 21, destinationOffset: 0 },
      { cmd: 'copyBufferToBuffer', source: 21, sourceOffset: 0, destination: 22, destinationOffset: 0, size: 16 }] });
    const r = await ex.call({ op: 'mapRead', buffer: 22, size: 16 });
    const ts = r.ok ? [...new BigUint64Array(r.data.buffer)] : [];
    check(`${T} timestamp query`, r.ok && ts.length === 2 && ts[1] >= ts[0] && r.uncaptured.length === 0, show([r.uncaptured, ts.map(String)]));
  }

  // (b) render a triangle into rgba32float with one/one-minus-src-alpha blending.
  const W = 64, BPR = W * 16;
  const blend = { srcFactor: 'one', dstFactor: 'one-minus-src-alpha', operation: 'add' };
  const readTexture = (texture) => {
    ex.send({ op: 'submit', commands: [
      { cmd: 'copyTextureToBuffer', texture, buffer: 32, offset: 0, bytesPerRow: BPR, rowsPerImage: W, size: [W, W, 1] }] });
    return ex.call({ op: 'mapRead', buffer: 32, size: BPR * W });
  };
  const targetTexture = (id) => {
    ex.send({ op: 'createTexture', id, label: `rt${id}`, size: [W, W, 1], dimension: '2d', format: 'rgba32float',
      usage: TU.RENDER_ATTACHMENT | TU.COPY_SRC });
    ex.send({ op: 'createView', id: id + 1, texture: id });
  };
  targetTexture(30);
  ex.send({ op: 'createBuffer', id: 32, label: 'readback', size: BPR * W, usage: BU.MAP_READ | BU.COPY_DST });
  ex.send({ op: 'createShaderModule', id: 33, label: 'tri.wgsl', code: RENDER_WGSL });
  ex.send({ op: 'createPipelineLayout', id: 34, label: 'empty', bindGroupLayouts: [] });
  ex.send({ op: 'createRenderPipeline', id: 35, label: 'tri', layout: 34, module: 33, vertexEntry: 'vs', fragmentEntry: 'fs',
    constants: [['red', 0.5]], primitive: { topology: 'triangle-list', frontFace: 'ccw', cullMode: 'none' },
    target: { format: 'rgba32float', blend: { color: blend, alpha: blend }, writeMask: 0xf } });
  const clearValue = [0.2, 0.4, 0.6, 0.8];
  ex.send({ op: 'submit', commands: [{ cmd: 'renderPass', view: 31, clearValue,
    steps: [{ step: 'setPipeline', pipeline: 35 }, { step: 'draw', vertexCount: 3, instanceCount: 1, firstVertex: 0, firstInstance: 0 }] }] });
  let r = await readTexture(30);
  const drawn = r.data;
  const inside = r.ok ? pixel(r.data, 5, 58, BPR) : [], outside = r.ok ? pixel(r.data, 58, 5, BPR) : [];
  const want = [0.5 + 0.2 * 0.5, 0.25 + 0.4 * 0.5, 0.6 * 0.5, 0.5 + 0.8 * 0.5];
  check(`${T} (b) render + blend, pixel inside`, r.ok && r.uncaptured.length === 0 && want.every((v, i) => near(inside[i], v)),
    show([r.uncaptured, inside, want]));
  check(`${T} (b) render, pixel outside = clear`, r.ok && clearValue.every((v, i) => near(outside[i], v)), show(outside));

  // Same triangle via setIndexBuffer + drawIndexedIndirect: identical bytes.
  targetTexture(36);
  ex.send({ op: 'createBuffer', id: 38, label: 'index', size: 12, usage: BU.INDEX }, Uint32Array.of(0, 1, 2));
  ex.send({ op: 'createBuffer', id: 39, label: 'indirect', size: 20, usage: BU.INDIRECT }, Uint32Array.of(3, 1, 0, 0, 0));
  ex.send({ op: 'submit', commands: [{ cmd: 'renderPass', view: 37, clearValue, steps: [{ step: 'setPipeline', pipeline: 35 },
    { step: 'setIndexBuffer', buffer: 38, format: 'uint32', offset: 0 }, { step: 'drawIndexedIndirect', buffer: 39, offset: 0 }] }] });
  r = await readTexture(36);
  check(`${T} drawIndexedIndirect = draw`, r.ok && r.uncaptured.length === 0 && drawn && Buffer.compare(r.data, drawn) === 0, show(r.uncaptured));

  // A render pass without a clear value draws over what the view holds (loadOp 'load').
  ex.send({ op: 'submit', commands: [{ cmd: 'renderPass', view: 31,
    steps: [{ step: 'setPipeline', pipeline: 35 }, { step: 'draw', vertexCount: 3, instanceCount: 1, firstVertex: 0, firstInstance: 0 }] }] });
  r = await readTexture(30);
  const inside2 = r.ok ? pixel(r.data, 5, 58, BPR) : [], outside2 = r.ok ? pixel(r.data, 58, 5, BPR) : [];
  check(`${T} render pass without clear value keeps the view`, r.ok && r.uncaptured.length === 0
    && clearValue.every((v, i) => near(outside2[i], v)) && inside2.some((v, i) => !near(v, inside[i])), show([outside2, inside2]));

  // writeTexture round trip (4x4 rgba32float, tight rows in, 256-byte rows out).
  const texels = Float32Array.from({ length: 64 }, (_, i) => i / 8);
  ex.send({ op: 'createTexture', id: 40, label: 'small', size: [4, 4, 1], dimension: '2d', format: 'rgba32float', usage: TU.COPY_DST | TU.COPY_SRC });
  ex.send({ op: 'writeTexture', texture: 40, bytesPerRow: 64, rowsPerImage: 4, size: [4, 4, 1] }, texels);
  ex.send({ op: 'submit', commands: [{ cmd: 'copyTextureToBuffer', texture: 40, buffer: 32, offset: 0, bytesPerRow: 256, rowsPerImage: 4, size: [4, 4, 1] }] });
  r = await ex.call({ op: 'mapRead', buffer: 32, size: 1024 });
  const rows = r.ok ? [0, 1, 2, 3].flatMap((y) => [...new Float32Array(r.data.buffer, y * 256, 16)]) : [];
  check(`${T} writeTexture round trip`, r.ok && rows.every((v, i) => v === texels[i]), show([r.uncaptured, rows.slice(0, 4)]));

  // A 1 MiB upload spans many stdin chunks; it must come back byte for byte.
  const big = Uint8Array.from({ length: 1 << 20 }, (_, i) => (i * 7 + (i >> 10)) & 255);
  ex.send({ op: 'createBuffer', id: 45, label: 'big', size: big.length, usage: BU.COPY_SRC }, big);
  ex.send({ op: 'createBuffer', id: 46, label: 'big stage', size: big.length, usage: BU.MAP_READ | BU.COPY_DST });
  ex.send({ op: 'submit', commands: [{ cmd: 'copyBufferToBuffer', source: 45, sourceOffset: 0, destination: 46, destinationOffset: 0, size: big.length }] });
  r = await ex.call({ op: 'mapRead', buffer: 46, size: big.length });
  check(`${T} 1 MiB upload round trip`, r.ok && Buffer.compare(r.data, big) === 0, show(r.uncaptured));
  ex.send({ op: 'release', id: 45 });
  ex.send({ op: 'release', id: 46 });

  // Storage buffer read in a vertex shader (0 such buffers allowed in compatibility mode on some adapters).
  ex.send({ op: 'pushErrorScope' });
  ex.send({ op: 'createBuffer', id: 50, label: 'pos', size: 24, usage: BU.STORAGE }, Float32Array.of(-1, -1, 1, -1, -1, 1));
  ex.send({ op: 'createShaderModule', id: 51, label: 'vstorage.wgsl', code: VERTEX_STORAGE_WGSL });
  ex.send({ op: 'createBindGroupLayout', id: 52, label: 'vbgl', entries: [{ binding: 0, visibility: STAGE.VERTEX, buffer: { type: 'read-only-storage' } }] });
  ex.send({ op: 'createPipelineLayout', id: 53, label: 'vpl', bindGroupLayouts: [52] });
  ex.send({ op: 'createRenderPipeline', id: 54, label: 'vstorage', layout: 53, module: 51, vertexEntry: 'vs', fragmentEntry: 'fs',
    constants: [], primitive: { topology: 'triangle-list' }, target: { format: 'rgba32float' } });
  ex.send({ op: 'createBindGroup', id: 55, label: 'vbg', layout: 52, entries: [{ binding: 0, buffer: 50, offset: 0 }] });
  ex.send({ op: 'submit', commands: [{ cmd: 'renderPass', view: 31, clearValue: [0, 0, 0, 0], steps: [{ step: 'setPipeline', pipeline: 54 },
    { step: 'setBindGroup', index: 0, bindGroup: 55 }, { step: 'draw', vertexCount: 3 }] }] });
  const scope = await ex.call({ op: 'popErrorScope' });
  r = await readTexture(30);
  const vsWorks = scope.ok && scope.error === null && r.ok && near(pixel(r.data, 5, 58, BPR)[0], 1);
  console.log(`${T} storage buffer in vertex stage: ${vsWorks ? 'works' : `fails: ${String(scope.error).split('\n')[0]}`}`);
  check(`${T} vertex-stage storage works iff maxStorageBuffersInVertexStage > 0`, vsWorks === (L.maxStorageBuffersInVertexStage > 0),
    show([scope.error, r.uncaptured]));

  // (d) a WGSL syntax error shows up as "<label>:line:col: ..." in the next reply.
  ex.send({ op: 'createShaderModule', id: 60, label: 'bad.wgsl', code: '// line 1\n@compute @workgroup_size(1)\nfn main( {\n}\n' });
  r = await ex.call({ op: 'wait' });
  check(`${T} (d) WGSL error with line:col`, r.ok && r.uncaptured.some((m) => /^bad\.wgsl:3:\d+: /.test(m)), show(r.uncaptured));

  // (e) error scopes: a validation error is captured by the scope, not uncaptured.
  ex.send({ op: 'pushErrorScope' });
  ex.send({ op: 'createBuffer', id: 61, label: 'bad usage', size: 16, usage: BU.MAP_READ | BU.STORAGE });
  r = await ex.call({ op: 'popErrorScope' });
  check(`${T} (e) popErrorScope returns the validation error`, r.ok && typeof r.error === 'string' && r.error.length > 0 && r.uncaptured.length === 0,
    show([r.error, r.uncaptured]));
  ex.send({ op: 'pushErrorScope' });
  ex.send({ op: 'createBuffer', id: 62, label: 'fine', size: 16, usage: BU.COPY_DST });
  r = await ex.call({ op: 'popErrorScope' });
  check(`${T} (e) popErrorScope without error is null`, r.ok && r.error === null, show(r));
  r = await ex.call({ op: 'popErrorScope' });
  check(`${T} popErrorScope on an empty stack replies ok:false`, r.ok === false && typeof r.error === 'string', show(r));
  // Outside a scope the error reaches the next reply's uncaptured list (also one found at submit).
  ex.send({ op: 'createBuffer', id: 63, label: 'bad usage 2', size: 16, usage: BU.MAP_READ | BU.STORAGE });
  ex.send({ op: 'submit', commands: [{ cmd: 'copyBufferToBuffer', source: 1, sourceOffset: 0, destination: 3, destinationOffset: 0, size: 1 << 20 }] });
  r = await ex.call({ op: 'wait' });
  check(`${T} uncaptured validation errors reach the next reply`, r.ok && r.uncaptured.length >= 2, show(r.uncaptured));

  // (f) release: destroyed and forgotten; later references are reported, not fatal.
  for (const id of [1, 3, 30, 31, 10, 35].concat(hello.features.includes('timestamp-query') ? [20] : [])) ex.send({ op: 'release', id });
  r = await ex.call({ op: 'mapRead', buffer: 3, size: 16 });
  check(`${T} (f) mapRead of a released buffer: ok:false + message`, r.ok === false && r.bytes === 0 &&
    r.uncaptured.some((m) => m.startsWith('mapRead: unknown id 3')), show(r));
  runCompute(13);
  ex.send({ op: 'frobnicate' });
  ex.child.stdin.write('{not json\n');
  r = await ex.call({ op: 'wait' });
  check(`${T} (f) stale ids, unknown ops and bad JSON are reported`, r.ok && r.uncaptured.some((m) => m.startsWith('submit: unknown id')) &&
    r.uncaptured.includes('frobnicate: unknown op') && r.uncaptured.some((m) => m.startsWith('parse:')), show(r.uncaptured));
  ex.send({ op: 'writeBuffer', buffer: 2, offset: 0 }, f0);
  ex.send({ op: 'submit', commands: [{ cmd: 'copyBufferToBuffer', source: 2, sourceOffset: 0, destination: 4, destinationOffset: 0, size: N * 4 }] });
  [rf, f] = await readF32(4);
  check(`${T} (f) executor still works after errors`, rf.ok && rf.uncaptured.length === 0 && f.every((v, i) => v === f0[i]), show(rf.uncaptured));

  ex.child.stdin.end();
  const code = await ex.exited;
  check(`${T} EOF exits 0`, code === 0, `exit ${code}; stderr: ${ex.stderr.slice(-2000)}`);
  console.log(`${T} stdout bytes from Dawn: ${ex.stdout.length}${ex.stdout ? `: ${show(ex.stdout.slice(0, 300))}` : ''}`);
}

const backends = process.argv.slice(2).length ? process.argv.slice(2) : ['vulkan', 'opengles'];
for (const b of backends) {
  let timer;
  try {
    await Promise.race([testBackend(b), new Promise((_, rej) => { timer = setTimeout(() => rej(new Error('timed out after 180 s')), 180000); })]);
  } catch (e) {
    check(`[${b}] ran to the end`, false, e.message);
  } finally {
    clearTimeout(timer);
  }
}
const failed = results.filter((r) => !r.ok).length;
console.log(`${failed ? 'FAIL' : 'PASS'}: ${results.length - failed}/${results.length} checks passed (${backends.join(', ')})`);
process.exit(failed ? 1 : 0);
