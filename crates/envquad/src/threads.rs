//! Running work on a caller-chosen number of threads without touching rayon's global pool.

use crate::error::{Error, Result};

/// Runs `f` on a local rayon pool of `threads` workers, or on the current pool for `None`.
/// `Some(0)` is refused with the message `envquad::construct` gives (rayon would read it as
/// "all cores", so that `--threads 0` meant something else in each subcommand).
pub fn with_threads<R: Send>(threads: Option<usize>, f: impl FnOnce() -> R + Send) -> Result<R> {
    match threads {
        Some(0) => Err(Error::invalid_argument("threads must be at least 1")),
        Some(t) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| Error::invalid_argument(format!("cannot start {t} threads: {e}")))?
            .install(f)),
        None => Ok(f()),
    }
}
