//! Stopping a long call from another thread: a [`CancelFlag`] the caller keeps a clone of
//! and sets; [`crate::construct::build`] and [`crate::render::render`] look at it between
//! steps (after each insertion or Lloyd iteration, before each rendered pixel) and return
//! [`crate::Error::Cancelled`], writing nothing. A binding sets it when the user presses
//! Ctrl-C (crates/envquad-py); the CLI does not use it (SIGINT ends the process).
//! No global state: the flag travels in the call's parameters.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A shared stop flag. Clones share the flag; two flags compare equal when they are the same
/// flag (so parameters holding one stay comparable).
#[derive(Clone, Debug, Default)]
pub struct CancelFlag(Arc<AtomicBool>);

impl CancelFlag {
    /// A new, unset flag.
    pub fn new() -> Self {
        Self::default()
    }
    /// Asks the calls holding this flag to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    /// Whether [`CancelFlag::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl PartialEq for CancelFlag {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Whether `flag` is set (`None`: never).
pub fn is_cancelled(flag: &Option<CancelFlag>) -> bool {
    flag.as_ref().is_some_and(CancelFlag::is_cancelled)
}
