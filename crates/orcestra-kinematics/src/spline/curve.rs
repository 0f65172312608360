//! The centripetal Catmull-Rom curve through control points and its arc-length
//! parameterisation (Gauss-Legendre quadrature, Newton inversion).

use super::*;

/// Gauss-Legendre nodes on [0, 1] and their weights (5 points, exact for degree 9).
const GL_NODES: [f64; 5] = [
    0.046_910_077_030_668_0,
    0.230_765_344_947_158_45,
    0.5,
    0.769_234_655_052_841_6,
    0.953_089_922_969_332,
];
const GL_WEIGHTS: [f64; 5] = [
    0.118_463_442_528_094_54,
    0.239_314_335_249_683_23,
    0.284_444_444_444_444_45,
    0.239_314_335_249_683_23,
    0.118_463_442_528_094_54,
];

/// One cubic segment `p(u) = ((a·u + b)·u + c)·u + d`, `u ∈ [0, 1]`.
#[derive(Debug, Clone, Copy)]
struct Cubic {
    a: Vector3<f64>,
    b: Vector3<f64>,
    c: Vector3<f64>,
    d: Vector3<f64>,
}

impl Cubic {
    fn point(&self, u: f64) -> Vector3<f64> {
        ((self.a * u + self.b) * u + self.c) * u + self.d
    }

    fn derivative(&self, u: f64) -> Vector3<f64> {
        (self.a * (3.0 * u) + self.b * 2.0) * u + self.c
    }

    fn speed(&self, u: f64) -> f64 {
        self.derivative(u).norm()
    }

    /// Arc length between `u0` and `u1` (5-point Gauss-Legendre).
    fn length(&self, u0: f64, u1: f64) -> f64 {
        let h = u1 - u0;
        GL_NODES
            .iter()
            .zip(GL_WEIGHTS)
            .map(|(x, w)| w * self.speed(u0 + h * x))
            .sum::<f64>()
            * h
    }

    /// Centripetal Catmull-Rom segment from `p1` to `p2`, in Hermite form.
    fn catmull_rom(
        p0: &Vector3<f64>,
        p1: &Vector3<f64>,
        p2: &Vector3<f64>,
        p3: &Vector3<f64>,
    ) -> Self {
        let dt0 = (p1 - p0).norm().sqrt();
        let dt1 = (p2 - p1).norm().sqrt();
        let dt2 = (p3 - p2).norm().sqrt();
        let m1 = ((p1 - p0) / dt0 - (p2 - p0) / (dt0 + dt1) + (p2 - p1) / dt1) * dt1;
        let m2 = ((p2 - p1) / dt1 - (p3 - p1) / (dt1 + dt2) + (p3 - p2) / dt2) * dt1;
        Self {
            a: (p1 - p2) * 2.0 + m1 + m2,
            b: (p2 - p1) * 3.0 - m1 * 2.0 - m2,
            c: m1,
            d: *p1,
        }
    }
}

/// A centripetal Catmull-Rom curve through distinct points, with an arc-length table.
/// The building block of [`TcpSpline`] and [`FloorSpline`].
#[derive(Debug, Clone)]
pub struct CentripetalCurve {
    points: Vec<Point3<f64>>,
    segments: Vec<Cubic>,
    /// Cumulative arc length at every sub-interval boundary.
    table: Vec<f64>,
    /// Arc length at every control point.
    pub(super) control_s: Vec<f64>,
}

