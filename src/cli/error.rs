//! The errors of the command-line program and their exit codes; each message names the
//! argument or file at fault.

use std::fmt;
use std::path::{Path, PathBuf};

/// Exit status of a successful command.
pub const EXIT_OK: u8 = 0;
/// Exit status of a runtime failure (an output file could not be written).
pub const EXIT_FAILURE: u8 = 1;
/// Exit status of `compare` when the head file differs from the base in a configuration or a
/// deterministic metric, lacks a cell of the base, or is slower beyond `--time-threshold`.
pub const EXIT_REGRESSION: u8 = 3;
/// Exit status of bad input: an argument out of range, an unknown plant, an input file that is
/// missing or malformed.
pub const EXIT_USAGE: u8 = 2;

/// An error of the command-line program.
#[derive(Debug)]
pub enum Error {
    /// A bad command-line argument; the message starts with the argument's name.
    Usage(String),
    /// A file whose content is unusable.
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        msg: String,
    },
    /// A failure of the machine, not of the input (the worker threads could not start).
    Runtime(String),
    /// An output file that could not be written.
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

impl Error {
    /// A bad argument.
    pub fn usage(msg: impl Into<String>) -> Self {
        Error::Usage(msg.into())
    }

    /// An input file that is missing, unreadable or unusable.
    pub fn input(path: &Path, msg: impl Into<String>) -> Self {
        Error::Input {
            path: path.to_path_buf(),
            msg: msg.into(),
        }
    }

    /// An output file that could not be written.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Usage(_) | Error::Input { .. } => EXIT_USAGE,
            Error::Io { .. } | Error::Runtime(_) => EXIT_FAILURE,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Usage(msg) | Error::Runtime(msg) => write!(f, "{msg}"),
            Error::Input { path, msg } => write!(f, "{}: {msg}", path.display()),
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

impl std::error::Error for Error {}

impl From<crate::results::files::FileError> for Error {
    /// A file error in the command line's words: an existing output names `--force`.
    fn from(e: crate::results::files::FileError) -> Self {
        use crate::results::files::FileError;
        match e {
            FileError::Input { path, msg } => Error::Input { path, msg },
            FileError::Io { path, source } => Error::Io { path, source },
            FileError::Exists(path) => Error::usage(format!(
                "{} exists: pass --force to overwrite it",
                path.display()
            )),
        }
    }
}

impl From<crate::experiment::runner::RunError> for Error {
    /// A run that could not start, in the command line's words: a refused configuration or
    /// initial state is bad input (exit 2) naming its flag; threads that cannot start are a
    /// failure of the machine (exit 1).
    fn from(e: crate::experiment::runner::RunError) -> Self {
        use crate::experiment::runner::RunError;
        match e {
            RunError::Agent(e) => Error::usage(e.to_string()),
            RunError::Plant(e) => Error::usage(format!("--x0: {e}")),
            RunError::Threads(e) => {
                Error::Runtime(format!("--threads: cannot start the worker threads: {e}"))
            }
        }
    }
}
