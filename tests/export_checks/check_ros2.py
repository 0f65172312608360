"""Checks of a ROS 2 export: JointTrajectory YAML (+ approach, + rosbag2) for the arms, the
Nav2 goal, SpeedLimit and Path for the Scout."""

import math
import os
import re

import numpy as np
import yaml
from rosbags.rosbag2 import Reader

import common
import rosmsg_check

JOINT_NAMES = {
    "ur3": ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
            "wrist_2_joint", "wrist_3_joint"],
    ("kr600_fortec", "kroshu"): [f"joint_{i}" for i in range(1, 7)],
    ("kr600_fortec", "experimental"): [f"joint_a{i}" for i in range(1, 7)],
}
TOPIC = {"ur3": "/scaled_joint_trajectory_controller/joint_trajectory",
         "kr600_fortec": "/joint_trajectory_controller/joint_trajectory"}
JT = "trajectory_msgs/msg/JointTrajectory"
BAG_THRESHOLD = 120000
# libyaml's loader when PyYAML has it (same YAML 1.1 rules as SafeLoader, much faster).
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
DECIMALS = re.compile(r"(?<![\w.])-?\d+\.(\d{10,})")


def driver_joint_names(export):
    if export.model == "ur3":
        return JOINT_NAMES["ur3"]
    return JOINT_NAMES[(export.model, export.options.get("kuka_names", "kroshu"))]


def load_yaml(report, path, export):
    """(parsed YAML, raw lines) after the text rules; None when unreadable."""
    if not common.exists(report, path):
        return None, None
    text = common.read_text(report, path)
    if text is None:
        return None, None
    lines = text.split("\n")
    comments = []
    for line in lines:
        if not line.startswith("#"):
            break
        comments.append(line[1:].strip())
    common.check_provenance(report, path, comments, export)
    common.check_numbers(report, path, lines, "#")
    common.check_no_wall_clock(report, path, text, export)
    for lineno, line in enumerate(lines, 1):
        m = DECIMALS.search(line.split("#", 1)[0])
        report.check(m is None, path, lineno, "a float with more than 9 decimals")
    try:
        return yaml.load(text, Loader=SAFE_LOADER), lines
    except yaml.YAMLError as e:
        report.check(False, path, None, f"YAML does not load: {e}")
        return None, None


def strict(report, path, store, typename, value):
    """The message from the YAML value, strictly, after a CDR round trip; None on failure."""
    try:
        message, _ = rosmsg_check.round_trip(store, typename, value)
        report.check(True, path, None, "")
        return message
    except rosmsg_check.MessageError as e:
        report.check(False, path, None, f"not a valid {typename}: {e}")
        return None


def check(report, export):
    store = rosmsg_check.typestore_for(export.options.get("ros_distro", "humble"))
    if export.model == "scout_v2":
        check_scout(report, export, store)
    else:
        check_arm(report, export, store)


def check_arm(report, export, store):
    main = next((f for f in export.files if f.endswith(".yaml")
                 and not f.endswith(".approach.yaml") and "_bag" not in f), None)
    if not report.check(main is not None, export.files, None, "no X.yaml in the ros2 export"):
        return
    names = driver_joint_names(export)
    value, lines = load_yaml(report, main, export)
    msg = strict(report, main, store, JT, value) if value is not None else None
    if msg is not None:
        for problem in rosmsg_check.joint_trajectory_problems(msg, names):
            report.check(False, main, None, f"JTC: {problem}")
        check_trajectory(report, main, msg, export)
        check_marks(report, main, lines, msg, export)
    approach = main[:-len(".yaml")] + ".approach.yaml"
    value, _ = load_yaml(report, approach, export)
    amsg = strict(report, approach, store, JT, value) if value is not None else None
    if amsg is not None:
        for problem in rosmsg_check.joint_trajectory_problems(amsg, names):
            report.check(False, approach, None, f"JTC: {problem}")
        check_approach(report, approach, amsg, export)
    bag = main[:-len(".yaml")] + "_bag"
    if os.path.getsize(main) > BAG_THRESHOLD or os.path.isdir(bag):
        if report.check(os.path.isdir(bag), bag, None,
                        f"X.yaml is over {BAG_THRESHOLD} bytes but there is no X_bag/"):
            check_trajectory_bag(report, bag, export, store, msg)


