//! Third-party readers that may panic on a malformed file.
//!
//! The glTF and C3D crates index some fields of a file without checking
//! them; a file that reaches such a place is reported as a bad file instead
//! of ending the program, and without the panic's message on the terminal.

use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;
use std::sync::Once;

use crate::error::FormatError;

thread_local! {
    /// Set while this thread runs a guarded reader: its panics print nothing.
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

static HOOK: Once = Once::new();

/// Runs `read`; if it panics, returns a content error on `path` saying
/// `failed` instead. Panics elsewhere, and on other threads, print as
/// before.
pub(crate) fn guarded<T>(
    path: &Path,
    failed: &str,
    read: impl FnOnce() -> Result<T, FormatError>,
) -> Result<T, FormatError> {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(read));
    QUIET.with(|q| q.set(was));
    result.unwrap_or_else(|_| Err(FormatError::content(path, failed)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_naming_the_file() {
        let p = Path::new("x.c3d");
        let r: Result<(), _> = guarded(p, "not readable", || {
            let v: Vec<u8> = Vec::new();
            let _ = v[usize::from(v.is_empty())];
            Ok(())
        });
        assert_eq!(r.unwrap_err().to_string(), "x.c3d: not readable");
        // The flag is cleared afterwards, and results pass through.
        assert!(!QUIET.with(Cell::get));
        assert_eq!(guarded(p, "unused", || Ok(3)).unwrap(), 3);
    }
}
