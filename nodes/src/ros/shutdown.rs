//! Clean shutdown on SIGINT (Ctrl-C) and SIGTERM (what `ros2 launch` and `kill` send).

use crate::{Error, Result};

/// The signal that asked the node to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// SIGINT.
    Interrupt,
    /// SIGTERM.
    Terminate,
}

/// Handlers for SIGINT and SIGTERM, installed at once so that a signal arriving before anyone
/// awaits [`Signals::recv`] is not lost (and does not kill the process).
#[derive(Debug)]
pub struct Signals {
    int: tokio::signal::unix::Signal,
    term: tokio::signal::unix::Signal,
}

impl Signals {
    /// Installs the handlers. Needs a running tokio runtime.
    ///
    /// # Errors
    /// [`ErrorKind::Ros`](crate::ErrorKind::Ros) when the handlers cannot be installed.
    pub fn install() -> Result<Signals> {
        use tokio::signal::unix::{SignalKind, signal};
        let int = signal(SignalKind::interrupt()).map_err(|e| Error::ros("SIGINT handler", e))?;
        let term = signal(SignalKind::terminate()).map_err(|e| Error::ros("SIGTERM handler", e))?;
        Ok(Signals { int, term })
    }

    /// Resolves at the next SIGINT or SIGTERM.
    pub async fn recv(&mut self) -> Stop {
        tokio::select! {
            _ = self.int.recv() => Stop::Interrupt,
            _ = self.term.recv() => Stop::Terminate,
        }
    }
}

/// Resolves at the first SIGINT or SIGTERM (installs the handlers on first poll).
///
/// # Errors
/// As [`Signals::install`].
pub async fn signal() -> Result<Stop> {
    Ok(Signals::install()?.recv().await)
}
