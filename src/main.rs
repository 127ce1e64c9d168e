use std::process::ExitCode;

fn main() -> ExitCode {
    ptkit::cli::main()
}
