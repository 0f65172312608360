//! Message definitions in the concatenated `ros2msg` form that rosbag2 stores in an mcap
//! schema record: the top-level `.msg` text, then each dependency after a line of 80 `=`
//! and a `MSG: pkg/Type` line.

/// ROS type name of [`JOINT_TRAJECTORY_MSG`].
pub const JOINT_TRAJECTORY_TYPE: &str = "trajectory_msgs/msg/JointTrajectory";

/// `trajectory_msgs/msg/JointTrajectory` with its dependencies (Header, Time,
/// JointTrajectoryPoint, Duration).
pub const JOINT_TRAJECTORY_MSG: &str = "\
std_msgs/Header header
string[] joint_names
trajectory_msgs/JointTrajectoryPoint[] points
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: trajectory_msgs/JointTrajectoryPoint
float64[] positions
float64[] velocities
float64[] accelerations
float64[] effort
builtin_interfaces/Duration time_from_start
================================================================================
MSG: builtin_interfaces/Duration
int32 sec
uint32 nanosec
";

/// ROS type name of [`LOW_CMD_MSG`].
pub const LOW_CMD_TYPE: &str = "unitree_hg/msg/LowCmd";

/// `unitree_hg/msg/LowCmd` (the G1's low-level command, also on `/arm_sdk`) with its
/// dependency `unitree_hg/msg/MotorCmd`, as in unitree_ros2.
pub const LOW_CMD_MSG: &str = "\
uint8 mode_pr
uint8 mode_machine
unitree_hg/MotorCmd[35] motor_cmd
uint32[4] reserve
uint32 crc
================================================================================
MSG: unitree_hg/MotorCmd
uint8 mode
float32 q
float32 dq
float32 tau
float32 kp
float32 kd
uint32 reserve
";
