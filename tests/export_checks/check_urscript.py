"""Checks of a URScript export (UR3): the port-30002 file and its pendant twin."""

import math
import re

import numpy as np
from robodk import robomath

import common
import fk
import urscript_grammar

PERIOD = {"cb3": 0.008, "e-series": 0.002}
WAYPOINT_COMMENT = re.compile(
    r"^  # waypoint (\d+): tool0 p\[([^\]]*)\]\s*$")
CALL = re.compile(r"^  ([A-Za-z_][A-Za-z0-9_]*)\((.*)\)\s*$")
MOTIONS = ("movej", "movel", "movep", "servoj", "speedj", "stopj", "stopl", "servoc")


def script_id(name):
    ident = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return "p" + ident if ident[:1].isdigit() else ident


def split_args(text):
    """Top-level comma split (brackets and strings respected)."""
    parts, depth, current, quote = [], 0, "", None
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(current.strip())
            current = ""
            continue
        current += ch
    if current.strip():
        parts.append(current.strip())
    return parts


def numbers(text):
    """The comma-separated numbers of `text`; [] when one is not a number."""
    try:
        return [float(v) for v in text.split(",")] if text.strip() else []
    except ValueError:
        return []


class Motion:
    """A motion call: its line, kind, joint list (if any), positional and keyword args."""

    def __init__(self, lineno, kind, args):
        self.line, self.kind = lineno, kind
        self.q, self.positional, self.kwargs = None, [], {}
        for arg in split_args(args):
            key, eq, value = arg.partition("=")
            if eq and re.fullmatch(r"[A-Za-z_]\w*", key.strip()):
                self.kwargs[key.strip()] = value.strip()
            elif arg.startswith("[") and self.q is None and not self.positional:
                self.q = numbers(arg[1:-1])
            else:
                self.positional.append(arg)

    def number(self, value):
        try:
            return float(value)
        except (TypeError, ValueError):
            return None


def check(report, export):
    port = next((f for f in export.files if f.endswith(".script")
                 and not f.endswith("_pendant.script")), None)
    pendant = export.file_with("_pendant.script")
    report.check(port is not None and pendant is not None, export.files, None,
                 "urscript export needs X.script and X_pendant.script")
    if port is None or not common.exists(report, port):
        return
    text = common.read_text(report, port)
    if text is None:
        return
    ident = script_id(export.name)
    check_port_rules(report, port, text, ident)
    try:
        urscript_grammar.parse(text)
        report.check(True, port, None, "")
    except urscript_grammar.ParseFailure as e:
        report.check(False, port, e.line, f"URScript does not parse: {e.message}")
    lines = text.split("\n")
    common.check_numbers(report, port, lines, "#")
    common.check_no_wall_clock(report, port, text, export)
    check_body(report, port, lines, export)
    if pendant and common.exists(report, pendant):
        ptext = common.read_text(report, pendant)
        if ptext is not None:
            report.check(ptext == text + f"{ident}()\n", pendant, None,
                         f"the pendant file is not the port file plus the line `{ident}()`")


def check_port_rules(report, path, text, ident):
    """Port 30002: `def` and `end` at column 0, all else indented by 2, LF, final newline."""
    report.check("\r" not in text, path, None, "carriage return (lines must end with \\n)")
    report.check(text.endswith("end\n"), path, None,
                 "the file does not end with `end` and a newline (text after end?)")
    lines = text.split("\n")[:-1] if text.endswith("\n") else text.split("\n")
    report.check(bool(lines) and lines[0] == f"def {ident}():", path, 1,
                 f"line 1 is not `def {ident}():` at column 0")
    report.check(bool(lines) and lines[-1] == "end", path, len(lines), "last line is not `end`")
    for lineno, line in enumerate(lines[1:-1], 2):
        report.check(line.startswith("  ") and line.strip() != "", path, lineno,
                     "not indented by 2 spaces (or blank)")
        report.check("\t" not in line, path, lineno, "tab character")


def parse_body(lines):
    """(comments before the first statement, motions, waypoint marks, other calls, orphan
    waypoint comments: those not immediately followed by a motion line)."""
    provenance, motions, marks, calls, orphans = [], [], [], [], []
    pending_mark, started = None, False
    for lineno, line in enumerate(lines, 1):
        stripped = line.strip()
        if lineno == 1 or not stripped or stripped == "end":
            continue
        if stripped.startswith("#"):
            if not started:
                provenance.append(stripped.lstrip("#").strip())
            if pending_mark:
                orphans.append(pending_mark[2])
                pending_mark = None
            m = WAYPOINT_COMMENT.match(line)
            if m:
                pending_mark = (int(m.group(1)), numbers(m.group(2)), lineno)
            elif stripped.startswith("# waypoint"):
                orphans.append(lineno)
            continue
        started = True
        m = CALL.match(line)
        if m and m.group(1) in MOTIONS:
            motion = Motion(lineno, m.group(1), m.group(2))
            motions.append(motion)
            if pending_mark:
                marks.append((pending_mark, motion))
        else:
            if m:
                calls.append((lineno, m.group(1), m.group(2)))
            if pending_mark:
                orphans.append(pending_mark[2])
        pending_mark = None
    return provenance, motions, marks, calls, orphans


