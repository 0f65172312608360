//! What can go wrong when plotting.

/// Why [`crate::plot`] drew nothing.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The time axis has no samples.
    #[error("nothing to plot: the episode has no time samples")]
    NoSamples,
    /// Neither joints nor a TCP path nor a base path were given.
    #[error("nothing to plot: no joints, no TCP path and no base path")]
    NothingToPlot,
    /// More joints than one image holds readably.
    #[error("{count} joints are more than the {max} one plot draws")]
    TooManyJoints {
        /// The number of joints given.
        count: usize,
        /// The most one plot draws.
        max: usize,
    },
    /// A series does not have one value per time sample.
    #[error("{series} has {found} values, the time axis has {expected}")]
    LengthMismatch {
        /// Which series, e.g. `joint 2 (elbow) velocities`.
        series: String,
        /// The number of time samples.
        expected: usize,
        /// The number of values in the series.
        found: usize,
    },
    /// A value is NaN or infinite where a finite number is needed.
    #[error("{series}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which series or limit.
        series: String,
        /// The index of the value (0 for a scalar).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The time samples go backwards.
    #[error("time goes backwards at sample {index}: {previous} s then {value} s")]
    TimeNotMonotonic {
        /// The index of the sample that is earlier than its predecessor.
        index: usize,
        /// The previous sample time in seconds.
        previous: f64,
        /// This sample time in seconds.
        value: f64,
    },
    /// A joint's limits make no sense (lower above upper, a negative speed limit...).
    #[error("joint {joint}: {reason}")]
    InvalidLimits {
        /// The joint name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A path has no points at all.
    #[error("the {what} has no points")]
    EmptyPath {
        /// Which path (`TCP path` or `base path`).
        what: &'static str,
    },
    /// The drawing library failed.
    #[error("drawing the plot failed: {0}")]
    Drawing(String),
    /// The PNG encoder failed.
    #[error("encoding the PNG failed: {0}")]
    Encoding(#[from] png::EncodingError),
}

impl PlotError {
    /// Wraps a drawing library error.
    pub(crate) fn drawing(error: impl std::fmt::Display) -> PlotError {
        PlotError::Drawing(error.to_string())
    }
}
