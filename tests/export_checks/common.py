"""Shared pieces of the export checks: the report, the export context, text rules that hold for
every format (provenance block, number spelling, no wall-clock date) and the headline FK check.
"""

import hashlib
import json
import math
import os
import re

import numpy as np

import fk

FK_TOLERANCE_M = 1e-4


class Report:
    """Failures (file, line, what) and a count of the checks made."""

    def __init__(self):
        self.checked = 0
        self.failures = []
        self.notes = []

    def fail(self, file, line, what):
        self.failures.append({"file": str(file), "line": line, "what": what})

    def check(self, ok, file, line, what):
        """Counts one check; records `what` as a failure when `ok` is false."""
        self.checked += 1
        if not ok:
            self.fail(file, line, what)
        return ok

    def json(self):
        out = {"checked": self.checked, "failures": self.failures}
        if self.notes:
            out["notes"] = self.notes
        return out


class Export:
    """One manifest export entry with what the checks derive from it."""

    def __init__(self, entry, vendor):
        self.entry = entry
        self.episode_file = entry["episode_file"]
        with open(self.episode_file, "rb") as f:
            raw = f.read()
        self.sha256 = hashlib.sha256(raw).hexdigest()
        self.episode = json.loads(raw)
        self.name = self.episode["name"]
        self.model = entry.get("model") or self.episode["model"]
        self.format = entry["format"]
        self.style = entry.get("style") or None
        self.options = entry.get("options") or {}
        self.files = list(entry["files"])
        self.rho = float(entry.get("playback_rate", self.episode["playback_rate"]))
        self.vendor = vendor
        self.q0 = [float(v) for v in self.episode.get("q0", [])]
        waypoints = self.episode.get("waypoints", {})
        self.tcp = waypoints.get("tcp") or []
        self.floor = waypoints.get("floor") or []
        self._urdf = None
        self._chains = {}

    @property
    def urdf(self):
        if self._urdf is None:
            self._urdf = fk.load_model(self.model, self.vendor)
        return self._urdf

    def chain(self, tip=None):
        """The arm chain to `tip` (default tool0); its joint order is the export's."""
        if tip not in self._chains:
            self._chains[tip] = fk.arm_chain(self.model, self.vendor, tip)
        return self._chains[tip]

    def file_with(self, suffix):
        """The listed file whose name ends with `suffix` (None when none does)."""
        for f in self.files:
            if f.endswith(suffix):
                return f
        return None


# path -> bytes that replace the file's contents (the self-test's in-memory corruptions).
OVERRIDES = {}


def read_text(report, path):
    """The file's text, or None (a failure) when unreadable or not ASCII."""
    if path in OVERRIDES:
        data = OVERRIDES[path]
    else:
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            report.check(False, path, None, f"cannot read: {e}")
            return None
    bad = next((i for i, b in enumerate(data) if b > 127), None)
    if not report.check(bad is None, path, data[:bad].count(b"\n") + 1 if bad is not None else None,
                        "non-ASCII byte" + (f" 0x{data[bad]:02x}" if bad is not None else "")):
        return data.decode("latin-1")
    return data.decode("ascii")


PROVENANCE_SENTENCE = "generated from a simulation; first run at reduced speed"


def check_provenance(report, path, comments, export):
    """`comments`: the text of the provenance comment block (comment markers removed)."""
    text = "\n".join(comments)
    name = re.escape(export.name)
    rules = [
        (rf"(^|\s)episode\s+\"?{name}\"?(\s|,|\)|$)", f"`episode {export.name}`"),
        (rf"(^|\s)model\s+{re.escape(export.model)}(\s|,|\)|$)", f"`model {export.model}`"),
        (r"(^|\s)orcestra\s+\d+\.\d+\.\d+", "`orcestra <version>`"),
        (re.escape(PROVENANCE_SENTENCE), f"the sentence \"{PROVENANCE_SENTENCE}\""),
    ]
    for pattern, what in rules:
        report.check(re.search(pattern, text, re.M) is not None, path, None,
                     f"provenance block has no {what}")
    rate = re.search(r"playback rate\s+([0-9]+(?:\.[0-9]+)?)", text)
    if report.check(rate is not None, path, None, "provenance block has no `playback rate <rho>`"):
        report.check(abs(float(rate.group(1)) - export.rho) <= 5e-3, path, None,
                     f"provenance playback rate {rate.group(1)} != the episode's {export.rho}")
    sha = re.search(r"sha256\s+([0-9a-fA-F]{64})\b", text)
    if report.check(sha is not None, path, None, "provenance block has no `sha256 <64 hex>`"):
        report.check(sha.group(1).lower() == export.sha256, path, None,
                     f"provenance sha256 {sha.group(1)} != the episode file's {export.sha256}")


