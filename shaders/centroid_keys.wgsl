// Centroid sort keys on the GPU: the key of every tet of one page of the resident tet
// buffer, and the identity as the values the radix sort carries along.
//
// Exact integer arithmetic only, so the keys equal the CPU's bit for bit (an f32 depth
// would round, and may fuse multiply-adds, differently on each device). The key is
// defined in `src/order/centroid.rs` (`CentroidKey`, the CPU twin of this file):
// q = floor(p * 2^k) per coordinate, S = sum of the four q (four times the centroid);
// orthographic K = F . S (F = forward * 2^30), perspective K = |S - E|^2 (E = 4 eye 2^k);
// key = the high word of K (orthographic: of K + 2^63), inverted: farthest first.
// Rust twin of CentroidKeyParams: `ptkit::gpu::layout::CentroidKeyParams`.

struct CentroidKeyParams {
    page_first: u32,
    page_len: u32,
    perspective: u32,
    scale_exp: i32,
    dir_or_eye: vec4<i32>,
}

@group(0) @binding(0) var<storage, read> params: CentroidKeyParams;
@group(0) @binding(1) var<storage, read> vertices: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> page: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read_write> keys: array<u32>;
@group(0) @binding(4) var<storage, read_write> vals: array<u32>;

// A 64-bit integer as two words.
struct U64 {
    hi: u32,
    lo: u32,
}

// floor(p * 2^k) from the bits of p (`quantise_bits` in src/order/centroid.rs); the
// host picks k so that |p| * 2^k < 2^28 for every vertex.
fn quantise(p: f32, k: i32) -> i32 {
    let bits = bitcast<u32>(p);
    let e = i32((bits >> 23u) & 0xffu);
    var mant = bits & 0x7fffffu;
    var ex = e;
    if e == 0 {
        ex = 1;
    } else {
        mant = mant | 0x800000u;
    }
    // |p| = mant * 2^s
    let s = ex - 150 + k;
    var mag = 0u;
    var frac = false;
    if s >= 0 {
        mag = mant << u32(s);
    } else if s > -32 {
        let r = u32(-s);
        mag = mant >> r;
        frac = (mant & ((1u << r) - 1u)) != 0u;
    } else {
        frac = mant != 0u;
    }
    if (bits >> 31u) == 1u {
        return -i32(mag) - select(0, 1, frac);
    }
    return i32(mag);
}

// a * b for unsigned words, as 64 bits (16-bit limbs).
fn mul_wide(a: u32, b: u32) -> U64 {
    let a0 = a & 0xffffu;
    let a1 = a >> 16u;
    let b0 = b & 0xffffu;
    let b1 = b >> 16u;
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let p11 = a1 * b1;
    let mid = (p00 >> 16u) + (p01 & 0xffffu) + (p10 & 0xffffu);
    return U64(p11 + (p01 >> 16u) + (p10 >> 16u) + (mid >> 16u), (mid << 16u) | (p00 & 0xffffu));
}

fn add64(a: U64, b: U64) -> U64 {
    let lo = a.lo + b.lo;
    return U64(a.hi + b.hi + select(0u, 1u, lo < a.lo), lo);
}

// a * b for signed words, as a two's-complement 64-bit integer.
fn mul_signed(a: i32, b: i32) -> U64 {
    // bitcast(-x) is |x| for every i32, i32 minimum included (wrapping negation).
    let ua = select(bitcast<u32>(a), bitcast<u32>(-a), a < 0);
    let ub = select(bitcast<u32>(b), bitcast<u32>(-b), b < 0);
    let m = mul_wide(ua, ub);
    if (a < 0) != (b < 0) {
        let lo = ~m.lo + 1u;
        return U64(~m.hi + select(0u, 1u, lo == 0u), lo);
    }
    return m;
}

fn centroid_key(t: vec4<u32>) -> u32 {
    var s = vec3<i32>(0);
    for (var i = 0u; i < 4u; i++) {
        let p = vertices[t[i]].xyz;
        s += vec3<i32>(
            quantise(p.x, params.scale_exp),
            quantise(p.y, params.scale_exp),
            quantise(p.z, params.scale_exp),
        );
    }
    let e = params.dir_or_eye.xyz;
    var k = U64(0u, 0u);
    if params.perspective != 0u {
        let d = s - e;
        for (var a = 0; a < 3; a++) {
            let m = bitcast<u32>(select(d[a], -d[a], d[a] < 0));
            k = add64(k, mul_wide(m, m));
        }
        return ~k.hi;
    }
    for (var a = 0; a < 3; a++) {
        k = add64(k, mul_signed(e[a], s[a]));
    }
    return ~(k.hi ^ 0x80000000u);
}

@compute @workgroup_size(256)
fn keys_main(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    // Grid-stride: a page may hold more tets than one dispatch has invocations.
    let stride = groups.x * 256u;
    for (var i = gid.x; i < params.page_len; i += stride) {
        let t = params.page_first + i;
        keys[t] = centroid_key(page[i]);
        vals[t] = t;
    }
}
