//! L1 for pass 1 alone: `shaders/pass1_classify.wgsl` run on a wgpu adapter (lavapipe
//! in CI) against its f64 CPU twin `ptkit::cpu::pass1_classify::classify`.
//!
//! No adapter is a failure; `PTKIT_SKIP_GPU=1` skips loudly (the project-wide rule). Classes must be equal except where a test lies within the f32 error
//! bound of zero (`ptkit::check::f32_bounds::f32_test_error_bound`): there the GPU's row must be one
//! of `ptkit::table::rows_within`, with that row's class (docs/classification.md).

use bytemuck::Zeroable;
use ptkit::check::f32_bounds::f32_test_error_bound;
use ptkit::cpu::pass1_classify;
use ptkit::gpu::layout::{CameraUniform, Pass1Params, TetRecordGpu, PASS1_WORKGROUP_SIZE};
use ptkit::gpu::shaders::pass1_source;
use ptkit::table::{classification_table, packed_classification_table, rows_within, table_rows};
use ptkit_reference::{Camera, Projection};
use rand::{Rng, SeedableRng};
use wgpu::util::DeviceExt;

fn device() -> Option<(wgpu::Device, wgpu::Queue, String)> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .ok()?;
    let name = format!(
        "{} ({:?})",
        adapter.get_info().name,
        adapter.get_info().backend
    );
    let (device, queue) =
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default())).ok()?;
    Some((device, queue, name))
}

