//! The `edhdp` command-line program; see `edhdp --help`. It parses arguments, calls the
//! library (`edhdp::study` for runs), prints, draws progress and maps errors to exit codes.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main_with_args(std::env::args_os())
}
