//! The integration tests, one binary: every module here was its own `tests/*.rs` target.
//! One binary links once instead of thirty times (each link of wgpu + naga in debug is
//! ~200 MB and a minute), which is what ran CI's disk and clock out. Filter as before:
//! `cargo test --test suite io_datasets::`. `tests/gpu_no_adapter.rs` stays its own
//! binary because it changes the process environment.

mod gpu_support;

mod architecture_doc;
mod check_datasets;
mod check_eye_inside;
mod check_mutants;
mod check_perspective_chord;
mod check_planted;
mod check_viewport_edge;
mod cli_info;
mod cli_integrate;
mod compare_cli;
mod compare_metrics;
mod fuzz_cli;
mod fuzz_families;
mod fuzz_fixtures;
mod fuzz_gpu;
mod gpu_coverage_probe;
mod gpu_cull;
mod gpu_dawn;
mod gpu_draw;
mod gpu_half_target;
mod gpu_pipeline;
mod gpu_shader_dir;
mod gpu_split;
mod gpu_swiftshader;
mod gpu_vs_raycast;
mod image_io_files;
mod io_bad_input;
mod io_cli_args;
mod io_datasets;
mod io_roundtrip;
mod io_synth;
mod oracle_f64;
mod order_exact;
mod order_gpu;
mod order_gpu_sort;
mod order_sort_time;
mod order_table;
mod report_cli;
mod report_metrics;
mod report_orders;
mod report_screenshot;
mod table_cli;
mod table_gpu;
mod table_props;
mod tf_io;
mod view_xvfb;