/// Runs pass 1 over all tets (identity visibility order) and reads the records back.
fn run_pass1(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    cam: &Camera,
    vertices: &[[f32; 4]],
    tets: &[[u32; 4]],
) -> Vec<TetRecordGpu> {
    let n = tets.len();
    let params = Pass1Params {
        camera: CameraUniform::from_camera(cam),
        count: n as u32,
        page_first: 0,
        page_len: n as u32,
        _pad: 0,
    };
    let order: Vec<u32> = (0..n as u32).collect();
    let init = |label: &str, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
    };
    let storage = wgpu::BufferUsages::STORAGE;
    let b_params = init(
        "params",
        bytemuck::bytes_of(&params),
        wgpu::BufferUsages::STORAGE,
    );
    let b_vertices = init("vertices", bytemuck::cast_slice(vertices), storage);
    let b_tets = init("tets", bytemuck::cast_slice(tets), storage);
    let b_table = init(
        "table",
        bytemuck::cast_slice(packed_classification_table()),
        storage,
    );
    let b_order = init("order", bytemuck::cast_slice(&order), storage);
    let size = (n * std::mem::size_of::<TetRecordGpu>()) as u64;
    let b_records = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("records"),
        size,
        usage: storage | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let b_chunk_tets = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("chunk tets"),
        size: (n * 16) as u64,
        usage: storage,
        mapped_at_creation: false,
    });
    let b_draw_flags = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("draw flags"),
        size: (n * 4) as u64,
        usage: storage,
        mapped_at_creation: false,
    });
    let b_read = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("read back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("pass1"),
        source: wgpu::ShaderSource::Wgsl(pass1_source().into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("pass1"),
        layout: None,
        module: &module,
        entry_point: Some("classify_main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let buffers = [
        &b_params,
        &b_vertices,
        &b_tets,
        &b_table,
        &b_order,
        &b_records,
        &b_chunk_tets,
        &b_draw_flags,
    ];
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("pass1"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &entries,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups((n as u32).div_ceil(PASS1_WORKGROUP_SIZE), 1, 1);
    }
    encoder.copy_buffer_to_buffer(&b_records, 0, &b_read, 0, size);
    queue.submit([encoder.finish()]);
    b_read
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.expect("map"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let view = b_read.slice(..).get_mapped_range().expect("mapped");
    let mut out = vec![TetRecordGpu::zeroed(); n];
    bytemuck::cast_slice_mut(&mut out).copy_from_slice(&view);
    out
}

/// Tets: every valid row's integer witness scaled into the image, then random ones.
fn mesh(rng: &mut rand_chacha::ChaCha8Rng) -> (Vec<[f32; 4]>, Vec<[u32; 4]>) {
    let mut vertices = Vec::new();
    let mut tets = Vec::new();
    for info in table_rows().iter().filter(|r| r.gpu.class_id != 0) {
        let w = info.witness.expect("witness");
        let base = vertices.len() as u32;
        for (i, v) in w.iter().enumerate() {
            // World y = −screen y keeps the orientation under the y-down screen.
            vertices.push([
                v[0] as f32 * 4.0,
                -(v[1] as f32) * 4.0,
                i as f32 - 1.5,
                i as f32,
            ]);
        }
        tets.push([base, base + 1, base + 2, base + 3]);
    }
    for _ in 0..20_000 {
        let base = vertices.len() as u32;
        let c: [f32; 3] = std::array::from_fn(|_| rng.random_range(-0.8..0.8));
        for _ in 0..4 {
            let p: [f32; 3] = std::array::from_fn(|k| c[k] + rng.random_range(-0.2..0.2));
            vertices.push([p[0], p[1], p[2], rng.random_range(0.0..1.0)]);
        }
        tets.push([base, base + 1, base + 2, base + 3]);
    }
    (vertices, tets)
}

#[test]
fn pass1_on_the_gpu_equals_the_cpu_twin() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED pass1_on_the_gpu_equals_the_cpu_twin: PTKIT_SKIP_GPU=1");
        return;
    }
    let Some((device, queue, name)) = device() else {
        panic!(
            "no wgpu adapter (install lavapipe: apt-get install mesa-vulkan-drivers libvulkan1; \
             PTKIT_SKIP_GPU=1 skips GPU tests)"
        );
    };
    println!("adapter: {name}");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (vertices, tets) = mesh(&mut rng);
    let cams = [
        // Top-down, 1 px per unit for the witnesses (kept exact in f32), then fitted views.
        Camera::look_at(
            [0.0, 0.0, 50.0],
            [0.0; 3],
            [0.0, 1.0, 0.0],
            64,
            64,
            Projection::Orthographic { half_height: 32.0 },
        ),
        Camera::fit(([-1.0; 3], [1.0; 3]), 30.0, 20.0, 1.0, 512, 512, false),
        Camera::fit(([-1.0; 3], [1.0; 3]), 210.0, -35.0, 1.3, 640, 480, true),
    ];
    for (ci, cam) in cams.iter().enumerate() {
        let gpu = run_pass1(&device, &queue, cam, &vertices, &tets);
        let (mut exact, mut near, mut near_differ, mut worst) =
            (0usize, 0usize, 0usize, [0.0f64; 4]);
        for (t, (tet, g)) in tets.iter().zip(&gpu).enumerate() {
            let p = tet.map(|v| {
                let x = vertices[v as usize];
                [x[0] as f64, x[1] as f64, x[2] as f64]
            });
            let s = tet.map(|v| vertices[v as usize][3] as f64);
            let cpu = pass1_classify::classify(cam, &p, &s, classification_table());
            let q = p.map(|v| cam.project(v));
            let scr = q.map(|v| [v[0], v[1]]);
            let c = pass1_classify::orientation_tests(&scr);
            let m = scr.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            let eps = f32_test_error_bound(m);
            let near_zero = c.iter().any(|x| x.abs() <= eps);
            if near_zero {
                near += 1;
                let ok = rows_within(c, eps);
                assert!(
                    ok.contains(&(g.row as usize)),
                    "cam {ci} tet {t}: row {} not in {ok:?}",
                    g.row
                );
                assert_eq!(g.class_id, classification_table()[g.row as usize].class_id);
                if g.class_id != cpu.class_id {
                    near_differ += 1;
                }
                if g.class_id == 0 || cpu.class_id == 0 {
                    // Dropped or kept on one side only: the projection is an ε-sliver.
                    let twice_area: f64 = c.iter().map(|x| x.abs()).sum::<f64>() / 2.0;
                    assert!(
                        twice_area <= 4.0 * eps,
                        "cam {ci} tet {t}: area {twice_area} eps {eps}"
                    );
                    continue;
                }
            } else {
                exact += 1;
                assert_eq!(
                    (g.row, g.class_id),
                    (cpu.row, cpu.class_id),
                    "cam {ci} tet {t}"
                );
                assert_eq!(g.fan, cpu.fan, "cam {ci} tet {t}");
            }
            if cpu.class_id == 0 {
                continue;
            }
            // f32 vs f64: relative to the magnitudes involved; the crossing is
            // ill-conditioned by |w||d13|/|den|, so scale by that ratio.
            // Near-degenerate tets included: min |cᵢ| is then tiny and the bound wide,
            // so for them this is a sanity check, not a gate (docs/classification.md).
            let den = c.iter().fold(f64::INFINITY, |a, x| a.min(x.abs()));
            let cond = (4.0 * m * m / den).max(1.0);
            let u32f = f64::powi(2.0, -24);
            let extent = p.iter().flatten().fold(1.0f64, |a, x| a.max(x.abs()));
            let errs = [
                (g.thick_vertex[0] as f64 - cpu.thick_vertex[0])
                    .abs()
                    .max((g.thick_vertex[1] as f64 - cpu.thick_vertex[1]).abs())
                    / (m * cond * u32f),
                (g.thickness as f64 - cpu.thickness).abs() / (extent * cond * u32f),
                (g.s_front as f64 - cpu.s_front)
                    .abs()
                    .max((g.s_back as f64 - cpu.s_back).abs())
                    / (cond * u32f),
                (g.depth_key as f64 - cpu.depth_key).abs()
                    / (cam.project([0.0; 3])[2].abs().max(extent) * u32f),
            ];
            for k in 0..4 {
                worst[k] = worst[k].max(errs[k]);
            }
            // 256 ulps of the conditioned magnitude: f32 arithmetic chains here are < 30
            // operations, each ≤ 1 ulp, so this leaves an 8× margin.
            assert!(
                errs.iter().all(|&e| e <= 256.0),
                "cam {ci} tet {t}: errors in ulps {errs:?}\n gpu {g:?}\n cpu {cpu:?}"
            );
        }
        println!(
            "camera {ci}: {exact} tets compared exactly, {near} near-degenerate accepted by rows_within \
             ({near_differ} with another class than the CPU twin); \
             worst error in conditioned f32 ulps: thick vertex {:.1}, thickness {:.1}, scalars {:.1}, depth key {:.1}",
            worst[0], worst[1], worst[2], worst[3]
        );
    }
}
