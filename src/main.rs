use std::process::ExitCode;

fn main() -> ExitCode {
    // Before any thread starts: it sets an environment variable (see its docs).
    ptkit::gpu::headless::quiet_wayland_probe();
    ptkit::cli::main()
}
