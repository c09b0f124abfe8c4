//! Cooperative cancellation: a flag that another thread raises (Ctrl-C in Python, a supervisor, a batch
//! that stops early) and that every long loop of vs-sim reads once per iteration. A cancelled run stops
//! before its next iteration with [`crate::simulator::Status::Cancelled`] and keeps what it recorded.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A cancellation flag shared by clones (`Cancel::default()` is never raised and costs nothing to read).
/// Two flags are equal when they are the same flag.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

impl Cancel {
    /// A fresh flag, not raised; clone it to hand it to the work and keep one to raise it.
    pub fn new() -> Self {
        Self(Some(Arc::new(AtomicBool::new(false))))
    }

    /// Raises the flag: every holder sees it at its next check.
    pub fn cancel(&self) {
        if let Some(flag) = &self.0 {
            flag.store(true, Ordering::Relaxed);
        }
    }

    /// Whether the flag was raised.
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        self.0.as_ref().is_some_and(|flag| flag.load(Ordering::Relaxed))
    }
}

impl PartialEq for Cancel {
    fn eq(&self, other: &Self) -> bool {
        match (&self.0, &other.0) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Cancel;

    #[test]
    fn clones_share_the_flag_and_the_default_is_never_raised() {
        let none = Cancel::default();
        none.cancel();
        assert!(!none.is_cancelled());
        let a = Cancel::new();
        let b = a.clone();
        assert!(!b.is_cancelled() && a == b && a != Cancel::new() && none == Cancel::default());
        a.cancel();
        assert!(b.is_cancelled());
    }
}
