"""ROS 2 messages from YAML, strictly, with rosbags: build, CDR round trip, JTC rules.

`build(typestore, typename, value)` walks `typestore.fielddefs` and refuses what `ros2 topic
pub` would silently fix or misread: unknown or missing fields, a wrong Python type (a string
for a float, a float for an int, a bool for a number), integers out of range, fixed arrays
of the wrong length, bounded sequences too long, non-finite floats.
"""

import math

import numpy as np
from rosbags.typesys import Stores, get_typestore, get_types_from_msg
from rosbags.typesys.base import Nodetype

# Message definitions that the ROS2_HUMBLE store lacks, as .msg text per distro.
NAV2_MSGS = {
    "nav2_msgs/msg/SpeedLimit": "std_msgs/Header header\nbool percentage\nfloat64 speed_limit\n",
    "nav2_msgs/msg/PoseStampedArray": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
}
NAV2_GOAL = {
    "humble": "geometry_msgs/PoseStamped[] poses\nstring behavior_tree\n",
    "jazzy": "geometry_msgs/PoseStamped[] poses\nstring behavior_tree\n",
    "rolling": "nav2_msgs/PoseStampedArray poses\nstring behavior_tree\n",
}
UNITREE_HG = {
    "unitree_hg/msg/MotorCmd": "uint8 mode\nfloat32 q\nfloat32 dq\nfloat32 tau\nfloat32 kp\n"
                               "float32 kd\nuint32 reserve\n",
    "unitree_hg/msg/LowCmd": "uint8 mode_pr\nuint8 mode_machine\nMotorCmd[35] motor_cmd\n"
                             "uint32[4] reserve\nuint32 crc\n",
}
NAV_GOAL_TYPE = "nav2_msgs/action/NavigateThroughPoses_Goal"

