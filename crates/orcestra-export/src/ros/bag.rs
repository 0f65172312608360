//! A one-topic rosbag2 folder (metadata.yaml version 9 + one mcap file), written atomically.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use mcap::records::MessageHeader;

use super::RosError;
use super::bag_metadata::{BagSummary, bagfile_information_yaml, metadata_yaml, qos_profiles_yaml};
use super::num::yaml_string;

/// Distinguishes temporary folders of concurrent writers in one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes the rosbag2 folder `dir` with one topic: `metadata.yaml` (version 9, storage
/// `mcap`, serialization `cdr`, a reliable/volatile offered QoS profile, empty
/// `type_description_hash`) and `<dirname>_0.mcap` (profile `ros2`, one schema `type_name`
/// with encoding `ros2msg` and `msg_definition` as its text, one channel with message
/// encoding `cdr`, no compression). `messages` are `(log time ns, CDR bytes)`; the publish
/// time is the log time.
///
/// Atomic: everything is written into a temporary sibling folder and synced, then renamed to
/// `dir`; an existing `dir` is replaced only after the new folder is complete. Refused: a
/// topic that is not an absolute ROS name, a type that is not `pkg/msg/Type`, a `dir`
/// without a usable folder name or that is a file; I/O failures are errors.
pub fn write_rosbag2(
    dir: &Path,
    topic: &str,
    type_name: &str,
    msg_definition: &str,
    messages: &[(u64, Vec<u8>)],
) -> Result<(), RosError> {
    check_topic(topic)?;
    check_type_name(type_name)?;
    let bag_name = dir
        .file_name()
        .and_then(|name| name.to_str())
        .filter(|name| !name.chars().any(char::is_control))
        .ok_or_else(|| RosError::BadName {
            what: "bag folder",
            name: dir.display().to_string(),
        })?;
    if dir.exists() && !dir.is_dir() {
        return Err(RosError::NotAFolder(dir.to_path_buf()));
    }
    let parent = match dir.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let unique = format!(
        "{}-{}",
        std::process::id(),
        TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    );
    let temp = parent.join(format!(".{bag_name}.tmp-{unique}"));
    fs::create_dir(&temp).map_err(io_at(&temp))?;
    let contents = BagContents {
        bag_name,
        topic,
        type_name,
        msg_definition,
        messages,
    };
    if let Err(error) = write_bag_files(&temp, &contents) {
        let _ = fs::remove_dir_all(&temp);
        return Err(error);
    }
    let old = parent.join(format!(".{bag_name}.old-{unique}"));
    if let Err(error) = move_into_place(&temp, dir, &old) {
        let _ = fs::remove_dir_all(&temp);
        return Err(error);
    }
    sync_folder(&parent)
}

/// What goes into the bag.
struct BagContents<'a> {
    bag_name: &'a str,
    topic: &'a str,
    type_name: &'a str,
    msg_definition: &'a str,
    messages: &'a [(u64, Vec<u8>)],
}

/// Writes and syncs the mcap file and `metadata.yaml` into the (new, empty) folder `folder`.
fn write_bag_files(folder: &Path, bag: &BagContents<'_>) -> Result<(), RosError> {
    let file_name = format!("{}_0.mcap", bag.bag_name);
    let start_ns = bag.messages.iter().map(|(t, _)| *t).min().unwrap_or(0);
    let end_ns = bag.messages.iter().map(|(t, _)| *t).max().unwrap_or(0);
    let file_yaml = yaml_string("bag file", &file_name)?;
    let summary = BagSummary {
        file_name: &file_yaml,
        topic: bag.topic,
        type_name: bag.type_name,
        message_count: bag.messages.len(),
        start_ns,
        duration_ns: end_ns - start_ns,
    };
    let mcap_path = folder.join(&file_name);
    write_mcap(&mcap_path, bag, &bagfile_information_yaml(&summary))?;
    let meta_path = folder.join("metadata.yaml");
    let mut meta = File::create(&meta_path).map_err(io_at(&meta_path))?;
    meta.write_all(metadata_yaml(&summary).as_bytes())
        .and_then(|()| meta.sync_all())
        .map_err(io_at(&meta_path))?;
    sync_folder(folder)
}

