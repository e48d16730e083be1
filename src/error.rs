//! The library's error: what went wrong in a run, a file or a parameter, with every message
//! naming the parameter or the file at fault.
//!
//! One type for the whole library, in the manner of ripgrep's crates: [`Error`] says what went
//! wrong and [`ErrorKind`] classifies it, so that a front end can map it to its own words and
//! codes (the command line maps the kinds to exit statuses; the Python package to exception
//! types) without matching on message text.

use std::fmt;
use std::path::{Path, PathBuf};

/// What kind of failure an [`Error`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// A parameter that is out of range, malformed or inconsistent with another (bad input).
    Invalid,
    /// An input file that is missing, unreadable or whose content is unusable (bad input).
    Input,
    /// An output that exists and may not be overwritten (bad input: the caller asked for it).
    Exists,
    /// An output that could not be written (a failure of the machine or the file system).
    Io,
    /// A failure of the machine that is not about a file (worker threads that cannot start).
    Runtime,
}

/// An error of the library; its message names the parameter or the file at fault.
#[derive(Debug)]
pub enum Error {
    /// A bad parameter; the message starts with the parameter's name as the library spells it
    /// (`l_c`, `x0`, `critic_hidden`: the configuration's field names), or says which value.
    Invalid(String),
    /// A file whose content is unusable, or that cannot be read.
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        msg: String,
    },
    /// An output file that exists and may not be overwritten.
    Exists(PathBuf),
    /// An output file that could not be written.
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// A failure of the machine, not of the input (the worker threads could not start).
    Runtime(String),
}

impl Error {
    /// A bad parameter: `msg` starts with its name.
    pub fn invalid(msg: impl Into<String>) -> Self {
        Error::Invalid(msg.into())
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

    /// Which kind of failure this is.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Invalid(_) => ErrorKind::Invalid,
            Error::Input { .. } => ErrorKind::Input,
            Error::Exists(_) => ErrorKind::Exists,
            Error::Io { .. } => ErrorKind::Io,
            Error::Runtime(_) => ErrorKind::Runtime,
        }
    }

    /// The same error with `prefix` before its message (an [`Error::Invalid`] only; a file's
    /// error already names its file): `"cartpole, paper:0.1: " + msg`.
    pub fn context(self, prefix: &str) -> Self {
        match self {
            Error::Invalid(msg) => Error::Invalid(format!("{prefix}{msg}")),
            other => other,
        }
    }
}

/// `path` for a one-line message: its control characters (a newline in a file name) escaped
/// as `\n`, `\u{1b}`, …, everything else as `Path::display` shows it.
pub fn shown(path: &Path) -> String {
    let text = path.display().to_string();
    if !text.chars().any(char::is_control) {
        return text;
    }
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Invalid(msg) | Error::Runtime(msg) => write!(f, "{msg}"),
            Error::Input { path, msg } => write!(f, "{}: {msg}", shown(path)),
            Error::Exists(path) => write!(f, "{} exists", shown(path)),
            Error::Io { path, source } => write!(f, "{}: {source}", shown(path)),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// The result of a library call.
pub type Result<T, E = Error> = std::result::Result<T, E>;
