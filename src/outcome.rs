//! How a command ends: its exit code and the error it prints.

/// A command that ran to the end: `Ok` (exit 0) or `Rejected` (exit 1, the report printed
/// already says why).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The task succeeded.
    Ok,
    /// The task was rejected or failed; the output says why.
    Rejected,
}

/// A command that stopped with an error: exit 1 (the task failed) or 2 (unusable input).
#[derive(Debug)]
pub struct Failure {
    /// Exit code.
    pub code: u8,
    /// What went wrong.
    pub error: anyhow::Error,
}

/// Marks errors with their exit code.
pub trait ResultExt<T> {
    /// The input was unusable: exit 2.
    fn input(self) -> Result<T, Failure>;
    /// The task was rejected or failed: exit 1.
    fn task(self) -> Result<T, Failure>;
}

impl<T, E: Into<anyhow::Error>> ResultExt<T> for Result<T, E> {
    fn input(self) -> Result<T, Failure> {
        self.map_err(|e| Failure {
            code: 2,
            error: e.into(),
        })
    }
    fn task(self) -> Result<T, Failure> {
        self.map_err(|e| Failure {
            code: 1,
            error: e.into(),
        })
    }
}

/// An unusable-input failure from a message.
pub fn bad_input(message: impl std::fmt::Display) -> Failure {
    Failure {
        code: 2,
        error: anyhow::anyhow!("{message}"),
    }
}
