//! ROS 2 messages: YAML, CDR and rosbag2 (mcap) writers.