def check_body(report, path, lines, export):
    provenance, motions, marks, calls, orphans = parse_body(lines)
    common.check_provenance(report, path, provenance, export)
    for lineno in orphans:
        report.check(False, path, lineno, "a `# waypoint N: tool0 p[...]` comment not "
                     "immediately before a motion line (or malformed)")
    chain = export.chain()
    joints = chain.actuated
    names = [c[1] for c in calls]
    report.check("set_payload" not in names, path, None, "set_payload overrides the installation")
    first_motion = motions[0].line if motions else len(lines)
    set_tcp = [c for c in calls if c[1] == "set_tcp" and c[0] < first_motion]
    arg = set_tcp[0][2].strip() if set_tcp else ""
    identity = arg.startswith("p[") and arg.endswith("]") and numbers(arg[2:-1]) == [0.0] * 6
    report.check(identity, path, set_tcp[0][0] if set_tcp else None,
                 "no identity set_tcp(p[0, 0, 0, 0, 0, 0]) before the first motion")
    textmsgs = [(c[0], c[2]) for c in calls if c[1] == "textmsg"]
    report.check(any(t == f'"orcestra: {export.name}, move to q0"' and ln < first_motion
                     for ln, t in textmsgs), path, None,
                 "no textmsg(\"orcestra: <name>, move to q0\") before the first motion")
    last_line = len(lines) - 2
    report.check(any(t == f'"orcestra: {export.name} done"' and ln == last_line
                     for ln, t in textmsgs), path, last_line,
                 "the line before `end` is not textmsg(\"orcestra: <name> done\")")
    if not report.check(len(motions) >= 2, path, None, "fewer than two motion lines"):
        return
    for motion in motions:
        if motion.kind in ("movej", "servoj"):
            if report.check(motion.q is not None and len(motion.q) == 6, path, motion.line,
                            f"{motion.kind} without a list of 6 joint values"):
                common.check_joint_limits(report, path, motion.line, joints, motion.q)
        else:
            report.check(motion.kind == "stopj", path, motion.line,
                         f"{motion.kind}: only movej/servoj/stopj are exported")
    check_q0_move(report, path, motions[0], export, joints)
    style = export.style or "dense"
    if style == "dense":
        check_dense(report, path, motions, export, joints)
    else:
        check_waypoints(report, path, motions, export, chain)
    check_marks(report, path, marks, export, chain)


def check_q0_move(report, path, motion, export, joints):
    line = motion.line
    if not report.check(motion.kind == "movej" and motion.q is not None, path, line,
                        "the first motion is not movej to q0"):
        return
    error = max(abs(a - b) for a, b in zip(motion.q, export.q0)) if len(motion.q) == 6 else 1
    report.check(error <= 1e-6, path, line, f"the first movej is not q0 (off by {error:.2e} rad)")
    v = motion.number(motion.kwargs.get("v"))
    a = motion.number(motion.kwargs.get("a"))
    r = motion.number(motion.kwargs.get("r"))
    slow = 0.25 * export.rho * min(j.velocity for j in joints)
    report.check(v is not None and abs(v - slow) <= 1e-3, path, line,
                 f"move to q0: v={v} is not 0.25*rho*min v_max = {slow:.6f}")
    report.check(a is not None and v is not None and abs(a - 2 * v) <= 1e-3, path, line,
                 f"move to q0: a={a} is not 2*v")
    report.check(r == 0, path, line, "move to q0: r is not 0")


def check_dense(report, path, motions, export, joints):
    series = export.options.get("ur_series", "cb3")
    dt = PERIOD.get(series)
    if not report.check(dt is not None, path, None, f"unknown ur_series {series!r}"):
        return
    servos = motions[1:-1]
    report.check(motions[-1].kind == "stopj", path, motions[-1].line,
                 "dense: the last motion line is not stopj(a)")
    stop_a = motions[-1].number(motions[-1].positional[0]) if motions[-1].positional else None
    report.check(stop_a is not None and stop_a > 0, path, motions[-1].line,
                 "stopj needs a positive deceleration")
    previous = motions[0].q
    limits = [export.rho * j.velocity * dt * 1.01 + 1e-9 for j in joints]
    for motion in servos:
        if not report.check(motion.kind == "servoj" and motion.q and len(motion.q) == 6,
                            path, motion.line, "dense: a motion line that is not servoj([6])"):
            continue
        args = [motion.number(p) for p in motion.positional]
        if not report.check(len(args) == 5 and None not in args and not motion.kwargs, path,
                            motion.line, "servoj needs (q, a, v, t, lookahead_time, gain)"):
            continue
        a, v, t, lookahead, gain = args
        report.check(a == 0 and v == 0, path, motion.line, "servoj a and v are not 0")
        report.check(abs(t - dt) <= 1e-12, path, motion.line, f"servoj t={t} != {dt} ({series})")
        report.check(0.03 <= lookahead <= 0.2, path, motion.line,
                     f"servoj lookahead_time {lookahead} outside [0.03, 0.2]")
        report.check(100 <= gain <= 2000, path, motion.line, f"servoj gain {gain} outside [100, 2000]")
        if previous is not None and len(previous) == 6:
            for j, (p, q, limit) in enumerate(zip(previous, motion.q, limits)):
                report.check(abs(q - p) <= limit, path, motion.line,
                             f"servoj step of {joints[j].name} {abs(q - p):.6f} rad > "
                             f"rho*v_max*dt*1.01 = {limit:.6f}")
        previous = motion.q


