//! Smooth paths through taught waypoints, sampled by arc length.
//!
//! Position follows a centripetal Catmull-Rom spline (α = ½) through every control point:
//! it interpolates each point exactly, is C1 at the points (tangent direction continuous),
//! and, unlike the uniform variant, never forms cusps or self-intersections inside a segment.
//! End conditions: a phantom point mirrored through each end point, so the curve leaves the
//! first point along the chord to the second and arrives at the last point along the chord
//! from the one before (a single segment is the straight line).
//!
//! For arm paths ([`TcpSpline`]) the start TCP pose (`FK(q0)`) is always the first control
//! point, followed by the taught waypoints; one waypoint therefore gives the straight path
//! from the start pose to it. Orientation is keyed only at control points that carry one (the
//! start always does) and interpolated by slerp, linear in arc length, between consecutive
//! keys; after the last key it is held. Position-only waypoints (the teach UI's usual case)
//! therefore keep the start orientation unless a later waypoint sets one.
//!
//! Consecutive control points closer than [`DUPLICATE_TOLERANCE_M`] are merged (the first
//! one is kept; a dropped duplicate only contributes its orientation when the kept point has
//! none). Non-finite input is an error.
//!
//! Arc length is integrated with 5-point Gauss-Legendre quadrature over
//! [`SUBINTERVALS_PER_SEGMENT`] sub-intervals per segment and inverted with safeguarded
//! Newton steps, so samples are evenly spaced along the curve to well below a micrometre.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use thiserror::Error;

mod curve;
mod floor;

pub use curve::CentripetalCurve;
use curve::{count_for_spacing, distinct_indices};
pub use floor::{FloorSample, FloorSpline};

/// Consecutive control points closer than this are merged, m.
pub const DUPLICATE_TOLERANCE_M: f64 = 1e-6;
/// Sub-intervals per spline segment in the arc-length table.
pub const SUBINTERVALS_PER_SEGMENT: usize = 16;
/// Most samples one call may ask for (guards against a typo such as a 1 nm spacing).
pub const MAX_SAMPLES: usize = 1_000_000;

/// Why a spline could not be built or sampled.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SplineError {
    /// No waypoints were given.
    #[error("no waypoints given")]
    NoWaypoints,
    /// The start pose has a NaN or infinite component.
    #[error("the start pose is not finite")]
    NonFiniteStart,
    /// A waypoint has a NaN or infinite component (index into the caller's waypoints).
    #[error("waypoint {waypoint} is not finite")]
    NonFinite {
        /// Index of the offending waypoint.
        waypoint: usize,
    },
    /// Every waypoint coincides with the first control point: nothing to move along.
    #[error("all waypoints coincide with the first point: the path has zero length")]
    ZeroLength,
    /// Sample spacing not finite and positive.
    #[error("sample spacing {0} m must be finite and positive")]
    InvalidSpacing(f64),
    /// Fewer than two samples asked for.
    #[error("sample count {0} must be at least 2")]
    InvalidCount(usize),
    /// More samples than [`MAX_SAMPLES`].
    #[error("{requested} samples exceed the limit of {limit}")]
    TooManySamples {
        /// Samples the request implies.
        requested: usize,
        /// [`MAX_SAMPLES`].
        limit: usize,
    },
}

/// A taught TCP target in the arm's base frame: a position, and an orientation when the
/// operator set one (`None`: follow the interpolated/held orientation, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TcpWaypoint {
    /// TCP position in the base frame, m.
    pub position: Point3<f64>,
    /// TCP orientation in the base frame, when taught.
    pub orientation: Option<UnitQuaternion<f64>>,
}

impl TcpWaypoint {
    /// A position-only waypoint.
    pub fn position(position: Point3<f64>) -> Self {
        Self {
            position,
            orientation: None,
        }
    }

    /// A full-pose waypoint from `base_from_tcp`.
    pub fn pose(base_from_tcp: &Isometry3<f64>) -> Self {
        Self {
            position: Point3::from(base_from_tcp.translation.vector),
            orientation: Some(base_from_tcp.rotation),
        }
    }

    fn is_finite(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self
                .orientation
                .is_none_or(|q| q.coords.iter().all(|v| v.is_finite()))
    }
}

/// One arc-length sample of a [`TcpSpline`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// Arc length from the start of the path, m.
    pub s: f64,
    /// TCP pose at `s`.
    pub base_from_tcp: Isometry3<f64>,
}

/// An orientation key: arc length, orientation, and the rotation to the next key.
#[derive(Debug, Clone, Copy)]
struct OrientationKey {
    s: f64,
    rotation: UnitQuaternion<f64>,
    /// Scaled axis of `next * rotation⁻¹` (zero for the last key).
    to_next: Vector3<f64>,
}

/// A smooth TCP path (`base_from_tcp` poses) from the start pose through taught waypoints.
#[derive(Debug, Clone)]
pub struct TcpSpline {
    curve: CentripetalCurve,
    /// For each control point: `None` for the start, else the waypoint index.
    control_waypoint: Vec<Option<usize>>,
    keys: Vec<OrientationKey>,
}

