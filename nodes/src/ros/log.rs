//! Logging to `/rosout` (what `ros2 topic echo /rosout` and rqt_console read) and the console.

use ros2_client::builtin_interfaces::Time;
use ros2_client::log::LogLevel as RosLevel;
use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};

use super::args::LogLevel;

/// A node's logger: each message at or above the node's level goes to `/rosout` and to stderr as
/// `[LEVEL] [node]: message`, the console format of rcl.
pub struct Logger {
    handle: NodeLoggingHandle,
    level: LogLevel,
}

impl std::fmt::Debug for Logger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Logger")
            .field("node", &self.handle.base_name())
            .field("level", &self.level)
            .finish()
    }
}

/// The line printed on the console for a message (without the newline).
pub fn console_line(level: LogLevel, node: &str, msg: &str) -> String {
    let tag = match level {
        LogLevel::Debug => "DEBUG",
        LogLevel::Info => "INFO",
        LogLevel::Warn => "WARN",
        LogLevel::Error => "ERROR",
        LogLevel::Fatal => "FATAL",
    };
    format!("[{tag}] [{node}]: {msg}")
}

impl Logger {
    /// A logger writing through `handle`, dropping messages below `level`.
    pub fn new(handle: NodeLoggingHandle, level: LogLevel) -> Logger {
        Logger { handle, level }
    }

    /// Logs `msg` at `level`.
    #[track_caller]
    pub fn log(&self, level: LogLevel, msg: &str) {
        if level < self.level {
            return;
        }
        let node = self.handle.base_name();
        eprintln!("{}", console_line(level, node, msg));
        let ros_level = match level {
            LogLevel::Debug => RosLevel::Debug,
            LogLevel::Info => RosLevel::Info,
            LogLevel::Warn => RosLevel::Warn,
            LogLevel::Error => RosLevel::Error,
            LogLevel::Fatal => RosLevel::Fatal,
        };
        let at = std::panic::Location::caller();
        self.handle
            .rosout_raw(Time::now(), ros_level, node, msg, at.file(), "", at.line());
    }

    /// Logs at debug level.
    #[track_caller]
    pub fn debug(&self, msg: &str) {
        self.log(LogLevel::Debug, msg)
    }

    /// Logs at info level.
    #[track_caller]
    pub fn info(&self, msg: &str) {
        self.log(LogLevel::Info, msg)
    }

    /// Logs at warn level: bad input the node ignored.
    #[track_caller]
    pub fn warn(&self, msg: &str) {
        self.log(LogLevel::Warn, msg)
    }

    /// Logs at error level.
    #[track_caller]
    pub fn error(&self, msg: &str) {
        self.log(LogLevel::Error, msg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn console_format_is_rcl_like() {
        assert_eq!(
            console_line(LogLevel::Warn, "belief_estimator", "bad"),
            "[WARN] [belief_estimator]: bad"
        );
    }
}
