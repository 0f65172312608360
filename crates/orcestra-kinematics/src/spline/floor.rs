//! Floor routes of the mobile base: the same curve in the plane z = 0, with headings.

use super::*;

/// One arc-length sample of a [`FloorSpline`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorSample {
    /// Arc length from the first point, m.
    pub s: f64,
    /// Floor position, world `[x, y]`, m.
    pub world_xy: [f64; 2],
    /// Direction of travel (yaw about +z), rad.
    pub heading: f64,
}

/// A smooth floor route for the mobile base: the same curve in the plane z = 0. The first
/// given point is the first control point (prepend the base position to start from it).
#[derive(Debug, Clone)]
pub struct FloorSpline {
    curve: CentripetalCurve,
}

impl FloorSpline {
    /// Builds the route through `world_points` (consecutive duplicates merged).
    pub fn new(world_points: &[[f64; 2]]) -> Result<Self, SplineError> {
        let points: Vec<Point3<f64>> = world_points
            .iter()
            .map(|p| Point3::new(p[0], p[1], 0.0))
            .collect();
        let (curve, _) = CentripetalCurve::new(&points)?;
        Ok(Self { curve })
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.curve.length()
    }

    /// The underlying curve (z = 0).
    pub fn curve(&self) -> &CentripetalCurve {
        &self.curve
    }

    /// Evenly spaced samples (spacing at most `spacing_m`), both ends included.
    pub fn sample_by_arc_length(&self, spacing_m: f64) -> Result<Vec<FloorSample>, SplineError> {
        self.sample_count(count_for_spacing(self.length(), spacing_m)?)
    }

    /// `n >= 2` evenly spaced samples, both ends included.
    pub fn sample_count(&self, n: usize) -> Result<Vec<FloorSample>, SplineError> {
        Ok(self
            .curve
            .even_arc_lengths(n)?
            .into_iter()
            .map(|s| {
                let p = self.curve.position_at(s);
                let t = self.curve.tangent_at(s);
                FloorSample {
                    s,
                    world_xy: [p.x, p.y],
                    heading: t.y.atan2(t.x),
                }
            })
            .collect())
    }
}
