//! The signals that end a run: the named temporary files in existence,
//! the thread that removes them on SIGINT, SIGTERM, SIGHUP and SIGQUIT
//! (anonymous ones need no removing: they vanish with the process), and
//! SIGINT as a key (a live run asks for the first one as a flag, then
//! stops as on Esc and keeps its recording).

use std::collections::BTreeMap;
use std::fs;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, Once};

/// The temporary files in existence, for the signal thread: a number
/// for each, and its path. Held while files are created and while a set
/// is renamed into place, so that a signal waits for either to finish.
pub(super) static LIVE: Mutex<BTreeMap<u64, PathBuf>> = Mutex::new(BTreeMap::new());
/// The number of the next temporary file.
pub(super) static NEXT: AtomicU64 = AtomicU64::new(0);

pub(super) fn live() -> MutexGuard<'static, BTreeMap<u64, PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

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
