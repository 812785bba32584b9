//! SIGINT and SIGTERM onto one stop flag.
//!
//! [`install`] sets handlers for both signals that raise one process-wide stop flag and
//! remember which signal came first. The engines check the flag between two steps
//! (`RunOptions::stop`), so a command finishes every open output (complete up to the
//! last step, marked incomplete), removes its temporary files and exits with
//! 128 + the signal number ([`Signal::exit_code`]: 130 for SIGINT, 143 for SIGTERM),
//! as a shell reports a process killed by that signal. SIGTERM is what batch
//! schedulers (Slurm, Kubernetes) send at a time limit.
//!
//! A second signal while the first is being handled restores the default action and
//! re-raises it: the process ends at once (outputs not yet finished are lost; their
//! temporary files stay behind).

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
static FIRST: AtomicI32 = AtomicI32::new(0);
static INSTALLED: AtomicBool = AtomicBool::new(false);

/// A signal that stops a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// SIGINT (Ctrl-C).
    Interrupt,
    /// SIGTERM (`kill`, batch schedulers at a time limit).
    Terminate,
}

impl Signal {
    fn from_raw(sig: i32) -> Option<Self> {
        match sig {
            libc::SIGINT => Some(Signal::Interrupt),
            libc::SIGTERM => Some(Signal::Terminate),
            _ => None,
        }
    }

    /// The signal's number.
    pub fn number(self) -> i32 {
        match self {
            Signal::Interrupt => libc::SIGINT,
            Signal::Terminate => libc::SIGTERM,
        }
    }

    /// `SIGINT` or `SIGTERM`.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Interrupt => "SIGINT",
            Signal::Terminate => "SIGTERM",
        }
    }

    /// The exit status after a run stopped by this signal: 128 + its number.
    pub fn exit_code(self) -> i32 {
        128 + self.number()
    }
}

extern "C" fn on_signal(sig: libc::c_int) {
    // Only async-signal-safe work here: atomics, signal(2), raise(3).
    if FIRST
        .compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst)
        .is_ok()
    {
        STOP.store(true, Ordering::SeqCst);
    } else {
        // SAFETY: restoring the default action and re-raising are async-signal-safe.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
            libc::raise(sig);
        }
    }
}

/// Install the SIGINT and SIGTERM handlers (once per process) and return the stop flag
/// they raise. Call it before the first output file is opened.
pub fn install() -> anyhow::Result<&'static AtomicBool> {
    if !INSTALLED.swap(true, Ordering::SeqCst) {
        for sig in [libc::SIGINT, libc::SIGTERM] {
            // SAFETY: `on_signal` only touches atomics and async-signal-safe calls; the
            // sigaction struct is zeroed and then filled before use.
            let r = unsafe {
                let mut act: libc::sigaction = std::mem::zeroed();
                act.sa_sigaction = on_signal as *const () as libc::sighandler_t;
                act.sa_flags = libc::SA_RESTART;
                libc::sigemptyset(&mut act.sa_mask);
                libc::sigaction(sig, &act, std::ptr::null_mut())
            };
            if r != 0 {
                anyhow::bail!(
                    "installing the handler of signal {sig}: {}",
                    std::io::Error::last_os_error()
                );
            }
        }
    }
    Ok(&STOP)
}

/// The first signal received since [`install`], if any.
pub fn received() -> Option<Signal> {
    Signal::from_raw(FIRST.load(Ordering::SeqCst))
}

/// The stop flag (raised by a signal after [`install`]).
pub fn stop_flag() -> &'static AtomicBool {
    &STOP
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_are_128_plus_the_signal() {
        assert_eq!(Signal::Interrupt.exit_code(), 130);
        assert_eq!(Signal::Terminate.exit_code(), 143);
        assert_eq!(Signal::from_raw(libc::SIGTERM), Some(Signal::Terminate));
        assert_eq!(Signal::from_raw(libc::SIGHUP), None);
    }
}
