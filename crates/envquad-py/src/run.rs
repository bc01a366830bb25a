//! Running a long library call with the GIL released, stoppable by Ctrl-C.
//!
//! The call runs on a scoped worker thread (which uses the library's rayon pool) while the
//! calling thread, without the GIL, waits for it in steps of [`POLL`] and between steps takes
//! the GIL to run `Python::check_signals`. When that raises (KeyboardInterrupt from Ctrl-C,
//! or any exception a signal handler raises) it sets the call's
//! [`envquad::cancel::CancelFlag`]; the builder and the renderer stop at their next step and
//! return `Error::Cancelled`, and the exception is raised. A progress callable runs on rayon
//! worker threads: [`Reporter`] takes the GIL there, and an exception it raises cancels the
//! call the same way and is raised in its place.

use crate::errors::{from_panic, to_py};
use envquad::cancel::CancelFlag;
use pyo3::prelude::*;
use std::sync::{mpsc, Mutex};
use std::time::Duration;

/// How often the waiting thread looks for signals: Ctrl-C stops a call within this plus one
/// step of the call (an insertion, a Lloyd iteration, a rendered row).
pub const POLL: Duration = Duration::from_millis(25);

/// A Python progress callable and the first exception it raised.
pub struct Reporter {
    callable: Option<Py<PyAny>>,
    error: Mutex<Option<PyErr>>,
    cancel: CancelFlag,
}

impl Reporter {
    /// A reporter for `callable` (None: reports nothing) that sets `cancel` when it raises.
    pub fn new(callable: Option<Py<PyAny>>, cancel: CancelFlag) -> Self {
        Reporter { callable, error: Mutex::new(None), cancel }
    }
    /// Whether there is a callable.
    pub fn active(&self) -> bool {
        self.callable.is_some()
    }
    /// Calls the callable with `args` (on any thread: takes the GIL). After it raised once,
    /// or once the call is cancelled, does nothing.
    pub fn report(&self, args: impl for<'py> FnOnce(Python<'py>) -> Vec<PyObject>) {
        let Some(f) = &self.callable else { return };
        if self.cancel.is_cancelled() {
            return;
        }
        Python::with_gil(|py| {
            let result = pyo3::types::PyTuple::new(py, args(py)).and_then(|t| f.call1(py, t));
            if let Err(e) = result {
                self.error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                self.cancel.cancel();
            }
        });
    }
    fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

/// Runs `work` without the GIL on a worker thread, watching for signals (see the module
/// docs). `cancel` must be the flag `work`'s parameters hold. Errors: a signal's exception,
/// then the progress callable's, then the library's (mapped by [`to_py`]); a panic in `work`
/// is a RuntimeError.
pub fn run_released<T: Send>(py: Python<'_>, cancel: &CancelFlag, reporter: Option<&Reporter>, work: impl FnOnce() -> envquad::Result<T> + Send) -> PyResult<T> {
    let (result, interrupt) = py.allow_threads(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel();
            let handle = s.spawn(move || {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
                let _ = tx.send(());
                r
            });
            let mut interrupt: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if interrupt.is_none() {
                            if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                                interrupt = Some(e);
                                cancel.cancel();
                            }
                        }
                    }
                }
            }
            let joined = handle.join().unwrap_or_else(Err);
            (joined, interrupt)
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    if let Some(e) = reporter.and_then(Reporter::take_error) {
        return Err(e);
    }
    match result {
        Ok(r) => r.map_err(to_py),
        Err(payload) => Err(from_panic(payload)),
    }
}
