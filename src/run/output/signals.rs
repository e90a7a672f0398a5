//! The signals that end a run: the thread that removes the temporary
//! files on SIGINT, SIGTERM, SIGHUP and SIGQUIT, and SIGINT as a key (a
//! live run asks for the first one as a flag, then stops as on Esc and
//! keeps its recording).

use std::fs;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, Once};

use super::live;

/// Starts (once) the thread that removes the temporary files on SIGINT,
/// SIGTERM, SIGHUP and SIGQUIT and exits with 128 + the signal.
pub(super) fn watch_signals() {
    static STARTED: Once = Once::new();
    STARTED.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
        // Without the handlers the signals keep their default action:
        // the run still dies, only its temporary files stay behind.
        let Ok(mut signals) =
            signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP, SIGQUIT])
        else {
            return;
        };
        let _ = std::thread::Builder::new()
            .name("vesaray-signals".into())
            .spawn(move || {
                for signal in signals.forever() {
                    if signal == SIGINT && defer_interrupt() {
                        continue;
                    }
                    // The lock is kept until the process ends: no file
                    // is created or renamed after this.
                    let files = live();
                    for path in files.values() {
                        let _ = fs::remove_file(path);
                    }
                    std::process::exit(128 + signal);
                }
            });
    });
}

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