def check_trajectory(report, path, msg, export):
    joints = export.chain().actuated
    points = msg.points
    if not points:
        return
    first = np.asarray(points[0].positions)
    report.check(len(first) == 6 and np.max(np.abs(first - export.q0)) <= 1e-6, path, None,
                 "the first point is not q0")
    report.check(rosmsg_check.duration_s(points[0].time_from_start) == 0, path, None,
                 "the first point is not at t = 0")
    last = points[-1]
    report.check(len(last.accelerations) == 6 and not np.any(np.asarray(last.accelerations)),
                 path, None, "the last point's accelerations are not all 0")
    vmax = np.array([export.rho * j.velocity for j in joints])
    previous = None
    for i, point in enumerate(points):
        q = np.asarray(point.positions)
        if len(q) != 6:
            continue
        common.check_joint_limits(report, path, None, joints, q, f"point {i}")
        v = np.asarray(point.velocities)
        if len(v) == 6:
            report.check(bool(np.all(np.abs(v) <= vmax * 1.01 + 1e-9)), path, None,
                         f"point {i}: a velocity above rho*v_max: {v.tolist()}")
        t = rosmsg_check.duration_s(point.time_from_start)
        if previous is not None and t > previous[0]:
            speed = np.abs(q - previous[1]) / (t - previous[0])
            slack = 2e-6 / (t - previous[0])
            report.check(bool(np.all(speed <= vmax * 1.01 + slack)), path, None,
                         f"point {i}: joint chord speed {speed.max():.6f} rad/s above rho*v_max")
        previous = (t, q)


def check_marks(report, path, lines, msg, export):
    """`# waypoint K` lines right before a point's `- positions:` line."""
    marks, index, pending = [], -1, None
    for lineno, line in enumerate(lines, 1):
        m = re.fullmatch(r"\s*# waypoint (\d+)\s*", line)
        if m:
            pending = (int(m.group(1)), lineno)
            continue
        if re.match(r"^- positions:", line):
            index += 1
            if pending:
                marks.append((pending[0], pending[1], index))
        elif pending:
            report.check(False, path, pending[1], "`# waypoint K` not right before `- positions:`")
        pending = None
    common.check_waypoint_marks(report, path, [(k, None) for k, _, _ in marks], export)
    for number, lineno, index in marks:
        if index < len(msg.points) and len(msg.points[index].positions) == 6:
            common.check_waypoint_fk(report, path, lineno + 1, export, number,
                                     list(msg.points[index].positions))


def check_approach(report, path, msg, export):
    ok = report.check(len(msg.points) == 1, path, None,
                      f"the approach has {len(msg.points)} points, not one (q0)")
    if not ok:
        return
    point = msg.points[0]
    q = np.asarray(point.positions)
    report.check(len(q) == 6 and np.max(np.abs(q - export.q0)) <= 1e-6, path, None,
                 "the approach point is not q0")
    report.check(len(point.velocities) == 6 and not np.any(np.asarray(point.velocities)), path,
                 None, "the approach point's velocities are not 0")
    report.check(rosmsg_check.duration_s(point.time_from_start) > 0, path, None,
                 "the approach point has no time (T must be > 0)")


def bag_metadata(report, bag):
    path = os.path.join(bag, "metadata.yaml")
    if not common.exists(report, path):
        return None
    with open(path) as f:
        info = (yaml.load(f, Loader=SAFE_LOADER) or {}).get("rosbag2_bagfile_information", {})
    report.check(info.get("version") == 9, path, None, f"metadata version {info.get('version')} != 9")
    report.check(info.get("storage_identifier") == "mcap", path, None,
                 f"storage {info.get('storage_identifier')} != mcap")
    return info


def read_bag(report, bag, store, typename):
    """[(connection, timestamp ns, message)] of the bag; [] (a failure) when it cannot be read."""
    try:
        with Reader(bag) as reader:
            return [(c, t, store.deserialize_cdr(raw, typename))
                    for c, t, raw in reader.messages()], list(reader.connections)
    except Exception as e:  # rosbags raises several types; any of them is a failure here
        report.check(False, bag, None, f"rosbags cannot read the bag: {type(e).__name__}: {e}")
        return [], []


def check_trajectory_bag(report, bag, export, store, yaml_msg):
    if bag_metadata(report, bag) is None:
        return
    messages, connections = read_bag(report, bag, store, JT)
    report.check(len(connections) == 1 and connections[0].topic == TOPIC[export.model]
                 and connections[0].msgtype == JT, bag, None,
                 f"the bag must hold one connection {TOPIC[export.model]} of {JT}")
    if report.check(len(messages) == 1, bag, None, f"{len(messages)} messages, not one"):
        # The YAML has 9 decimals, the bag may hold the full doubles: 5e-10 apart at most.
        report.check(yaml_msg is not None and rosmsg_check.equal(messages[0][2], yaml_msg, 1e-9),
                     bag, None, "the bag's JointTrajectory differs from the YAML's (> 1e-9)")


