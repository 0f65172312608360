"""Forward kinematics from a vendor URDF, written for the export checks alone.

Independent of orcestra: the URDF is read with xml.etree, the chain from a base link to a tip
link is walked joint by joint (origin xyz/rpy, then the joint's rotation about its axis), and
the pose is a 4x4 numpy matrix in metres.
"""

import math
import os
import xml.etree.ElementTree as ET

import numpy as np

# Model key (episode `model`) -> the vendor URDF, relative to ORCESTRA_VENDOR_ROBOTS.
VENDOR_URDF = {
    "ur3": "ur_description/urdf/ur3.urdf",
    "kr600_fortec": "kuka_fortec_support/urdf/kr600_r2830.urdf",
    "scout_v2": "scout_description/urdf/scout_v2.urdf",
    "g1": "g1_description/g1_29dof_rev_1_0.urdf",
}

# Model key -> (base link, tip link) of the arm chain the taught waypoints refer to.
ARM_CHAIN = {
    "ur3": ("base_link", "tool0"),
    "kr600_fortec": ("base_link", "tool0"),
}


class UrdfError(Exception):
    """A URDF that cannot be read or has no chain between the links asked for."""


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)


def rpy_matrix(roll, pitch, yaw):
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def axis_angle_matrix(axis, angle):
    """Rodrigues' rotation about a unit axis."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * (kx @ kx)


def transform(rotation, translation):
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def rotation_vector(rotation):
    """Axis-angle vector of a rotation matrix (angle in [0, pi]); accurate at small angles."""
    w = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                  rotation[1, 0] - rotation[0, 1]])
    sin_angle = float(np.linalg.norm(w)) / 2
    cos_angle = (float(np.trace(rotation)) - 1) / 2
    angle = math.atan2(sin_angle, cos_angle)
    if angle < 1e-15:
        return np.zeros(3)
    if angle < math.pi - 1e-6:
        return w / (2 * sin_angle) * angle
    # Near pi: the axis from the symmetric part.
    b = (rotation + np.eye(3)) / 2
    i = int(np.argmax(np.diag(b)))
    axis = b[:, i] / math.sqrt(max(b[i, i], 1e-300))
    if np.dot(axis, w) < 0:
        axis = -axis
    return axis / np.linalg.norm(axis) * angle


def rotvec_matrix(v):
    angle = float(np.linalg.norm(v))
    if angle < 1e-15:
        return np.eye(3)
    return axis_angle_matrix(np.asarray(v) / angle, angle)


class Joint:
    """One URDF joint: its name, type, parent/child links, origin, axis and limits."""

    def __init__(self, element):
        self.name = element.get("name")
        self.type = element.get("type")
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None:
            raise UrdfError(f"joint {self.name}: no parent or child")
        self.parent, self.child = parent.get("link"), child.get("link")
        origin = element.find("origin")
        xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
        rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        self.origin = transform(rpy_matrix(*rpy), xyz)
        axis = element.find("axis")
        self.axis = np.array([float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()])
        limit = element.find("limit")
        self.lower, self.upper = -math.inf, math.inf
        self.velocity = math.inf
        if limit is not None:
            if self.type != "continuous":
                self.lower = float(limit.get("lower", "-inf"))
                self.upper = float(limit.get("upper", "inf"))
            if limit.get("velocity") is not None:
                self.velocity = float(limit.get("velocity"))

    @property
    def actuated(self):
        return self.type in ("revolute", "continuous", "prismatic")

    def motion(self, value):
        if self.type in ("revolute", "continuous"):
            return transform(axis_angle_matrix(self.axis, value), [0, 0, 0])
        if self.type == "prismatic":
            return transform(np.eye(3), self.axis / np.linalg.norm(self.axis) * value)
        return np.eye(4)


class Urdf:
    """A parsed URDF: its joints by name and in file order."""

    def __init__(self, path):
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as e:
            raise UrdfError(f"{path}: {e}") from e
        self.path = path
        self.joints = [Joint(j) for j in root.findall("joint")]
        self.by_child = {j.child: j for j in self.joints}

    def actuated_joints(self):
        """Actuated joints in file order (the order orcestra's models use)."""
        return [j for j in self.joints if j.actuated]

    def chain(self, base, tip):
        """The joints from `base` down to `tip`."""
        joints, link = [], tip
        while link != base:
            joint = self.by_child.get(link)
            if joint is None:
                raise UrdfError(f"{self.path}: no chain from {base} to {tip}")
            joints.append(joint)
            link = joint.parent
        return Chain(list(reversed(joints)))


class Chain:
    """A serial chain; `fk(q)` takes one value per actuated joint, in chain order."""

    def __init__(self, joints):
        self.joints = joints
        self.actuated = [j for j in joints if j.actuated]

    @property
    def names(self):
        return [j.name for j in self.actuated]

    def fk(self, q):
        if len(q) != len(self.actuated):
            raise ValueError(f"{len(q)} joint values for {len(self.actuated)} joints")
        pose, values = np.eye(4), iter(q)
        for joint in self.joints:
            pose = pose @ joint.origin
            if joint.actuated:
                pose = pose @ joint.motion(float(next(values)))
        return pose


def vendor_root(manifest_value=None):
    root = manifest_value or os.environ.get("ORCESTRA_VENDOR_ROBOTS")
    if not root:
        raise UrdfError("no vendor robot folder (manifest vendor_robots or ORCESTRA_VENDOR_ROBOTS)")
    return root


def load_model(model, vendor):
    """The vendor URDF of an episode model key."""
    if not vendor:
        raise UrdfError("no vendor robot folder (manifest vendor_robots or ORCESTRA_VENDOR_ROBOTS)")
    rel = VENDOR_URDF.get(model)
    if rel is None:
        raise UrdfError(f"unknown model {model!r}")
    return Urdf(os.path.join(vendor, rel))


def arm_chain(model, vendor, tip=None):
    """The arm chain of `model` from its base link to `tip` (default: the TCP link)."""
    base, default_tip = ARM_CHAIN[model]
    return load_model(model, vendor).chain(base, tip or default_tip)
