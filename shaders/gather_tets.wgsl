// Gathers one chunk's tets, in visibility order, out of the resident tet buffer.
//
// The resident tet buffer may exceed one storage binding (lavapipe: 128 MiB, i.e.
// 8M tets), and a chunk's tets can sit anywhere in it, so the host binds it one page
// at a time and this pass copies the entries that fall in the bound page.
// Rust twin of GatherParams: `ptkit::gpu::layout::GatherParams`.

struct GatherParams {
    page_first: u32,
    page_len: u32,
    count: u32,
    _pad: u32,
}

@group(0) @binding(0) var<storage, read> params: GatherParams;
@group(0) @binding(1) var<storage, read> page: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<storage, read_write> chunk_tets: array<vec4<u32>>;

@compute @workgroup_size(64)
fn gather_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.count {
        return;
    }
    let t = order[i];
    if t >= params.page_first && t - params.page_first < params.page_len {
        chunk_tets[i] = page[t - params.page_first];
    }
}