impl CentripetalCurve {
    /// Builds the curve through `points`, merging consecutive duplicates. Returns the curve
    /// and, for each of its control points, the index of the input point it came from.
    /// Errors: empty input, a non-finite point (`NonFinite` with its input index), or fewer
    /// than two distinct points (`ZeroLength`).
    pub fn new(points: &[Point3<f64>]) -> Result<(Self, Vec<usize>), SplineError> {
        if points.is_empty() {
            return Err(SplineError::NoWaypoints);
        }
        if let Some(i) = points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
            return Err(SplineError::NonFinite { waypoint: i });
        }
        let kept = distinct_indices(points);
        let distinct: Vec<Point3<f64>> = kept.iter().map(|&i| points[i]).collect();
        Ok((Self::from_distinct(distinct)?, kept))
    }

    /// Builds the curve from finite points with no consecutive duplicates.
    pub(super) fn from_distinct(points: Vec<Point3<f64>>) -> Result<Self, SplineError> {
        let n = points.len();
        if n < 2 {
            return Err(SplineError::ZeroLength);
        }
        let v: Vec<Vector3<f64>> = points.iter().map(|p| p.coords).collect();
        let before = v[0] * 2.0 - v[1];
        let after = v[n - 1] * 2.0 - v[n - 2];
        let segments: Vec<Cubic> = (0..n - 1)
            .map(|i| {
                let p0 = if i == 0 { before } else { v[i - 1] };
                let p3 = if i + 2 < n { v[i + 2] } else { after };
                Cubic::catmull_rom(&p0, &v[i], &v[i + 1], &p3)
            })
            .collect();
        let k = SUBINTERVALS_PER_SEGMENT;
        let mut table = Vec::with_capacity(segments.len() * k + 1);
        let mut control_s = Vec::with_capacity(n);
        let mut s = 0.0;
        table.push(s);
        control_s.push(s);
        for seg in &segments {
            for j in 0..k {
                s += seg.length(j as f64 / k as f64, (j + 1) as f64 / k as f64);
                table.push(s);
            }
            control_s.push(s);
        }
        Ok(Self {
            points,
            segments,
            table,
            control_s,
        })
    }

    /// Total arc length, m.
    pub fn length(&self) -> f64 {
        self.control_s.last().copied().unwrap_or(0.0)
    }

    /// The (distinct) control points the curve passes through.
    pub fn control_points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// Arc length at each control point (first 0, last [`Self::length`]).
    pub fn control_arc_length(&self) -> &[f64] {
        &self.control_s
    }

    /// Index of the segment (between control points `i` and `i + 1`) containing arc length
    /// `s` (clamped to the curve).
    pub fn segment_at(&self, s: f64) -> usize {
        self.locate(s).0
    }

    /// Position at arc length `s` (clamped to `[0, length]`).
    pub fn position_at(&self, s: f64) -> Point3<f64> {
        let (seg, u) = self.locate(s);
        Point3::from(self.segments[seg].point(u))
    }

    /// Unit tangent (direction of travel) at arc length `s`.
    pub fn tangent_at(&self, s: f64) -> Unit<Vector3<f64>> {
        let (seg, u) = self.locate(s);
        let d = self.segments[seg].derivative(u);
        Unit::try_new(d, 1e-15).unwrap_or_else(|| {
            let chord = self.points[seg + 1] - self.points[seg];
            Unit::new_normalize(chord)
        })
    }

    /// Segment and local parameter `u` for arc length `s`.
    fn locate(&self, s: f64) -> (usize, f64) {
        let k = SUBINTERVALS_PER_SEGMENT;
        let last = self.segments.len() - 1;
        if s.is_nan() || s <= 0.0 {
            return (0, 0.0);
        }
        if s >= self.length() {
            return (last, 1.0);
        }
        let idx = self
            .table
            .partition_point(|&t| t <= s)
            .saturating_sub(1)
            .min(self.table.len() - 2);
        let (seg, sub) = (idx / k, idx % k);
        let (u0, u1) = (sub as f64 / k as f64, (sub + 1) as f64 / k as f64);
        let (s0, s1) = (self.table[idx], self.table[idx + 1]);
        let cubic = &self.segments[seg];
        let target = s - s0;
        let mut u = if s1 > s0 {
            u0 + (u1 - u0) * target / (s1 - s0)
        } else {
            u0
        };
        for _ in 0..4 {
            let f = cubic.length(u0, u) - target;
            let speed = cubic.speed(u);
            if speed <= 0.0 || f.abs() < 1e-14 {
                break;
            }
            u = (u - f / speed).clamp(u0, u1);
        }
        (seg, u)
    }

    /// Arc lengths of `n >= 2` evenly spaced samples from 0 to the length, inclusive.
    pub(super) fn even_arc_lengths(&self, n: usize) -> Result<Vec<f64>, SplineError> {
        if n < 2 {
            return Err(SplineError::InvalidCount(n));
        }
        if n > MAX_SAMPLES {
            return Err(SplineError::TooManySamples {
                requested: n,
                limit: MAX_SAMPLES,
            });
        }
        let length = self.length();
        let step = length / (n - 1) as f64;
        Ok((0..n)
            .map(|i| if i + 1 == n { length } else { i as f64 * step })
            .collect())
    }
}

/// Number of samples for an arc-length spacing of at most `spacing_m` over `length`.
pub(super) fn count_for_spacing(length: f64, spacing_m: f64) -> Result<usize, SplineError> {
    if !(spacing_m.is_finite() && spacing_m > 0.0) {
        return Err(SplineError::InvalidSpacing(spacing_m));
    }
    let intervals = (length / spacing_m).ceil().max(1.0);
    if intervals >= MAX_SAMPLES as f64 {
        return Err(SplineError::TooManySamples {
            requested: if intervals < usize::MAX as f64 {
                intervals as usize + 1
            } else {
                usize::MAX
            },
            limit: MAX_SAMPLES,
        });
    }
    Ok(intervals as usize + 1)
}

/// Indices of the points kept when consecutive duplicates are merged (first one kept).
pub(super) fn distinct_indices(points: &[Point3<f64>]) -> Vec<usize> {
    let mut kept: Vec<usize> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        match kept.last() {
            Some(&j) if (p - points[j]).norm() < DUPLICATE_TOLERANCE_M => {}
            _ => kept.push(i),
        }
    }
    kept
}
