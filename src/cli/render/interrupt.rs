//! SIGINT and SIGTERM during `render`: the run stops between frames.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use anyhow::Context;

/// SIGINT and SIGTERM, caught so that a render stops between frames and leaves no
/// temporary file (their default action ends the process wherever it is, a write
/// included). A second one takes the default action at once, for a frame too slow to
/// wait for; the temporary file that may leave is named for this process, and the next
/// run over the folder removes it (`output::prepare_outputs`).
pub struct Interrupt {
    /// Set by the first signal: arms the default action for the next one.
    caught: Arc<AtomicBool>,
    /// The last signal caught; 0 for none.
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    /// Catches both signals from now on.
    pub fn catch() -> anyhow::Result<Interrupt> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        use signal_hook::flag;
        let interrupt = Interrupt {
            caught: Arc::default(),
            signal: Arc::default(),
        };
        for signal in [SIGINT, SIGTERM] {
            // Actions run in the order registered: the default action looks at the flag
            // before this signal sets it.
            flag::register_conditional_default(signal, Arc::clone(&interrupt.caught))
                .and_then(|_| flag::register(signal, Arc::clone(&interrupt.caught)))
                .and_then(|_| {
                    flag::register_usize(signal, Arc::clone(&interrupt.signal), signal as usize)
                })
                .context("cannot catch SIGINT and SIGTERM")?;
        }
        Ok(interrupt)
    }

    /// The signal caught, if any.
    pub fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            signal => Some(signal as i32),
        }
    }
}
