//! Runtime-sized front-ends of vs-core's const-generic types, for callers that learn their sizes at run
//! time (the Python bindings, configuration files): the project's one capacity ladder. vs-core stays
//! fixed-size; each front-end here picks the smallest capacity that holds the request, once, at set-up.

pub mod estimation;
pub mod tracking;

use vs_core::Error as CoreError;

pub mod hybrid;
pub mod joint_servo;
pub mod servo;

/// Most feature rows a runtime-sized stack, servo or hybrid task holds.
pub const MAX_ROWS: usize = 64;
/// Most joints (controlled velocities) of a joint-space servo or hybrid task.
pub const MAX_JOINTS: usize = 16;
/// Most components of a tracked or estimated vector (tracking filters, online interaction matrices).
pub const MAX_TRACKED: usize = 16;
/// The row capacities a runtime-sized stack is built with, smallest first; the last is [`MAX_ROWS`].
pub const ROW_CAPACITIES: [usize; 4] = [8, 16, 32, MAX_ROWS];

/// The smallest of [`ROW_CAPACITIES`] that holds `rows` (≥ 1), or a typed error naming `input`.
pub fn row_capacity(input: &'static str, rows: usize) -> Result<usize, CoreError> {
    if rows == 0 {
        return Err(CoreError::EmptyStack);
    }
    ROW_CAPACITIES.iter().copied().find(|&c| rows <= c).ok_or(CoreError::CapacityExceeded {
        input,
        needed: rows,
        capacity: MAX_ROWS,
    })
}

/// Checks a size against a capacity: `1 ≤ n ≤ capacity`.
pub fn check_size(input: &'static str, n: usize, capacity: usize) -> Result<(), CoreError> {
    if n == 0 {
        return Err(CoreError::SizeMismatch { input, expected: 1, got: 0 });
    }
    if n > capacity {
        return Err(CoreError::CapacityExceeded { input, needed: n, capacity });
    }
    Ok(())
}
