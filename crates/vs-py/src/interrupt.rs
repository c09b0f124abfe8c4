//! Ctrl-C during long work without the GIL, two ways:
//! - one run ([`signal_cancel`]): it runs on the calling thread, which Python delivers signals to; its loop
//!   polls a [`Cancel`] that takes the GIL every 256 polls to check for signals, stops when a handler
//!   raises, and the exception is raised again when the run returns (no thread hop for a short run);
//! - a batch ([`watched`]): it runs on a worker thread (its runs are on rayon's) while the calling thread
//!   checks for signals every 20 ms and reports progress; on an exception it raises the batch's flag,
//!   waits for the worker to stop, and re-raises.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use vs_sim::cancel::Cancel;

/// Polls between two signal checks of a run's [`Cancel`] (an iteration takes ~0.1–10 µs).
const POLLS_PER_CHECK: u32 = 256;

/// The exception a signal handler raised during a run, if any.
pub struct Pending(Arc<Mutex<Option<PyErr>>>);

impl Pending {
    /// `out`, or the exception a signal handler raised while it was computed.
    pub fn result<T>(self, out: T) -> PyResult<T> {
        match self.0.lock().map(|mut e| e.take()) {
            Ok(Some(e)) => Err(e),
            Ok(None) => Ok(out),
            Err(_) => Err(PyRuntimeError::new_err("internal error: the signal slot was poisoned")),
        }
    }
}

/// A cancel for one run on this thread: it checks for signals every [`POLLS_PER_CHECK`] polls and keeps the
/// exception a handler raised (KeyboardInterrupt by default) in the returned [`Pending`].
pub fn signal_cancel() -> (Cancel, Pending) {
    let slot: Arc<Mutex<Option<PyErr>>> = Arc::default();
    let seen = slot.clone();
    let polls = AtomicU32::new(0);
    let cancel = Cancel::polling(move || {
        // Only the run's own thread polls: a load and a store, not a locked read-modify-write per iteration.
        let n = polls.load(Ordering::Relaxed);
        polls.store(n.wrapping_add(1), Ordering::Relaxed);
        if !n.is_multiple_of(POLLS_PER_CHECK) {
            return false;
        }
        let Ok(mut pending) = seen.lock() else { return true };
        if pending.is_none()
            && let Err(e) = Python::attach(|py| py.check_signals())
        {
            *pending = Some(e);
        }
        pending.is_some()
    });
    (cancel, Pending(slot))
}

/// How often the calling thread looks for signals.
const POLL: Duration = Duration::from_millis(20);

/// Progress reporting: `callback(done(), total)` whenever `done()` changes, and `(total, total)` at the end.
pub struct Report<'a, 'py> {
    /// The Python callable.
    pub callback: &'a Bound<'py, PyAny>,
    /// The total count.
    pub total: usize,
    /// The count done so far (read from the worker's shared counter).
    pub done: &'a (dyn Fn() -> usize + Sync),
}

/// Runs `job` on a worker thread, watching for Ctrl-C; `cancel` is the flag `job` polls.
pub fn watched<T: Send>(
    py: Python<'_>,
    cancel: &Cancel,
    report: Option<Report<'_, '_>>,
    job: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let caller = std::thread::current();
        let handle = s.spawn(move || {
            let out = job();
            caller.unpark();
            out
        });
        let mut last = usize::MAX;
        while !handle.is_finished() {
            py.detach(|| {
                if !handle.is_finished() {
                    std::thread::park_timeout(POLL);
                }
            });
            let step = py.check_signals().and_then(|()| match &report {
                Some(r) if (r.done)() != last => {
                    last = (r.done)();
                    r.callback.call1((last, r.total)).map(|_| ())
                }
                _ => Ok(()),
            });
            if let Err(e) = step {
                cancel.cancel();
                let _ = py.detach(|| handle.join());
                return Err(e);
            }
        }
        let out = py
            .detach(|| handle.join())
            .map_err(|_| PyRuntimeError::new_err("internal error: a worker thread panicked"))?;
        if let Some(r) = &report {
            r.callback.call1((r.total, r.total))?;
        }
        Ok(out)
    })
}
