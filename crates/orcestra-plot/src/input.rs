//! What a plot shows: plain data, checked before anything is drawn.

use serde::{Deserialize, Serialize};

use crate::PlotError;

/// The most joints one plot draws (one row each).
pub const MAX_JOINTS: usize = 64;

/// Everything one plot shows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlotInput {
    /// The headline, e.g. the episode name.
    pub title: String,
    /// The line under the headline, e.g. duration and peak speed.
    pub subtitle: String,
    /// Sample times in seconds, non-decreasing; every joint series has one value per sample.
    pub times_s: Vec<f64>,
    /// One row of panels per joint, top to bottom.
    pub joints: Vec<JointSeries>,
    /// The tool-centre-point path of an arm, drawn from the top and from the side.
    pub tcp: Option<TcpPath>,
    /// The route of a mobile base, drawn from the top.
    pub base: Option<BasePath>,
}

/// Whether a joint turns (radians) or slides (metres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum JointKind {
    /// Revolute or continuous: positions in rad, velocities in rad/s.
    #[default]
    Revolute,
    /// Prismatic: positions in m, velocities in m/s.
    Prismatic,
}

impl JointKind {
    /// The unit of a position of this kind of joint (`rad` or `m`).
    pub fn position_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }
}

/// One joint's trajectory and the limits it is checked against.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointSeries {
    /// The joint's name in the robot description.
    pub name: String,
    /// Revolute (rad) or prismatic (m); only the axis units depend on it.
    #[serde(default)]
    pub kind: JointKind,
    /// Positions, one per time sample.
    pub positions: Vec<f64>,
    /// Velocities, one per time sample.
    pub velocities: Vec<f64>,
    /// Accelerations, one per time sample.
    pub accelerations: Vec<f64>,
    /// Lower position limit; `-inf` for a continuous joint (then no line is drawn).
    pub lower: f64,
    /// Upper position limit; `+inf` for a continuous joint (then no line is drawn).
    pub upper: f64,
    /// The robot description's speed limit v_max, drawn at ± as solid lines; infinite: none.
    pub velocity_limit: f64,
    /// The speed limit the export enforces, rho·v_max, drawn at ± as dashed lines.
    pub scaled_velocity_limit: Option<f64>,
    /// The acceleration limit, drawn at ± as solid lines when known.
    pub acceleration_limit: Option<f64>,
}

/// The tool-centre-point path of an arm.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TcpPath {
    /// The frame the points are expressed in, e.g. `base_link` (shown in the panel titles).
    pub frame: String,
    /// The path the TCP follows, in metres.
    pub points: Vec<[f64; 3]>,
    /// The programmed waypoints, in metres, drawn as dots numbered 1..n.
    pub waypoints: Vec<[f64; 3]>,
}

/// The route of a mobile base (e.g. a Scout), seen from the top.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BasePath {
    /// The frame the points are expressed in, e.g. `odom` (shown in the panel title).
    pub frame: String,
    /// The route points (x, y) in metres, drawn as dots numbered 1..n joined by dashed legs.
    pub route: Vec<[f64; 2]>,
    /// The predicted tracked path (x, y) in metres.
    pub tracked: Vec<[f64; 2]>,
}

impl PlotInput {
    /// Checks that the input can be drawn.
    pub fn validate(&self) -> Result<(), PlotError> {
        if self.times_s.is_empty() {
            return Err(PlotError::NoSamples);
        }
        if self.joints.is_empty() && self.tcp.is_none() && self.base.is_none() {
            return Err(PlotError::NothingToPlot);
        }
        if self.joints.len() > MAX_JOINTS {
            return Err(PlotError::TooManyJoints {
                count: self.joints.len(),
                max: MAX_JOINTS,
            });
        }
        check_finite("times_s", &self.times_s)?;
        for (index, pair) in self.times_s.windows(2).enumerate() {
            if pair[1] < pair[0] {
                return Err(PlotError::TimeNotMonotonic {
                    index: index + 1,
                    previous: pair[0],
                    value: pair[1],
                });
            }
        }
        for (index, joint) in self.joints.iter().enumerate() {
            joint.validate(index, self.times_s.len())?;
        }
        if let Some(tcp) = &self.tcp {
            tcp.validate()?;
        }
        if let Some(base) = &self.base {
            base.validate()?;
        }
        Ok(())
    }
}

impl JointSeries {
    fn validate(&self, index: usize, samples: usize) -> Result<(), PlotError> {
        let label = |what: &str| format!("joint {index} ({}) {what}", self.name);
        for (what, values) in [
            ("positions", &self.positions),
            ("velocities", &self.velocities),
            ("accelerations", &self.accelerations),
        ] {
            if values.len() != samples {
                return Err(PlotError::LengthMismatch {
                    series: label(what),
                    expected: samples,
                    found: values.len(),
                });
            }
            check_finite(&label(what), values)?;
        }
        let invalid = |reason: String| PlotError::InvalidLimits {
            joint: self.name.clone(),
            reason,
        };
        if self.lower.is_nan() || self.upper.is_nan() {
            return Err(invalid("a position limit is NaN".to_owned()));
        }
        if self.lower > self.upper {
            return Err(invalid(format!(
                "lower position limit {} is above the upper {}",
                self.lower, self.upper
            )));
        }
        let speed_limits = [
            ("velocity limit", Some(self.velocity_limit)),
            ("scaled velocity limit", self.scaled_velocity_limit),
            ("acceleration limit", self.acceleration_limit),
        ];
        for (what, limit) in speed_limits {
            if let Some(limit) = limit
                && (limit.is_nan() || limit < 0.0)
            {
                return Err(invalid(format!("{what} {limit} is not a number ≥ 0")));
            }
        }
        Ok(())
    }
}

impl TcpPath {
    fn validate(&self) -> Result<(), PlotError> {
        if self.points.is_empty() && self.waypoints.is_empty() {
            return Err(PlotError::EmptyPath { what: "TCP path" });
        }
        check_finite_points("TCP path points", &self.points)?;
        check_finite_points("TCP waypoints", &self.waypoints)
    }
}

impl BasePath {
    fn validate(&self) -> Result<(), PlotError> {
        if self.route.is_empty() && self.tracked.is_empty() {
            return Err(PlotError::EmptyPath { what: "base path" });
        }
        check_finite_points("base route", &self.route)?;
        check_finite_points("base tracked path", &self.tracked)
    }
}

fn check_finite(series: &str, values: &[f64]) -> Result<(), PlotError> {
    match values.iter().position(|value| !value.is_finite()) {
        Some(index) => Err(PlotError::NonFinite {
            series: series.to_owned(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

fn check_finite_points<const N: usize>(series: &str, points: &[[f64; N]]) -> Result<(), PlotError> {
    for (index, point) in points.iter().enumerate() {
        if let Some(value) = point.iter().find(|value| !value.is_finite()) {
            return Err(PlotError::NonFinite {
                series: series.to_owned(),
                index,
                value: *value,
            });
        }
    }
    Ok(())
}