INT_RANGES = {
    "int8": (-2**7, 2**7 - 1), "uint8": (0, 2**8 - 1), "byte": (0, 255), "char": (0, 255),
    "octet": (0, 255), "int16": (-2**15, 2**15 - 1), "uint16": (0, 2**16 - 1),
    "int32": (-2**31, 2**31 - 1), "uint32": (0, 2**32 - 1),
    "int64": (-2**63, 2**63 - 1), "uint64": (0, 2**64 - 1),
}
FLOATS = {"float32": np.float32, "float64": np.float64}
NUMPY_INTS = {"int8": np.int8, "uint8": np.uint8, "byte": np.uint8, "char": np.uint8,
              "octet": np.uint8, "int16": np.int16, "uint16": np.uint16, "int32": np.int32,
              "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64}


class MessageError(Exception):
    """A YAML value that is not a valid message; `path` names the field."""

    def __init__(self, path, message):
        super().__init__(f"{path or '<message>'}: {message}")
        self.path = path


def typestore_for(distro="humble"):
    """The Humble store (its messages are the same in Jazzy and Rolling for what we export)
    with nav2_msgs (the distro's NavigateThroughPoses goal) and unitree_hg registered."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    types = {}
    for name, text in {**NAV2_MSGS, **UNITREE_HG}.items():
        types.update(get_types_from_msg(text, name))
    types.update(get_types_from_msg(NAV2_GOAL[distro], NAV_GOAL_TYPE))
    store.register(types)
    return store


def _base(kind, value, path):
    if kind == "bool":
        if not isinstance(value, bool):
            raise MessageError(path, f"bool expected, got {value!r}")
        return value
    if kind == "string":
        if not isinstance(value, str):
            raise MessageError(path, f"string expected, got {value!r}")
        return value
    if kind in FLOATS:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise MessageError(path, f"{kind} expected, got {value!r}")
        if not math.isfinite(float(value)):
            raise MessageError(path, f"non-finite {kind} {value!r}")
        if kind == "float32" and abs(float(value)) > 3.4028234e38:
            raise MessageError(path, f"{value!r} overflows float32")
        return float(value)
    if kind in INT_RANGES:
        if isinstance(value, bool) or not isinstance(value, int):
            raise MessageError(path, f"{kind} expected, got {value!r}")
        lo, hi = INT_RANGES[kind]
        if not lo <= value <= hi:
            raise MessageError(path, f"{value} outside the {kind} range [{lo}, {hi}]")
        return value
    raise MessageError(path, f"unsupported base type {kind}")


def _field(store, desc, value, path):
    nodetype, detail = desc
    if nodetype == Nodetype.BASE:
        return _base(detail[0], value, path)
    if nodetype == Nodetype.NAME:
        return build(store, detail, value, path)
    if nodetype in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        sub, length = detail
        if not isinstance(value, list):
            raise MessageError(path, f"list expected, got {value!r}")
        if nodetype == Nodetype.ARRAY and len(value) != length:
            raise MessageError(path, f"fixed array needs {length} items, got {len(value)}")
        if nodetype == Nodetype.SEQUENCE and length and len(value) > length:
            raise MessageError(path, f"bounded sequence of at most {length}, got {len(value)}")
        items = [_field(store, sub, v, f"{path}[{i}]") for i, v in enumerate(value)]
        if sub[0] == Nodetype.BASE and sub[1][0] in FLOATS:
            return np.array(items, dtype=FLOATS[sub[1][0]])
        if sub[0] == Nodetype.BASE and sub[1][0] in NUMPY_INTS:
            return np.array(items, dtype=NUMPY_INTS[sub[1][0]])
        return items
    raise MessageError(path, f"unsupported field kind {nodetype}")


def build(store, typename, value, path=""):
    """The message `typename` from a YAML value, strictly (see the module doc)."""
    if typename not in store.fielddefs:
        raise MessageError(path, f"unknown message type {typename}")
    if not isinstance(value, dict):
        raise MessageError(path, f"{typename} needs a mapping, got {value!r}")
    _, fields = store.fielddefs[typename]
    names = [name for name, _ in fields]
    unknown = sorted(set(value) - set(names))
    if unknown:
        raise MessageError(path, f"unknown field(s) {unknown} for {typename}")
    missing = [n for n in names if n not in value]
    if missing:
        raise MessageError(path, f"missing field(s) {missing} of {typename}")
    kwargs = {name: _field(store, desc, value[name], f"{path}.{name}" if path else name)
              for name, desc in fields}
    return store.types[typename](**kwargs)


def equal(a, b, tol=0.0):
    """Deep equality of two rosbags messages (numpy arrays element-wise); floats may differ
    by `tol` (a YAML written with 9 decimals against full-precision CDR: 5e-10)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        if tol and a.dtype.kind == "f":
            return bool(np.all(np.abs(a - b) <= tol))
        return np.array_equal(a, b)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(
            equal(x, y, tol) for x, y in zip(a, b))
    if hasattr(a, "__dataclass_fields__"):
        return type(a) is type(b) and all(
            equal(getattr(a, f), getattr(b, f), tol) for f in a.__dataclass_fields__)
    if tol and isinstance(a, float) and isinstance(b, float):
        return abs(a - b) <= tol
    return a == b


def round_trip(store, typename, value):
    """Builds, serialises to CDR and back; returns (message, CDR bytes). Raises MessageError
    when the message does not survive the trip unchanged."""
    message = build(store, typename, value)
    data = store.serialize_cdr(message, typename)
    back = store.deserialize_cdr(data, typename)
    if not equal(message, back):
        raise MessageError("", f"{typename} changed in the CDR round trip")
    return message, bytes(data)


def duration_s(d):
    return d.sec + d.nanosec * 1e-9


def joint_trajectory_problems(msg, joint_names, allow_moving_end=False):
    """The JTC `validate_trajectory_msg` rules a JointTrajectory must pass, as messages."""
    problems = []
    if list(msg.joint_names) != list(joint_names):
        problems.append(f"joint_names {list(msg.joint_names)} != the driver's {list(joint_names)}")
    if msg.header.stamp.sec != 0 or msg.header.stamp.nanosec != 0:
        problems.append("header.stamp is not 0 (start on receipt)")
    if not msg.points:
        problems.append("no points")
    n = len(joint_names)
    previous = None
    for i, point in enumerate(msg.points):
        for field in ("positions", "velocities", "accelerations"):
            size = len(getattr(point, field))
            if size not in (0, n):
                problems.append(f"point {i}: {field} has {size} values, not {n} or 0")
        if len(point.positions) != n:
            problems.append(f"point {i}: positions has {len(point.positions)} values, not {n}")
        if len(point.effort) != 0:
            problems.append(f"point {i}: effort is not empty (position-controlled arm)")
        if point.time_from_start.nanosec >= 1_000_000_000:
            problems.append(f"point {i}: time_from_start.nanosec >= 1e9")
        t = duration_s(point.time_from_start)
        if previous is not None and i > 0 and not t > previous:
            problems.append(f"point {i}: time_from_start {t:.9f} s not after {previous:.9f} s")
        previous = t
    if msg.points and not allow_moving_end:
        last = msg.points[-1]
        if len(last.velocities) != n or np.any(np.asarray(last.velocities) != 0):
            problems.append("the last point's velocities are not all 0")
    return problems
