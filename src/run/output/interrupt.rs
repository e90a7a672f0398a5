//! SIGINT as a key: a live run asks for the first one as a flag (it then
//! stops as on Esc and keeps its recording) instead of the exit of
//! [`watch_signals`](super::watch_signals).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use super::watch_signals;

/// Where the first SIGINT goes instead of ending the process (a live
/// run that stops as on Esc and keeps its recording).
static INTERRUPT: Mutex<Option<Arc<AtomicBool>>> = Mutex::new(None);

/// Whether a SIGINT was handed to the flag of [`interrupt_into`] (the
/// first one only: a second ends the process as usual).
pub(super) fn defer_interrupt() -> bool {
    let guard = INTERRUPT.lock().unwrap_or_else(|e| e.into_inner());
    match guard.as_ref() {
        Some(flag) => !flag.swap(true, Ordering::SeqCst),
        None => false,
    }
}

/// From now on the first SIGINT sets `flag` rather than ending the
/// process (the files being written stay); SIGTERM, SIGHUP, SIGQUIT and
/// a second SIGINT still remove them and exit.
pub fn interrupt_into(flag: Arc<AtomicBool>) {
    *INTERRUPT.lock().unwrap_or_else(|e| e.into_inner()) = Some(flag);
    watch_signals();
}
