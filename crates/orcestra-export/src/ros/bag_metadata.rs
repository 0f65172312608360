//! `metadata.yaml` of a one-topic rosbag2 folder (format version 9, storage mcap).

use std::fmt::Write as _;

/// What `metadata.yaml` says about the bag.
pub(crate) struct BagSummary<'a> {
    /// File name of the one mcap file (`<dirname>_0.mcap`).
    pub file_name: &'a str,
    /// Topic, e.g. `/arm_sdk`.
    pub topic: &'a str,
    /// ROS type, e.g. `unitree_hg/msg/LowCmd`.
    pub type_name: &'a str,
    /// Number of messages.
    pub message_count: usize,
    /// Earliest log time, ns (0 for an empty bag).
    pub start_ns: u64,
    /// Latest minus earliest log time, ns.
    pub duration_ns: u64,
}

/// The offered QoS of the topic: keep last 10, reliable, volatile, default durations, in the
/// version-9 form (a list of profiles with enum names). `indent` prefixes every line.
pub(crate) fn qos_profiles_yaml(indent: &str) -> String {
    let lines = [
        "- history: keep_last",
        "  depth: 10",
        "  reliability: reliable",
        "  durability: volatile",
        "  deadline:",
        "    sec: 0",
        "    nsec: 0",
        "  lifespan:",
        "    sec: 0",
        "    nsec: 0",
        "  liveliness: automatic",
        "  liveliness_lease_duration:",
        "    sec: 0",
        "    nsec: 0",
        "  avoid_ros_namespace_conventions: false",
    ];
    lines
        .iter()
        .map(|line| format!("{indent}{line}\n"))
        .collect()
}

/// The body of `rosbag2_bagfile_information` (unindented), as rosbag2 also stores it in the
/// mcap `rosbag2` metadata record.
pub(crate) fn bagfile_information_yaml(bag: &BagSummary<'_>) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "version: 9\n\
         storage_identifier: mcap\n\
         duration:\n  nanoseconds: {duration}\n\
         starting_time:\n  nanoseconds_since_epoch: {start}\n\
         message_count: {count}\n\
         topics_with_message_count:\n\
         \x20 - topic_metadata:\n\
         \x20     name: {topic}\n\
         \x20     type: {type_name}\n\
         \x20     serialization_format: cdr\n\
         \x20     offered_qos_profiles:\n",
        duration = bag.duration_ns,
        start = bag.start_ns,
        count = bag.message_count,
        topic = bag.topic,
        type_name = bag.type_name,
    );
    out.push_str(&qos_profiles_yaml("        "));
    let _ = write!(
        out,
        "      type_description_hash: ''\n\
         \x20   message_count: {count}\n\
         compression_format: ''\n\
         compression_mode: ''\n\
         relative_file_paths:\n\
         \x20 - {file}\n\
         files:\n\
         \x20 - path: {file}\n\
         \x20   starting_time:\n\
         \x20     nanoseconds_since_epoch: {start}\n\
         \x20   duration:\n\
         \x20     nanoseconds: {duration}\n\
         \x20   message_count: {count}\n\
         custom_data: ~\n\
         ros_distro: ''\n",
        count = bag.message_count,
        file = bag.file_name,
        start = bag.start_ns,
        duration = bag.duration_ns,
    );
    out
}

/// The whole `metadata.yaml`.
pub(crate) fn metadata_yaml(bag: &BagSummary<'_>) -> String {
    let mut out = String::from("rosbag2_bagfile_information:\n");
    for line in bagfile_information_yaml(bag).lines() {
        let _ = writeln!(out, "  {line}");
    }
    out
}
