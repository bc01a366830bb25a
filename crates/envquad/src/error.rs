//! The library's error type.
//!
//! Every fallible public function returns [`Result<T>`]. Errors carry the file they concern
//! (where there is one) and say what was wrong in words a user can act on; the CLI prints
//! them as one line (`envquad: <file>: <problem>`) and maps [`Error::exit_code`] to the
//! process status.

use std::path::{Path, PathBuf};

/// `Result` with envquad's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in envquad.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system refused to read or write a file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// A file exists but its contents are not what its format requires (wrong magic,
    /// truncated data, corrupt compression, absurd header values, ...).
    #[error("{}: {message}", path.display())]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong, e.g. "truncated: expected 1024 scanlines, found 17".
        message: String,
    },
    /// The file is well formed but uses a feature envquad does not read
    /// (an unknown channel layout, an unknown extension, ...).
    #[error("{}: unsupported: {message}", path.display())]
    Unsupported {
        /// The file concerned.
        path: PathBuf,
        /// What is unsupported.
        message: String,
    },
    /// The data is readable but cannot be used as asked: NaN pixels, an all-black map,
    /// a "lat-long" map that is not 2:1, N larger than the number of lit pixels, ...
    #[error("{context}: {message}")]
    InvalidInput {
        /// What the data is (usually a file name, or "map", "rule", "scene").
        context: String,
        /// What is wrong with it.
        message: String,
    },
    /// A parameter given by the caller is out of range (N = 0, a negative threshold, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// The caller stopped the call through its [`crate::cancel::CancelFlag`]; nothing was written.
    #[error("cancelled")]
    Cancelled,
}

impl Error {
    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        Error::Io { path: path.as_ref().to_path_buf(), source }
    }
    /// An [`Error::Format`] for `path`.
    pub fn format(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Error::Format { path: path.as_ref().to_path_buf(), message: message.into() }
    }
    /// An [`Error::Unsupported`] for `path`.
    pub fn unsupported(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Error::Unsupported { path: path.as_ref().to_path_buf(), message: message.into() }
    }
    /// An [`Error::InvalidInput`] about `context`.
    pub fn invalid_input(context: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidInput { context: context.into(), message: message.into() }
    }
    /// An [`Error::InvalidArgument`].
    pub fn invalid_argument(message: impl Into<String>) -> Self {
        Error::InvalidArgument(message.into())
    }
    /// The process exit status the CLI uses for this error: 2 for bad arguments,
    /// 3 for unreadable or malformed input files, 4 for unusable data, 5 for I/O failures,
    /// 130 (as for SIGINT) for a cancelled call.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::InvalidArgument(_) => 2,
            Error::Format { .. } | Error::Unsupported { .. } => 3,
            Error::InvalidInput { .. } => 4,
            Error::Io { .. } => 5,
            Error::Cancelled => 130,
        }
    }
}