impl TcpSpline {
    /// Builds the path from `base_from_tcp_start` (always the first control point) through
    /// `waypoints`. See the module docs for orientation and duplicate handling.
    pub fn new(
        base_from_tcp_start: &Isometry3<f64>,
        waypoints: &[TcpWaypoint],
    ) -> Result<Self, SplineError> {
        if waypoints.is_empty() {
            return Err(SplineError::NoWaypoints);
        }
        let start_finite = base_from_tcp_start
            .translation
            .vector
            .iter()
            .all(|v| v.is_finite())
            && base_from_tcp_start
                .rotation
                .coords
                .iter()
                .all(|v| v.is_finite());
        if !start_finite {
            return Err(SplineError::NonFiniteStart);
        }
        if let Some(i) = waypoints.iter().position(|w| !w.is_finite()) {
            return Err(SplineError::NonFinite { waypoint: i });
        }
        let mut positions = Vec::with_capacity(waypoints.len() + 1);
        positions.push(Point3::from(base_from_tcp_start.translation.vector));
        positions.extend(waypoints.iter().map(|w| w.position));
        let orientation_of = |i: usize| {
            if i == 0 {
                Some(base_from_tcp_start.rotation)
            } else {
                waypoints[i - 1].orientation
            }
        };
        let kept = distinct_indices(&positions);
        let curve = CentripetalCurve::from_distinct(kept.iter().map(|&i| positions[i]).collect())?;
        let mut keys: Vec<OrientationKey> = Vec::new();
        for (c, &first) in kept.iter().enumerate() {
            let end = kept.get(c + 1).copied().unwrap_or(positions.len());
            if let Some(rotation) = (first..end).find_map(orientation_of) {
                keys.push(OrientationKey {
                    s: curve.control_s[c],
                    rotation,
                    to_next: Vector3::zeros(),
                });
            }
        }
        for i in 1..keys.len() {
            let delta = keys[i].rotation * keys[i - 1].rotation.inverse();
            keys[i - 1].to_next = delta.scaled_axis();
        }
        let control_waypoint = kept
            .iter()
            .map(|&i| if i == 0 { None } else { Some(i - 1) })
            .collect();
        Ok(Self {
            curve,
            control_waypoint,
            keys,
        })
    }

    /// The position curve.
    pub fn curve(&self) -> &CentripetalCurve {
        &self.curve
    }

    /// Total arc length, m.
    pub fn length(&self) -> f64 {
        self.curve.length()
    }

    /// For each control point, the waypoint it came from (`None`: the start pose).
    pub fn control_waypoints(&self) -> &[Option<usize>] {
        &self.control_waypoint
    }

    /// The taught waypoint nearest (in arc length) to arc length `s`; a sample nearest the
    /// start pose reports the first waypoint of the path.
    pub fn nearest_waypoint(&self, s: f64) -> usize {
        let seg = self.curve.segment_at(s);
        let cs = &self.curve.control_s;
        let c = if s - cs[seg] <= cs[seg + 1] - s {
            seg
        } else {
            seg + 1
        };
        self.control_waypoint[c]
            .or_else(|| self.control_waypoint.iter().find_map(|w| *w))
            .unwrap_or(0)
    }

    /// Largest rate of turn of the orientation along the path, rad per metre of arc length
    /// (0 when the orientation is held). Lets a caller choose a spacing that also bounds the
    /// rotation between samples.
    pub fn max_rotation_per_metre(&self) -> f64 {
        self.keys
            .windows(2)
            .map(|k| k[0].to_next.norm() / (k[1].s - k[0].s))
            .fold(0.0, f64::max)
    }

    /// Orientation at arc length `s`.
    pub fn orientation_at(&self, s: f64) -> UnitQuaternion<f64> {
        let i = self.keys.partition_point(|k| k.s <= s).saturating_sub(1);
        let key = &self.keys[i];
        match self.keys.get(i + 1) {
            Some(next) if next.s > key.s => {
                let t = ((s - key.s) / (next.s - key.s)).clamp(0.0, 1.0);
                UnitQuaternion::from_scaled_axis(key.to_next * t) * key.rotation
            }
            _ => key.rotation,
        }
    }

    /// TCP pose at arc length `s` (clamped to the path).
    pub fn pose_at(&self, s: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.curve.position_at(s).coords),
            self.orientation_at(s),
        )
    }

    /// Evenly spaced samples from start to end (both included) whose spacing is at most
    /// `spacing_m`: the actual spacing is `length / ceil(length / spacing_m)`.
    pub fn sample_by_arc_length(&self, spacing_m: f64) -> Result<Vec<PoseSample>, SplineError> {
        self.sample_count(count_for_spacing(self.length(), spacing_m)?)
    }

    /// Samples at most `spacing_m` apart that include every control point (the start and
    /// each taught waypoint) exactly: each segment between control points is sampled evenly
    /// on its own. This is what the pre-solve uses, so the arm passes *through* every taught
    /// target rather than within half a spacing of it.
    pub fn sample_through_waypoints(&self, spacing_m: f64) -> Result<Vec<PoseSample>, SplineError> {
        let control = self.curve.control_arc_length();
        let mut arc = Vec::new();
        for pair in control.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let n = count_for_spacing(b - a, spacing_m)?;
            if arc.len() + n > MAX_SAMPLES {
                return Err(SplineError::TooManySamples {
                    requested: arc.len() + n,
                    limit: MAX_SAMPLES,
                });
            }
            let start = usize::from(!arc.is_empty());
            arc.extend((start..n).map(|i| {
                if i + 1 == n {
                    b
                } else {
                    a + (b - a) * i as f64 / (n - 1) as f64
                }
            }));
        }
        if arc.len() < 2 {
            return self.sample_count(2);
        }
        Ok(arc
            .into_iter()
            .map(|s| PoseSample {
                s,
                base_from_tcp: self.pose_at(s),
            })
            .collect())
    }

    /// `n >= 2` evenly spaced samples from start to end, both included.
    pub fn sample_count(&self, n: usize) -> Result<Vec<PoseSample>, SplineError> {
        Ok(self
            .curve
            .even_arc_lengths(n)?
            .into_iter()
            .map(|s| PoseSample {
                s,
                base_from_tcp: self.pose_at(s),
            })
            .collect())
    }
}
