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

/// Every parameter a caller sets that the library's errors name, as the library spells it
/// (the fields of the run settings, `Settings`, and of the studies: `l_c`, `x0`,
/// `betas`, `trace`). A front end maps each to its own word for it (the command line's flag,
/// the Python keyword); a test provokes an error of each through both. An [`Error::Invalid`]
/// names one of these, or one of [`DERIVED`].
pub const FIELDS: &[&str] = &[
    "plant",
    "beta",
    "betas",
    "trigger",
    "triggers",
    "protocol",
    "learner",
    "seeds",
    "seed",
    "steps",
    "max_trials",
    "step_budget",
    "failure_cost",
    "init",
    "noise",
    "x0",
    "q",
    "r",
    "l_c",
    "l_a",
    "rate_decrement",
    "rate_every",
    "rate_floor",
    "alpha",
    "critic_hidden",
    "actor_hidden",
    "critic_bias",
    "input_scale",
    "init_range",
    "critic_cycles",
    "actor_cycles",
    "critic_tolerance",
    "actor_tolerance",
    "critic_rescale",
    "critic_first",
    "bang_bang",
    "dead_band",
    "plant_parameters",
    "trial_spread",
    "redraw",
    "divergence_limit",
    "trace",
    "plants",
    "parts",
    "physics_seeds",
    "frontier_seeds",
    "si_wang_seeds",
    "si_wang_steps",
    "threads",
    "shard",
    "resume",
    "time_threshold",
    "base",
];

/// What an [`Error::Invalid`] may name that no caller sets directly: values the library
/// derives or reads (a learner's weights, the linear model of a plant, a learner's own
/// settings, the files of a merge or a report, a figure's data, the controls of an inputs
/// file). A front end shows these as
/// the library says them.
pub const DERIVED: &[&str] = &[
    "weights", "model", "cost", "state", "grhdp", "idhp", "files", "results", "figure", "controls",
];

/// A bad parameter: which one, and what is wrong with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Invalid {
    /// The parameter, as the library spells it: one of [`FIELDS`] or [`DERIVED`].
    pub field: &'static str,
    /// What is wrong, one line: a sentence that names the field (`l_c must be > 0`), or, when
    /// `labelled`, what follows `field: ` (`has 3 values`).
    pub msg: String,
    /// Whether the message reads `field: msg` rather than `msg` alone.
    pub labelled: bool,
    /// Where, when the error is about one of several configurations: the sweep's cell
    /// (`cartpole, paper:0.1`).
    pub cell: Option<String>,
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(cell) = &self.cell {
            write!(f, "{cell}: ")?;
        }
        if self.labelled {
            write!(f, "{}: ", self.field)?;
        }
        write!(f, "{}", self.msg)
    }
}

/// An error of the library; its message names the parameter or the file at fault.
#[derive(Debug)]
pub enum Error {
    /// A bad parameter.
    Invalid(Invalid),
    /// A file whose content is unusable, or that cannot be read.
    Input {
        /// The file.
        path: PathBuf,
        /// The parameter whose value disagrees with the file, if one does: its message then
        /// names it (`critic_bias is true, but …`).
        field: Option<&'static str>,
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
    /// A bad parameter `field`: `msg` is a sentence that names it (`l_c must be > 0`).
    pub fn invalid(field: &'static str, msg: impl Into<String>) -> Self {
        Error::Invalid(Invalid {
            field,
            msg: msg.into(),
            labelled: false,
            cell: None,
        })
    }

    /// A bad parameter `field`: the message is `field: what` (`x0: has 3 values`).
    pub fn bad(field: &'static str, what: impl Into<String>) -> Self {
        Error::Invalid(Invalid {
            field,
            msg: what.into(),
            labelled: true,
            cell: None,
        })
    }

    /// This error as a bad parameter: an [`Error::Invalid`]'s own, any other as a bad
    /// `field` whose message is this error's.
    pub fn into_invalid(self, field: &'static str) -> Invalid {
        match self {
            Error::Invalid(e) => e,
            other => Invalid {
                field,
                msg: other.to_string(),
                labelled: false,
                cell: None,
            },
        }
    }

    /// An input file that is missing, unreadable or unusable.
    pub fn input(path: &Path, msg: impl Into<String>) -> Self {
        Error::Input {
            path: path.to_path_buf(),
            field: None,
            msg: msg.into(),
        }
    }

    /// An input file whose content disagrees with the parameter `field`: `msg` names it.
    pub fn input_against(path: &Path, field: &'static str, msg: impl Into<String>) -> Self {
        Error::Input {
            path: path.to_path_buf(),
            field: Some(field),
            msg: msg.into(),
        }
    }

    /// The parameter this error is about, as the library spells it (an [`Error::Invalid`]'s
    /// field, or the parameter an input file disagrees with).
    pub fn field(&self) -> Option<&'static str> {
        match self {
            Error::Invalid(e) => Some(e.field),
            Error::Input { field, .. } => *field,
            _ => None,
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

    /// The same error about the sweep's cell `cell` (an [`Error::Invalid`] only; a file's
    /// error already names its file): its message then reads `cell: …`.
    pub fn in_cell(self, cell: String) -> Self {
        match self {
            Error::Invalid(e) => Error::Invalid(Invalid {
                cell: Some(cell),
                ..e
            }),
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
            Error::Invalid(e) => write!(f, "{e}"),
            Error::Runtime(msg) => write!(f, "{msg}"),
            Error::Input { path, msg, .. } => write!(f, "{}: {msg}", shown(path)),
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
