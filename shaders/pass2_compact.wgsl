// Compaction before pass 2's draw (docs/gpu.md "Compacted draw"): three indices per fan
// triangle a record needs, in record order (= visibility order), so the indexed draw
// sends Σ n_tri triangles instead of 4 per tet and shades each fan vertex once.
// Appended to common.wgsl + pass2_raster.wgsl (group 0 is a compute-only layout over
// pass 2's bindings 3 and 7: records, draw hints). Rust side: `ptkit::gpu::compact`.
//
// Three dispatches per chunk, 256 records per workgroup of `count_main` and
// `scatter_main`, each invocation taking RECORDS_PER_INVOCATION consecutive records:
// llvmpipe runs a workgroup's SIMD rows as coroutines that all switch at every barrier, a
// cost above the scan's arithmetic (docs/performance.md "Lavapipe's costs and what they shaped").
// 1. `count_main`: per record, n = its triangle count (0 when discarded or, with the
//    frustum cull, when pass 1 found its fan off the viewport), the hull's winding bit
//    (pass 1's `draw_flags`), and an exclusive prefix sum of n inside the workgroup's
//    256 records; workgroup totals go to `block_sums`.
// 2. `scan_blocks_main` (one workgroup): exclusive prefix sum of the block totals, in
//    place, and the indexed indirect draw's arguments (3·total indices, 1 instance).
// 3. `scatter_main`: record i writes its n triangles at block_sums[block] + its offset:
//    (5i, 5i+1+k, 5i+1+(k+1)%4) for triangle k, the last two swapped when the hull
//    winds negatively (the vertex ids of `raster_compact_vs`).

// Rust twin: `ptkit::gpu::layout::CompactParams`.
struct CompactParams {
    // Records in the chunk.
    count: u32,
    // 1: drop tets whose fan lies outside the viewport.
    frustum: u32,
    _pad: vec2<u32>,
}

// Records per workgroup of `count_main` and `scatter_main` (Rust: `gpu::layout::SCAN_GROUP`).
const SCAN_GROUP: u32 = 256u;
const RECORDS_PER_INVOCATION: u32 = 4u;
// Invocations per workgroup of `count_main` and `scatter_main`.
const RECORD_GROUP: u32 = 64u;

@group(1) @binding(0) var<storage, read> compact: CompactParams;
// Per record: (exclusive offset in its workgroup) << 4 | negative << 3 | n.
@group(1) @binding(1) var<storage, read_write> scan: array<u32>;
// Per workgroup of records: its total, then (after `scan_blocks_main`) its first triangle.
@group(1) @binding(2) var<storage, read_write> block_sums: array<u32>;
// The draw's index buffer: three vertex ids per triangle.
@group(1) @binding(3) var<storage, read_write> indices_out: array<u32>;
// wgpu's DrawIndexedIndirectArgs: index_count, instance_count, first_index,
// base_vertex, first_instance.
@group(1) @binding(4) var<storage, read_write> draw_args: array<u32, 5>;

var<workgroup> partial: array<u32, SCAN_GROUP>;

// Inclusive prefix sum of `partial[0..width]` across a workgroup of `width`
// invocations (Hillis–Steele); every invocation must call it.
fn scan_workgroup(lid: u32, width: u32) {
    for (var d = 1u; d < width; d = d << 1u) {
        var v = 0u;
        if lid >= d {
            v = partial[lid - d];
        }
        workgroupBarrier();
        partial[lid] += v;
        workgroupBarrier();
    }
}

@compute @workgroup_size(64)
fn count_main(
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let first = wid.x * SCAN_GROUP + lid.x * RECORDS_PER_INVOCATION;
    // n and the winding bit of each of this invocation's records.
    var mine = array<u32, RECORDS_PER_INVOCATION>();
    var total = 0u;
    for (var k = 0u; k < RECORDS_PER_INVOCATION; k++) {
        let i = first + k;
        if i < compact.count {
            var n = fan_size(records[i].class_id);
            let flags = draw_flags[i];
            if compact.frustum != 0u && (flags & DRAW_OFF_VIEWPORT) != 0u {
                n = 0u;
            }
            var negative = 0u;
            if n > 0u && (flags & DRAW_HULL_NEGATIVE) != 0u {
                negative = 1u;
            }
            mine[k] = (negative << 3u) | n;
            total += n;
        }
    }
    partial[lid.x] = total;
    workgroupBarrier();
    scan_workgroup(lid.x, RECORD_GROUP);
    var offset = partial[lid.x] - total;
    for (var k = 0u; k < RECORDS_PER_INVOCATION; k++) {
        let i = first + k;
        if i < compact.count {
            scan[i] = (offset << 4u) | mine[k];
            offset += mine[k] & 7u;
        }
    }
    if lid.x == RECORD_GROUP - 1u {
        block_sums[wid.x] = partial[lid.x];
    }
}

@compute @workgroup_size(256)
fn scan_blocks_main(@builtin(local_invocation_id) lid: vec3<u32>) {
    let blocks = (compact.count + SCAN_GROUP - 1u) / SCAN_GROUP;
    let per = (blocks + SCAN_GROUP - 1u) / SCAN_GROUP;
    let first = lid.x * per;
    let last = min(first + per, blocks);
    var sum = 0u;
    for (var b = first; b < last; b++) {
        sum += block_sums[b];
    }
    partial[lid.x] = sum;
    workgroupBarrier();
    scan_workgroup(lid.x, SCAN_GROUP);
    var run = partial[lid.x] - sum;
    for (var b = first; b < last; b++) {
        let v = block_sums[b];
        block_sums[b] = run;
        run += v;
    }
    if lid.x == SCAN_GROUP - 1u {
        draw_args[0] = 3u * partial[lid.x];
        draw_args[1] = 1u;
        draw_args[2] = 0u;
        draw_args[3] = 0u;
        draw_args[4] = 0u;
    }
}

@compute @workgroup_size(64)
fn scatter_main(
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let first = wid.x * SCAN_GROUP + lid.x * RECORDS_PER_INVOCATION;
    for (var r = 0u; r < RECORDS_PER_INVOCATION; r++) {
        let i = first + r;
        if i >= compact.count {
            return;
        }
        let s = scan[i];
        let n = s & 7u;
        let base = block_sums[wid.x] + (s >> 4u);
        let negative = ((s >> 3u) & 1u) != 0u;
        let thick = 5u * i;
        for (var k = 0u; k < n; k++) {
            let a = thick + 1u + k;
            let b = thick + 1u + (k + 1u) % 4u;
            let t = 3u * (base + k);
            indices_out[t] = thick;
            indices_out[t + 1u] = select(a, b, negative);
            indices_out[t + 2u] = select(b, a, negative);
        }
    }
}