def check_scout(report, export, store):
    goal = next((f for f in export.files if f.endswith(".yaml") and not
                 f.endswith((".speed_limit.yaml", ".path.yaml"))), None)
    if not report.check(goal is not None, export.files, None, "no X.yaml (the Nav2 goal)"):
        return
    distro = export.options.get("ros_distro", "humble")
    # With a start pose the goal is in map: the route points through that pose (Humble's
    # navigator keeps goal poses in their frame); without one it is robot-relative.
    start = export.options.get("start_pose")
    frame = "map" if start else "base_link"
    x0, y0, yaw0 = start or (0.0, 0.0, 0.0)
    c, s_ = math.cos(yaw0), math.sin(yaw0)
    floor = [[x0 + c * p[0] - s_ * p[1], y0 + s_ * p[0] + c * p[1]] for p in export.floor]
    value, _ = load_yaml(report, goal, export)
    msg = strict(report, goal, store, rosmsg_check.NAV_GOAL_TYPE, value) if value else None
    if msg is not None:
        poses = msg.poses.poses if distro == "rolling" else msg.poses
        if distro == "rolling":
            check_header(report, goal, msg.poses.header, "poses.header", frame)
        report.check(msg.behavior_tree == "", goal, None, "behavior_tree is not ''")
        check_goal_poses(report, goal, poses, floor, (x0, y0), frame)
    base = goal[:-len(".yaml")]
    value, _ = load_yaml(report, base + ".speed_limit.yaml", export)
    limit = strict(report, base + ".speed_limit.yaml", store, "nav2_msgs/msg/SpeedLimit",
                   value) if value else None
    if limit is not None:
        report.check(limit.percentage is True and abs(limit.speed_limit - 100 * export.rho) < 1e-6,
                     base + ".speed_limit.yaml", None,
                     f"SpeedLimit must be percentage true, {100 * export.rho} (100*rho)")
    value, _ = load_yaml(report, base + ".path.yaml", export)
    path = strict(report, base + ".path.yaml", store, "nav_msgs/msg/Path", value) if value else None
    if path is not None:
        check_header(report, base + ".path.yaml", path.header, "header", frame)
        for i, pose in enumerate(path.poses):
            check_header(report, base + ".path.yaml", pose.header, f"poses[{i}].header", frame)
            check_quaternion(report, base + ".path.yaml", pose.pose.orientation, f"poses[{i}]")
        xy = np.array([[p.pose.position.x, p.pose.position.y] for p in path.poses]).reshape(-1, 2)
        for k, point in enumerate(floor, 1):
            gap = float(np.min(np.linalg.norm(xy - np.asarray(point), axis=1))) if len(xy) else 1e9
            report.check(gap <= 0.1, base + ".path.yaml", None,
                         f"the path passes {gap:.3f} m from route point {k} (> 0.1 m)")


def check_header(report, path, header, what, frame="base_link"):
    report.check(header.frame_id == frame, path, None, f"{what}.frame_id is not {frame}")
    report.check(header.stamp.sec == 0 and header.stamp.nanosec == 0, path, None,
                 f"{what}.stamp is not 0")


def check_quaternion(report, path, q, what):
    norm = math.sqrt(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2)
    report.check(abs(norm - 1) <= 1e-6, path, None, f"{what}: quaternion norm {norm:.9f} != 1")
    report.check(abs(q.x) <= 1e-9 and abs(q.y) <= 1e-9, path, None, f"{what}: not a yaw rotation")


def check_goal_poses(report, path, poses, floor, start, frame):
    report.check(len(poses) == len(floor), path, None,
                 f"{len(poses)} goal poses for {len(floor)} route points")
    previous = np.asarray(start, dtype=float)
    for i, (pose, point) in enumerate(zip(poses, floor)):
        check_header(report, path, pose.header, f"poses[{i}].header", frame)
        check_quaternion(report, path, pose.pose.orientation, f"poses[{i}]")
        p, point = pose.pose.position, np.asarray(point, dtype=float)
        report.check(abs(p.x - point[0]) <= 1e-6 and abs(p.y - point[1]) <= 1e-6 and p.z == 0,
                     path, None, f"poses[{i}] ({p.x}, {p.y}, {p.z}) is not route point {point.tolist()}")
        q = pose.pose.orientation
        yaw = 2 * math.atan2(q.z, q.w)
        arrival = math.atan2(point[1] - previous[1], point[0] - previous[0])
        gap = abs((yaw - arrival + math.pi) % (2 * math.pi) - math.pi)
        report.check(gap <= 1e-6, path, None,
                     f"poses[{i}] yaw {yaw:.6f} is not the direction of arrival {arrival:.6f}")
        previous = point