EXPONENT = re.compile(r"(?<![\w.$#])[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+(?![\w.])")
NEGATIVE_ZERO = re.compile(r"(?<![\w.$#])-0(\.0*)?(?![\w.])")
NOT_FINITE = re.compile(r"(?<![\w$#])\.?(nan|inf|infinity)(?![\w])", re.I)
DATE = re.compile(r"\d{4}-\d{2}-\d{2}(?:[T ]\d{2}:\d{2}(?::\d{2}(?:\.\d+)?)?Z?)?")


def check_numbers(report, path, lines, comment_marker):
    """Numbers in the non-comment part of each line: no exponent, no -0, no NaN/inf."""
    for lineno, line in enumerate(lines, 1):
        code = line.split(comment_marker, 1)[0] if comment_marker else line
        for pattern, what in ((EXPONENT, "a number with an exponent"),
                              (NEGATIVE_ZERO, "a negative zero"),
                              (NOT_FINITE, "NaN or inf")):
            m = pattern.search(code)
            report.check(m is None, path, lineno, f"{what}: `{m.group(0) if m else ''}`")


def check_no_wall_clock(report, path, text, export):
    created = export.episode.get("created", "")
    for m in DATE.finditer(text):
        stamp = m.group(0)
        ok = stamp == created or (len(stamp) == 10 and created.startswith(stamp))
        report.check(ok, path, text[:m.start()].count("\n") + 1,
                     f"date `{stamp}` is not the episode's created `{created}` (wall clock?)")


def check_joint_limits(report, path, line, joints, q, what="joint values"):
    """Each value within its URDF joint's [lower, upper] (1e-9 slack)."""
    for joint, value in zip(joints, q):
        report.check(joint.lower - 1e-9 <= value <= joint.upper + 1e-9, path, line,
                     f"{what}: {joint.name} = {value} outside [{joint.lower}, {joint.upper}]")


def check_waypoint_fk(report, path, line, export, number, q):
    """The headline check: FK(q) of taught waypoint `number` (1-based) lands on the episode's
    `waypoints.tcp[number-1].position` (base frame, tool0) within 1e-4 m."""
    if not report.check(1 <= number <= len(export.tcp), path, line,
                        f"waypoint {number}: the episode has {len(export.tcp)} taught waypoints"):
        return
    if export.episode.get("tool"):
        report.notes.append(f"{path}: the episode has a tool; FK to tool0 is not its TCP: skipped")
        return
    pose = export.chain().fk(q)
    target = np.asarray(export.tcp[number - 1]["position"], dtype=float)
    error = float(np.linalg.norm(pose[:3, 3] - target))
    report.check(error <= FK_TOLERANCE_M, path, line,
                 f"waypoint {number}: FK of the exported joints is {error * 1000:.4f} mm from the "
                 f"taught position {target.tolist()} (tolerance 0.1 mm)")
    orientation = export.tcp[number - 1].get("orientation")
    if orientation is not None:
        x, y, z, w = orientation
        taught = quaternion_matrix(x, y, z, w)
        angle = float(np.linalg.norm(fk.rotation_vector(taught.T @ pose[:3, :3])))
        report.check(angle <= 1e-3, path, line,
                     f"waypoint {number}: FK orientation {angle:.6f} rad from the taught one")


def quaternion_matrix(x, y, z, w):
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def check_waypoint_marks(report, path, marks, export):
    """Taught waypoints 1..N each marked exactly once, in order."""
    numbers = [n for n, _ in marks]
    expected = list(range(1, len(export.tcp or export.floor) + 1))
    report.check(numbers == expected, path, None,
                 f"waypoint marks {numbers} != the taught waypoints {expected}")


def exists(report, path):
    return report.check(os.path.exists(path), path, None, "the file is missing")
