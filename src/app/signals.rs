//! SIGINT, SIGTERM and SIGHUP, handled on a thread of their own.
//!
//! A job that can stop between frames asks for the [`cancel`] flag: the first signal sets it,
//! and the job finishes the frames in flight, keeps its manifest consistent and exits 130.
//! Otherwise, and on a second signal, the process removes every temporary file of a write in
//! progress (`vkshade::output::temp`) and exits 130 at once: an interrupted vkshade leaves
//! each output as it was or wholly replaced, and nothing else.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// The exit status of a process ended by a signal (128 + SIGINT, as shells report it).
const EXIT_SIGNALLED: i32 = 130;

/// Set by a job that honours [`cancel`]; the flag the first signal sets.
static CANCEL: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Starts the signal thread. Failing to install it (no threads, a sandbox) leaves the default
/// handling, which only skips the temporary-file cleanup.
pub fn install() {
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let _ = std::thread::Builder::new().name("signals".into()).spawn(move || {
        let mut seen = 0;
        for _ in signals.forever() {
            seen += 1;
            match CANCEL.get() {
                Some(cancel) if seen == 1 => cancel.store(true, Ordering::SeqCst),
                _ => {
                    vkshade::output::remove_temp_files();
                    std::process::exit(EXIT_SIGNALLED);
                }
            }
        }
    });
}

/// The flag a job polls to stop between frames; asking for it makes the first signal a
/// request to stop, not an exit.
pub fn cancel() -> Arc<AtomicBool> {
    CANCEL.get_or_init(|| Arc::new(AtomicBool::new(false))).clone()
}
