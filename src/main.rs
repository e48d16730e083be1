//! The `edhdp` command-line program; see `edhdp --help`.

fn main() -> std::process::ExitCode {
    edhdp::cli::main_with_args(std::env::args_os())
}
