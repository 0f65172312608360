//! Setpoint streams at a controller's period through a validated trajectory.

use orcestra_plan::JointTrajectory;

/// One controller setpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Setpoint {
    /// Joint positions.
    pub positions: Vec<f64>,
    /// The trajectory sample it lands on exactly, when it does.
    pub sample: Option<usize>,
}

/// Setpoints every controller period through `trajectory`, landing exactly on each sample
/// in `anchors` (sorted indices; the first and last samples always are): each stretch
/// between anchors takes a whole number of periods, its time line stretched by less than
/// one period, so the motion is never faster than validated. Between samples the
/// positions follow the cubic Hermite curve through the samples' positions and velocities.
/// The first setpoint is the first sample (`q0`).
pub fn aligned_setpoints(
    trajectory: &JointTrajectory,
    anchors: &[usize],
    period_s: f64,
) -> Vec<Setpoint> {
    let points = &trajectory.points;
    let Some(last) = points.len().checked_sub(1) else {
        return Vec::new();
    };
    let mut stops: Vec<usize> = anchors.iter().copied().filter(|&k| k <= last).collect();
    stops.push(0);
    stops.push(last);
    stops.sort_unstable();
    stops.dedup();
    let mut out = vec![Setpoint {
        positions: points[0].positions.clone(),
        sample: Some(0),
    }];
    for pair in stops.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (ta, tb) = (points[a].time_from_start, points[b].time_from_start);
        let steps = (((tb - ta) / period_s) - 1e-9).ceil().max(1.0) as usize;
        for k in 1..=steps {
            if k == steps {
                out.push(Setpoint {
                    positions: points[b].positions.clone(),
                    sample: Some(b),
                });
            } else {
                let t = ta + (tb - ta) * k as f64 / steps as f64;
                out.push(Setpoint {
                    positions: hermite_at(trajectory, a, b, t),
                    sample: None,
                });
            }
        }
    }
    out
}

/// Positions at time `t` within samples `from..=to`, on the cubic Hermite curve.
fn hermite_at(trajectory: &JointTrajectory, from: usize, to: usize, t: f64) -> Vec<f64> {
    let points = &trajectory.points[from..=to];
    let i = points
        .partition_point(|p| p.time_from_start <= t)
        .clamp(1, points.len() - 1);
    let (p0, p1) = (&points[i - 1], &points[i]);
    let h = p1.time_from_start - p0.time_from_start;
    if h <= 0.0 {
        return p1.positions.clone();
    }
    let s = ((t - p0.time_from_start) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    );
    (0..p0.positions.len())
        .map(|j| {
            let v0 = p0.velocities.get(j).copied().unwrap_or(0.0);
            let v1 = p1.velocities.get(j).copied().unwrap_or(0.0);
            h00 * p0.positions[j] + h10 * h * v0 + h01 * p1.positions[j] + h11 * h * v1
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use orcestra_plan::JointTrajectoryPoint;

    fn ramp() -> JointTrajectory {
        // q = t² / 2 on [0, 1], then q = t − 1/2 ... sampled unevenly.
        let times = [0.0, 0.013, 0.4, 0.41, 1.0];
        JointTrajectory {
            joint_names: vec!["j".into()],
            points: times
                .iter()
                .map(|&t: &f64| JointTrajectoryPoint {
                    time_from_start: t,
                    positions: vec![t * t / 2.0],
                    velocities: vec![t],
                    accelerations: vec![1.0],
                })
                .collect(),
            gripper_events: Vec::new(),
        }
    }

    #[test]
    fn anchors_are_hit_exactly_and_the_time_line_only_stretches() {
        let t = ramp();
        let s = aligned_setpoints(&t, &[2], 0.008);
        let hits: Vec<usize> = s.iter().filter_map(|p| p.sample).collect();
        assert_eq!(hits, vec![0, 2, 4]);
        let k2 = s.iter().position(|p| p.sample == Some(2)).unwrap();
        // 0.4 s at 8 ms is exactly 50 periods; 0.6 s more is 75.
        assert_eq!(k2, 50);
        assert_eq!(s.len(), 1 + 50 + 75);
        assert_eq!(s[k2].positions, t.points[2].positions);
        // The Hermite curve reproduces a quadratic exactly.
        let mid = &s[25].positions[0];
        assert!((mid - 0.2f64 * 0.2 / 2.0).abs() < 1e-12, "{mid}");
    }
}
