//! The `edhdp` command-line program; see `edhdp --help`. It parses arguments, calls the
//! library (`edhdp::study` for runs), prints, draws progress and maps errors to exit codes.

mod cli;

fn main() -> std::process::ExitCode {
    ignore_file_size_signal();
    cli::main_with_args(std::env::args_os())
}

/// A write past the file-size limit (`ulimit -f`) sends SIGXFSZ, whose default action kills the
/// process (exit 153) with nothing said and a temporary file left. Ignored, the write fails
/// with EFBIG instead, and the usual error path reports it (exit 1) and cleans up.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any thread exists; SIG_IGN installs no handler
    // code, only the kernel's "ignore" disposition for this one signal.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
