//! Cooperative cancellation: every long loop of vs-sim asks its [`Cancel`] once per iteration whether to
//! stop. A cancel is either a flag another thread raises (a supervisor, a batch that stops early, Ctrl-C
//! seen by a watcher thread) or a poll function the loop calls (Python's signal check, run on the loop's own
//! thread). A cancelled run stops before its next iteration with [`crate::simulator::Status::Cancelled`] and
//! keeps what it recorded.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Where a [`Cancel`] looks.
#[derive(Clone)]
enum Source {
    /// A flag raised by [`Cancel::cancel`].
    Flag(Arc<AtomicBool>),
    /// A function asked at each check (it should be cheap; it may check for signals every so often).
    Poll(Arc<dyn Fn() -> bool + Send + Sync>),
}

/// A cancellation request shared by clones (`Cancel::default()` never cancels and costs nothing to ask).
/// Two cancels are equal when they are the same flag or function.
#[derive(Clone, Default)]
pub struct Cancel(Option<Source>);

impl Cancel {
    /// A fresh flag, not raised; clone it to hand it to the work and keep one to raise it.
    pub fn new() -> Self {
        Self(Some(Source::Flag(Arc::new(AtomicBool::new(false)))))
    }

    /// A cancel that asks `poll` at each check (from the thread that runs the loop).
    pub fn polling(poll: impl Fn() -> bool + Send + Sync + 'static) -> Self {
        Self(Some(Source::Poll(Arc::new(poll))))
    }

    /// Raises the flag: every holder sees it at its next check (no effect on a polling cancel).
    pub fn cancel(&self) {
        if let Some(Source::Flag(flag)) = &self.0 {
            flag.store(true, Ordering::Relaxed);
        }
    }

    /// Whether the work should stop.
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        match &self.0 {
            None => false,
            Some(Source::Flag(flag)) => flag.load(Ordering::Relaxed),
            Some(Source::Poll(poll)) => poll(),
        }
    }
}

impl PartialEq for Cancel {
    fn eq(&self, other: &Self) -> bool {
        match (&self.0, &other.0) {
            (None, None) => true,
            (Some(Source::Flag(a)), Some(Source::Flag(b))) => Arc::ptr_eq(a, b),
            (Some(Source::Poll(a)), Some(Source::Poll(b))) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl core::fmt::Debug for Cancel {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match &self.0 {
            None => f.write_str("Cancel(never)"),
            Some(Source::Flag(flag)) => write!(f, "Cancel(flag: {})", flag.load(Ordering::Relaxed)),
            Some(Source::Poll(_)) => f.write_str("Cancel(poll)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Cancel;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn clones_share_the_flag_and_the_default_never_cancels() {
        let none = Cancel::default();
        none.cancel();
        assert!(!none.is_cancelled());
        let a = Cancel::new();
        let b = a.clone();
        assert!(!b.is_cancelled() && a == b && a != Cancel::new() && none == Cancel::default());
        a.cancel();
        assert!(b.is_cancelled());
    }

    #[test]
    fn a_polling_cancel_asks_its_function_at_each_check() {
        let calls = Arc::new(AtomicUsize::new(0));
        let seen = calls.clone();
        let c = Cancel::polling(move || seen.fetch_add(1, Ordering::Relaxed) >= 2);
        assert!(!c.is_cancelled() && !c.is_cancelled() && c.is_cancelled());
        assert_eq!(calls.load(Ordering::Relaxed), 3);
        assert!(c == c.clone() && c != Cancel::new());
    }
}
