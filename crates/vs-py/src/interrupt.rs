//! Ctrl-C during long work: the work runs on a worker thread without the GIL while the calling thread,
//! which Python delivers signals to, checks for them every 20 ms (and reports progress). On an exception
//! (KeyboardInterrupt, or one raised by the progress callback) it raises the work's [`Cancel`] flag, waits
//! for the worker to stop, and re-raises.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::time::Duration;
use vs_sim::cancel::Cancel;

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
