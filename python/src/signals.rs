//! Ctrl-C in a long call: the interpreter's signal handlers run between blocks of work.

use crate::errors::err;
use pyo3::prelude::*;
use screwbatch::Error;
use std::time::{Duration, Instant};

/// How often a long call runs the interpreter's signal handlers, at most.
pub(crate) const HEAR_EVERY: Duration = Duration::from_millis(100);

/// Ctrl-C in a long call. The calls compute with the GIL released, and the interpreter runs a
/// signal's Python handler (SIGINT's raises `KeyboardInterrupt`) only when its main thread asks
/// for it; so a long call asks between its blocks of work (a study's progress callback, a
/// batch's blocks, [`in_blocks`]), at most every [`HEAR_EVERY`]. An exception from a handler
/// stops the call ([`Error::Interrupted`]) and is what the call raises.
pub(crate) struct Signals {
    last: Instant,
    raised: Option<PyErr>,
}

impl Signals {
    pub(crate) fn new() -> Self {
        Self { last: Instant::now(), raised: None }
    }

    /// Runs the handlers of the signals that came, if [`HEAR_EVERY`] has passed since the last
    /// time; what one raised is kept, and the call is told to stop.
    pub(crate) fn hear(&mut self) -> screwbatch::Result<()> {
        if self.raised.is_some() {
            return Err(Error::Interrupted);
        }
        if self.last.elapsed() < HEAR_EVERY {
            return Ok(());
        }
        self.last = Instant::now();
        Python::attach(|py| py.check_signals()).map_err(|raised| {
            self.raised = Some(raised);
            Error::Interrupted
        })
    }

    /// The call's error as Python raises it: a stopped call's, what the handler raised.
    pub(crate) fn error(&mut self, e: Error) -> PyErr {
        match (e, self.raised.take()) {
            (Error::Interrupted, Some(raised)) => raised,
            (e, _) => err(e),
        }
    }
}
