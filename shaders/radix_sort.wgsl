// Stable LSD radix sort of (key, value) pairs, 4 bits per pass (16 bins), in three
// kernels per pass: per-block digit histograms, one exclusive scan of all of them
// (digit-major, so a digit's slots for block b follow those of blocks < b), and a
// scatter. Stable because each thread owns a contiguous run of its block's elements
// and walks it in order; so ties keep the value (tet id) order the key pass wrote.
//
// `mode` 1 replaces the digit by a bit of `mask` at the value (a tet's "culled"
// bit): one such pass is a stable partition, drawn tets first.
//
// Sizes within WebGPU's default limits: 256 invocations, 9.3 KiB of workgroup memory (of 16 KiB).
// Rust twin of SortParams: `ptkit::gpu::layout::SortParams`.

struct SortParams {
    n: u32,
    blocks: u32,
    shift: u32,
    mode: u32,
}

const WG: u32 = 256u;
// Elements per thread; a block is WG * ITEMS = 4096 elements, so 16-bit counters hold
// any count of one block.
const ITEMS: u32 = 16u;
const BLOCK: u32 = 4096u;
const BINS: u32 = 16u;

@group(0) @binding(0) var<storage, read> params: SortParams;
@group(0) @binding(1) var<storage, read> keys_in: array<u32>;
@group(0) @binding(2) var<storage, read> vals_in: array<u32>;
@group(0) @binding(3) var<storage, read_write> keys_out: array<u32>;
@group(0) @binding(4) var<storage, read_write> vals_out: array<u32>;
// Per (digit, block) count, then (after scan_main) its first slot in the output.
@group(0) @binding(5) var<storage, read_write> hist: array<u32>;
@group(0) @binding(6) var<storage, read> mask: array<u32>;

var<workgroup> bins: array<atomic<u32>, 16>;
// Per thread, its 16 digit counts packed two per word (16 bits each).
var<workgroup> packed: array<vec4<u32>, 512>;
var<workgroup> totals: array<u32, 256>;

fn digit(i: u32) -> u32 {
    if params.mode == 1u {
        let v = vals_in[i];
        return (mask[v >> 5u] >> (v & 31u)) & 1u;
    }
    return (keys_in[i] >> params.shift) & 15u;
}

@compute @workgroup_size(256)
fn histogram_main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    if lid < BINS {
        atomicStore(&bins[lid], 0u);
    }
    workgroupBarrier();
    let start = wid.x * BLOCK;
    for (var j = 0u; j < ITEMS; j++) {
        let i = start + j * WG + lid;
        if i < params.n {
            atomicAdd(&bins[digit(i)], 1u);
        }
    }
    workgroupBarrier();
    if lid < BINS {
        hist[lid * params.blocks + wid.x] = atomicLoad(&bins[lid]);
    }
}

// Exclusive scan of `totals` across the workgroup (Hillis-Steele); returns this
// thread's exclusive prefix.
fn scan_totals(lid: u32, own: u32) -> u32 {
    totals[lid] = own;
    workgroupBarrier();
    for (var off = 1u; off < WG; off <<= 1u) {
        var v = totals[lid];
        if lid >= off {
            v += totals[lid - off];
        }
        workgroupBarrier();
        totals[lid] = v;
        workgroupBarrier();
    }
    return totals[lid] - own;
}

// One workgroup over all 16 * blocks counts: each thread scans a contiguous segment.
@compute @workgroup_size(256)
fn scan_main(@builtin(local_invocation_index) lid: u32) {
    let len = BINS * params.blocks;
    let seg = (len + WG - 1u) / WG;
    let a = min(lid * seg, len);
    let b = min(a + seg, len);
    var sum = 0u;
    for (var i = a; i < b; i++) {
        sum += hist[i];
    }
    var run = scan_totals(lid, sum);
    for (var i = a; i < b; i++) {
        let c = hist[i];
        hist[i] = run;
        run += c;
    }
}

@compute @workgroup_size(256)
fn scatter_main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    let start = wid.x * BLOCK + lid * ITEMS;
    var count: array<u32, 16>;
    for (var d = 0u; d < BINS; d++) {
        count[d] = 0u;
    }
    for (var j = 0u; j < ITEMS; j++) {
        let i = start + j;
        if i < params.n {
            count[digit(i)] += 1u;
        }
    }
    // Exclusive scan of the packed counts over the threads (no carry crosses a
    // 16-bit lane: a block's count of one digit is at most 4096).
    var lo = vec4<u32>(
        count[0] | (count[1] << 16u),
        count[2] | (count[3] << 16u),
        count[4] | (count[5] << 16u),
        count[6] | (count[7] << 16u),
    );
    var hi = vec4<u32>(
        count[8] | (count[9] << 16u),
        count[10] | (count[11] << 16u),
        count[12] | (count[13] << 16u),
        count[14] | (count[15] << 16u),
    );
    let own_lo = lo;
    let own_hi = hi;
    packed[2u * lid] = lo;
    packed[2u * lid + 1u] = hi;
    workgroupBarrier();
    for (var off = 1u; off < WG; off <<= 1u) {
        var a = packed[2u * lid];
        var b = packed[2u * lid + 1u];
        if lid >= off {
            a += packed[2u * (lid - off)];
            b += packed[2u * (lid - off) + 1u];
        }
        workgroupBarrier();
        packed[2u * lid] = a;
        packed[2u * lid + 1u] = b;
        workgroupBarrier();
    }
    let ex_lo = packed[2u * lid] - own_lo;
    let ex_hi = packed[2u * lid + 1u] - own_hi;
    var slot: array<u32, 16>;
    for (var d = 0u; d < BINS; d++) {
        let w = select(ex_hi[(d & 7u) >> 1u], ex_lo[(d & 7u) >> 1u], d < 8u);
        let before = (w >> (16u * (d & 1u))) & 0xffffu;
        slot[d] = hist[d * params.blocks + wid.x] + before;
    }
    for (var j = 0u; j < ITEMS; j++) {
        let i = start + j;
        if i < params.n {
            let d = digit(i);
            let dst = slot[d];
            slot[d] = dst + 1u;
            keys_out[dst] = keys_in[i];
            vals_out[dst] = vals_in[i];
        }
    }
}