def check_waypoints(report, path, motions, export, chain):
    moves = motions
    report.check(all(m.kind == "movej" for m in moves), path, None,
                 "waypoints style: every motion line must be movej")
    report.check(len(moves) == len(export.tcp) + 1, path, None,
                 f"waypoints style: {len(moves) - 1} movej after q0 for {len(export.tcp)} waypoints")
    if any(m.q is None or len(m.q) != 6 for m in moves):
        return
    points = [chain.fk(m.q)[:3, 3] for m in moves]
    radii = [m.number(m.kwargs.get("r")) for m in moves]
    cap = export.options.get("blend_radius")
    vmax = max(j.velocity for j in chain.actuated)
    for i, (m, r) in enumerate(zip(moves, radii)):
        if not report.check(r is not None and r >= 0, path, m.line, "movej without r >= 0"):
            continue
        if i in (0, 1, len(moves) - 1):
            # The move to q0 and the first and last taught waypoints stop exactly.
            report.check(r == 0, path, m.line, "blend on the move to q0 or the first or last "
                         "taught waypoint (r must be 0)")
            continue
        before = float(np.linalg.norm(points[i] - points[i - 1]))
        after = float(np.linalg.norm(points[i + 1] - points[i]))
        report.check(r <= 0.4 * before + 1e-6 and r <= 0.4 * after + 1e-6, path, m.line,
                     f"r={r} > 0.4 of a neighbouring segment ({before:.6f}, {after:.6f} m)")
        if cap is not None:
            report.check(r <= float(cap) + 1e-9, path, m.line, f"r={r} > --blend-radius {cap}")
        nxt = radii[i + 1] or 0.0
        report.check(r + nxt < after or (r == 0 and nxt == 0), path, m.line,
                     f"blends overlap: r={r} + next r={nxt} >= segment {after:.6f} m")
    for m in moves:
        v = m.number(m.kwargs.get("v"))
        report.check(v is not None and 0 < v <= export.rho * vmax + 1e-6, path, m.line,
                     f"movej v={v} not in (0, rho*v_max]")
    last = moves[-1]
    report.check(radii[-1] == 0, path, last.line, "the last movej does not have r=0")


def check_marks(report, path, marks, export, chain):
    common.check_waypoint_marks(report, path, [(m[0][0], m[1]) for m in marks], export)
    world_rz = fk.transform(fk.rot_z(math.pi), [0, 0, 0])
    for (number, values, comment_line), motion in marks:
        if motion.q is None or len(motion.q) != 6:
            continue
        common.check_waypoint_fk(report, path, motion.line, export, number, motion.q)
        if not report.check(len(values) == 6, path, comment_line, "waypoint p[] needs 6 numbers"):
            continue
        pose = world_rz @ chain.fk(motion.q)
        pose_mm = pose.copy()
        pose_mm[:3, 3] *= 1000.0
        oracle = robomath.Pose_2_UR(robomath.Mat(pose_mm.tolist()))
        position_error = max(abs(values[k] * 1000.0 - oracle[k]) for k in range(3))
        report.check(position_error <= 1e-3, path, comment_line,
                     f"waypoint {number}: p[] position is {position_error:.6f} mm off robodk "
                     f"Pose_2_UR of Rz(pi)*FK ({[round(o / 1000, 6) for o in oracle[:3]]} m)")
        rotation_error = max(abs(values[k] - oracle[k]) for k in range(3, 6))
        if rotation_error > 1e-5:
            # At 180 degrees +v and -v are the same rotation: compare the rotations then.
            same = np.abs(fk.rotvec_matrix(values[3:]) - fk.rotvec_matrix(oracle[3:])).max()
            angle = float(np.linalg.norm(oracle[3:]))
            rotation_error = same if abs(angle - math.pi) < 1e-4 else rotation_error
        report.check(rotation_error <= 1e-5, path, comment_line,
                     f"waypoint {number}: p[] rotation vector {values[3:]} != robodk "
                     f"Pose_2_UR {[round(o, 6) for o in oracle[3:]]}")
