//! XCDR1 little-endian serialisation (what `rmw_fastrtps`/`rmw_cyclonedds` put on the wire
//! and rosbag2 stores), and `trajectory_msgs/msg/JointTrajectory` in it.

use orcestra_plan::JointTrajectoryPoint;

use super::RosError;
use super::check::check_points;

/// Encapsulation header: CDR_LE, options 0.
const ENCAPSULATION_CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A growing CDR buffer. Alignment is relative to the byte after the 4-byte encapsulation
/// header; padding bytes are zero.
#[derive(Debug, Clone)]
pub(crate) struct CdrWriter {
    buf: Vec<u8>,
}

impl CdrWriter {
    /// An empty message: just the encapsulation header.
    pub(crate) fn new() -> Self {
        Self {
            buf: ENCAPSULATION_CDR_LE.to_vec(),
        }
    }

    /// Pads with zeros to a multiple of `size` after the header.
    fn align(&mut self, size: usize) {
        while !(self.buf.len() - ENCAPSULATION_CDR_LE.len()).is_multiple_of(size) {
            self.buf.push(0);
        }
    }

    /// `uint8`.
    pub(crate) fn u8(&mut self, value: u8) {
        self.buf.push(value);
    }

    /// `uint32`.
    pub(crate) fn u32(&mut self, value: u32) {
        self.align(4);
        self.buf.extend_from_slice(&value.to_le_bytes());
    }

    /// `int32`.
    pub(crate) fn i32(&mut self, value: i32) {
        self.align(4);
        self.buf.extend_from_slice(&value.to_le_bytes());
    }

    /// `float32`.
    pub(crate) fn f32(&mut self, value: f32) {
        self.align(4);
        self.buf.extend_from_slice(&value.to_le_bytes());
    }

    /// A sequence length (`uint32`).
    pub(crate) fn seq_len(&mut self, what: &'static str, count: usize) -> Result<(), RosError> {
        let count = u32::try_from(count).map_err(|_| RosError::TooMany { what, count })?;
        self.u32(count);
        Ok(())
    }

    /// `string`: `uint32` length including the NUL, the bytes, the NUL.
    pub(crate) fn string(&mut self, text: &str) -> Result<(), RosError> {
        self.seq_len("string bytes", text.len() + 1)?;
        self.buf.extend_from_slice(text.as_bytes());
        self.buf.push(0);
        Ok(())
    }

    /// `float64[]`: length, then (only when non-empty) alignment to 8 and the values.
    pub(crate) fn f64_seq(&mut self, values: &[f64]) -> Result<(), RosError> {
        self.seq_len("float64 sequence", values.len())?;
        if !values.is_empty() {
            self.align(8);
        }
        for value in values {
            self.buf.extend_from_slice(&value.to_le_bytes());
        }
        Ok(())
    }

    /// The finished message bytes.
    pub(crate) fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// The same message as [`joint_trajectory_yaml`](super::joint_trajectory_yaml) (without
/// comments), serialised as CDR: header stamp 0, frame_id `''`, `effort` empty.
///
/// Refused: what the YAML writer refuses (non-finite values, wrong array lengths, bad or
/// non-increasing times, illegal joint names).
pub fn joint_trajectory_cdr(
    joint_names: &[String],
    points: &[JointTrajectoryPoint],
) -> Result<Vec<u8>, RosError> {
    let times = check_points(joint_names, points)?;
    let mut cdr = CdrWriter::new();
    cdr.i32(0); // header.stamp.sec
    cdr.u32(0); // header.stamp.nanosec
    cdr.string("")?; // header.frame_id
    cdr.seq_len("joint names", joint_names.len())?;
    for name in joint_names {
        cdr.string(name)?;
    }
    cdr.seq_len("points", points.len())?;
    for (point, (sec, nanosec)) in points.iter().zip(times) {
        cdr.f64_seq(&point.positions)?;
        cdr.f64_seq(&point.velocities)?;
        cdr.f64_seq(&point.accelerations)?;
        cdr.f64_seq(&[])?; // effort
        cdr.i32(sec);
        cdr.u32(nanosec);
    }
    Ok(cdr.finish())
}
