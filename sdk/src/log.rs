//! Log lines into the host's log and the run's event log.

use crate::bindings::skillhost::skill::log as wit;

pub use wit::Level;

/// Writes a line at `level`.
pub fn log(level: Level, message: &str) {
    wit::log(level, message)
}

/// Writes a debug line.
pub fn debug(message: &str) {
    log(Level::Debug, message)
}

/// Writes an info line.
pub fn info(message: &str) {
    log(Level::Info, message)
}

/// Writes a warning.
pub fn warn(message: &str) {
    log(Level::Warn, message)
}

/// Writes an error line.
pub fn error(message: &str) {
    log(Level::Error, message)
}
