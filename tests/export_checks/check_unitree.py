"""Checks of a Unitree G1 export: the rosbag2 (mcap) of unitree_hg/msg/LowCmd on /arm_sdk."""

import os

import numpy as np

import check_ros2
import common
import rosmsg_check

LOWCMD = "unitree_hg/msg/LowCmd"
TOPIC = "/arm_sdk"
PERIOD_NS = 20_000_000
COMMANDED = range(12, 29)   # waist yaw/roll/pitch + both arms
WAIST = range(12, 15)
WEIGHT = 29                 # NOT_USED_JOINT: its q is the arm_sdk blend weight
WEIGHT_STEP = 0.02          # a 1 s ramp at 50 Hz
KP, KD = 60.0, 1.5


def bag_folder(export):
    for f in export.files:
        if os.path.isdir(f):
            return f
        if os.path.basename(f) == "metadata.yaml" or f.endswith(".mcap"):
            return os.path.dirname(f)
    return None


def check(report, export):
    bag = bag_folder(export)
    if not report.check(bag is not None and os.path.isdir(bag), export.files, None,
                        "the unitree export is a rosbag2 folder"):
        return
    info = check_ros2.bag_metadata(report, bag)
    if info is None:
        return
    stem = os.path.basename(os.path.normpath(bag))
    files = info.get("relative_file_paths") or []
    report.check(files == [f"{stem}_0.mcap"], bag, None, f"bag files {files} != [{stem}_0.mcap]")
    store = rosmsg_check.typestore_for("humble")
    messages, connections = check_ros2.read_bag(report, bag, store, LOWCMD)
    ok = report.check(len(connections) == 1 and connections[0].topic == TOPIC
                      and connections[0].msgtype == LOWCMD, bag, None,
                      f"the bag must hold one connection {TOPIC} of {LOWCMD}")
    if ok:
        msgdef = getattr(connections[0].msgdef, "data", connections[0].msgdef) or ""
        report.check("MotorCmd[35] motor_cmd" in msgdef and "float32 kd" in msgdef, bag, None,
                     "the mcap schema record lacks the unitree_hg .msg definitions")
    if not report.check(len(messages) >= 2, bag, None, f"{len(messages)} messages"):
        return
    stamps = [t for _, t, _ in messages]
    steps = set(np.diff(stamps).tolist())
    report.check(steps == {PERIOD_NS}, bag, None, f"message spacing {sorted(steps)[:5]} ns != 20 ms")
    problems = {}
    for i, (_, _, msg) in enumerate(messages):
        for what in message_problems(msg, export):
            problems.setdefault(what, []).append(i)
    report.checked += len(messages)
    for what, where in problems.items():
        report.fail(bag, None, f"{what} (messages {where[0]}..{where[-1]}, {len(where)} of "
                               f"{len(messages)})")
    check_series(report, bag, [m for _, _, m in messages], export)


def message_problems(msg, export):
    """What is wrong with one LowCmd (texts without the message index, to aggregate them)."""
    out = []
    if len(msg.motor_cmd) != 35:
        return [f"{len(msg.motor_cmd)} motors, not 35"]
    if msg.crc != 0:
        out.append("crc is not 0")
    joints = export.urdf.actuated_joints()
    for k, motor in enumerate(msg.motor_cmd):
        if k in COMMANDED:
            if not (motor.mode == 1 and motor.kp == KP and motor.kd == KD):
                out.append(f"motor {k}: not mode 1, kp 60, kd 1.5")
            limit = export.rho * joints[k].velocity * 1.01 + 1e-4 if k < len(joints) else 0.0
            if not abs(motor.dq) <= limit:
                out.append(f"motor {k}: dq above rho*v_max")
            if not np.isfinite(motor.tau):
                out.append(f"motor {k}: tau not finite")
        elif not (motor.mode == 0 and (motor.q == 0 or k == WEIGHT) and motor.dq == 0
                  and motor.tau == 0 and motor.kp == 0 and motor.kd == 0):
            out.append(f"motor {k}: an uncommanded motor is not mode 0 and zero")
    return out


def check_series(report, bag, messages, export):
    joints = export.urdf.actuated_joints()
    if not report.check(len(joints) == 29 and len(export.q0) == 29, bag, None,
                        "G1: 29 URDF joints and a 29-value q0 expected"):
        return
    q = np.array([[m.motor_cmd[k].q for k in COMMANDED] for m in messages], dtype=float)
    for row, values in enumerate(q):
        common.check_joint_limits(report, bag, None, joints[12:29], values, f"message {row}")
    waist = q[:, :3]
    report.check(bool(np.all(np.abs(waist - np.asarray(export.q0[12:15])) <= 1e-6)), bag, None,
                 "the waist (motors 12-14) is not held at q0")
    vmax = np.array([export.rho * j.velocity for j in joints[12:29]])
    speed = np.abs(np.diff(q, axis=0)) / (PERIOD_NS * 1e-9)
    worst = int(np.argmax((speed - vmax * 1.01).max(axis=1))) if len(speed) else 0
    report.check(bool(np.all(speed <= vmax * 1.01 + 1e-4)), bag, None,
                 f"joint speed above rho*v_max at message {worst + 1}")
    report.check(bool(np.all(np.abs(q[0] - np.asarray(export.q0[12:29])) <= 1e-6)), bag, None,
                 "the first message does not command q0")
    weight = np.array([m.motor_cmd[WEIGHT].q for m in messages], dtype=float)
    report.check(bool(np.all((weight >= 0) & (weight <= 1))), bag, None, "weight outside [0, 1]")
    report.check(weight[0] == 0 and weight[-1] == 0, bag, None, "the weight does not start and end at 0")
    report.check(bool(np.any(weight == 1)), bag, None, "the weight never reaches 1")
    dw = np.abs(np.diff(weight))
    report.check(bool(np.all(dw <= WEIGHT_STEP + 1e-6)), bag, None,
                 f"weight step {dw.max():.4f} per 20 ms > {WEIGHT_STEP} (a 1 s ramp)")
    moving = np.any(np.abs(np.diff(q, axis=0)) > 1e-6, axis=1)
    report.check(bool(np.all(weight[1:][moving] == 1)), bag, None,
                 "the arms move while the weight is below 1")
