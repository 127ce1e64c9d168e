//! The subcommands as library calls, for embedding (the Python package): arguments in
//! the CLI's own words, and the document its `--json` prints back, so that a caller
//! gets the CLI's defaults, validation and error messages with no second copy of them.

pub use super::render::{render_image, Backend, OrderArg, PsiArg, RenderRequest};
use super::{Cli, Command};
use clap::Parser;

/// Parses `ptkit <argv…>` as the CLI would; a usage error carries clap's message.
fn parse(argv: &[String]) -> anyhow::Result<Command> {
    let args = std::iter::once("ptkit".to_string()).chain(argv.iter().cloned());
    let cli = Cli::try_parse_from(args).map_err(|e| anyhow::anyhow!("{}", e.render()))?;
    Ok(cli.command)
}

/// `ptkit check ARGS… --json`: the document (also written to `<out>/check.json`),
/// through the run the CLI makes (`check::session::run`), its stderr lines included.
pub fn check_doc(argv: &[String]) -> anyhow::Result<serde_json::Value> {
    match parse(&with_subcommand("check", argv))? {
        Command::Check(a) => {
            let opts = super::check::options(&a);
            Ok(crate::check::session::run(&opts, &mut super::check::Shown::default())?.doc)
        }
        _ => unreachable!("parsed as `check`"),
    }
}

/// `ptkit fuzz ARGS… --json`: the document.
pub fn fuzz_doc(argv: &[String]) -> anyhow::Result<serde_json::Value> {
    match parse(&with_subcommand("fuzz", argv))? {
        Command::Fuzz(a) => super::fuzz::run_doc(a),
        _ => unreachable!("parsed as `fuzz`"),
    }
}

/// `ptkit classify ARGS… --json`: the table's rows, or one tet's classification.
pub fn classify_doc(argv: &[String]) -> anyhow::Result<serde_json::Value> {
    match parse(&with_subcommand("classify", argv))? {
        Command::Classify(a) => super::classify::run_doc(a),
        _ => unreachable!("parsed as `classify`"),
    }
}

fn with_subcommand(name: &str, argv: &[String]) -> Vec<String> {
    std::iter::once(name.to_string())
        .chain(argv.iter().cloned())
        .collect()
}