/// The mcap file: header profile `ros2`, schema, channel, messages, the `rosbag2` metadata
/// record, summary; synced to disk.
fn write_mcap(path: &Path, bag: &BagContents<'_>, information: &str) -> Result<(), RosError> {
    let file = File::create(path).map_err(io_at(path))?;
    let options = mcap::WriteOptions::new()
        .profile("ros2")
        .library("orcestra-export")
        .compression(None);
    let mut writer = options.create(BufWriter::new(file))?;
    let schema_id = writer.add_schema(bag.type_name, "ros2msg", bag.msg_definition.as_bytes())?;
    let channel_metadata =
        BTreeMap::from([("offered_qos_profiles".to_string(), qos_profiles_yaml(""))]);
    let channel_id = writer.add_channel(schema_id, bag.topic, "cdr", &channel_metadata)?;
    for (index, (log_time, data)) in bag.messages.iter().enumerate() {
        let sequence = u32::try_from(index).map_err(|_| RosError::TooMany {
            what: "bag messages",
            count: bag.messages.len(),
        })?;
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time: *log_time,
            publish_time: *log_time,
        };
        writer.write_to_known_channel(&header, data)?;
    }
    writer.write_metadata(&mcap::records::Metadata {
        name: "rosbag2".to_string(),
        metadata: BTreeMap::from([(
            "serialized_metadata".to_string(),
            information.trim_end().to_string(),
        )]),
    })?;
    writer.finish()?;
    let file = writer
        .into_inner()
        .into_inner()
        .map_err(|error| RosError::Io {
            path: path.to_path_buf(),
            source: error.into_error(),
        })?;
    file.sync_all().map_err(io_at(path))
}

/// Renames the complete `temp` folder to `dir`, moving an existing `dir` aside to `old`
/// first and deleting it afterwards (restored if the second rename fails).
fn move_into_place(temp: &Path, dir: &Path, old: &Path) -> Result<(), RosError> {
    if !dir.exists() {
        return fs::rename(temp, dir).map_err(io_at(dir));
    }
    fs::rename(dir, old).map_err(io_at(dir))?;
    if let Err(error) = fs::rename(temp, dir) {
        let _ = fs::rename(old, dir);
        return Err(RosError::Io {
            path: dir.to_path_buf(),
            source: error,
        });
    }
    fs::remove_dir_all(old).map_err(io_at(old))
}

/// Syncs a folder's entries (the renames and new files) to disk.
fn sync_folder(folder: &Path) -> Result<(), RosError> {
    #[cfg(unix)]
    File::open(folder)
        .and_then(|handle| handle.sync_all())
        .map_err(io_at(folder))?;
    #[cfg(not(unix))]
    let _ = folder;
    Ok(())
}

/// Maps an I/O error to [`RosError::Io`] at `path`.
fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> RosError + '_ {
    move |source| RosError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An absolute ROS 2 topic name: `/`-separated tokens of letters, digits and `_`, no token
/// starting with a digit, no empty token.
fn check_topic(topic: &str) -> Result<(), RosError> {
    let legal = topic.strip_prefix('/').is_some_and(|rest| {
        rest.split('/').all(|token| {
            !token.is_empty()
                && !token.starts_with(|c: char| c.is_ascii_digit())
                && token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
    });
    if legal {
        Ok(())
    } else {
        Err(RosError::BadName {
            what: "topic",
            name: topic.to_string(),
        })
    }
}

/// A ROS 2 message type name `pkg/msg/Type`.
fn check_type_name(type_name: &str) -> Result<(), RosError> {
    let parts: Vec<&str> = type_name.split('/').collect();
    let token = |t: &str| {
        t.starts_with(|c: char| c.is_ascii_alphabetic())
            && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if parts.len() == 3 && parts[1] == "msg" && token(parts[0]) && token(parts[2]) {
        Ok(())
    } else {
        Err(RosError::BadName {
            what: "message type",
            name: type_name.to_string(),
        })
    }
}
