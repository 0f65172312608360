"""Checks of a CSV export: joint samples (arms, G1) or the predicted base route (Scout)."""

import re

import numpy as np

import common

SIX = re.compile(r"-?\d+\.\d{6}")


def check(report, export):
    path = export.file_with(".csv")
    if not report.check(path is not None, export.files, None, "no .csv file") or \
            not common.exists(report, path):
        return
    text = common.read_text(report, path)
    if text is None:
        return
    report.check(text.endswith("\n") and "\r" not in text, path, None, "lines must end with \\n")
    lines = text.rstrip("\n").split("\n")
    comments = []
    while lines and lines[0].startswith("#"):
        comments.append(lines.pop(0)[1:].strip())
    offset = len(comments) + 1
    common.check_provenance(report, path, comments, export)
    common.check_no_wall_clock(report, path, text, export)
    if not report.check(bool(lines), path, None, "no header line"):
        return
    header, rows = lines[0].split(","), [line.split(",") for line in lines[1:]]
    common.check_numbers(report, path, lines, None)
    if export.model == "scout_v2":
        expected = ["time_s", "x_m", "y_m", "yaw_rad", "waypoint"]
    else:
        joints = (export.chain().actuated if export.model in ("ur3", "kr600_fortec")
                  else export.urdf.actuated_joints())
        names = [j.name for j in joints]
        expected = (["time_s"] + [f"{n}_pos" for n in names] + [f"{n}_vel" for n in names]
                    + [f"{n}_acc" for n in names] + ["waypoint"])
    if not report.check(header == expected, path, offset, f"header {header} != {expected}"):
        return
    table, marks = [], []
    for lineno, row in enumerate(rows, offset + 1):
        if not report.check(len(row) == len(header), path, lineno,
                            f"{len(row)} fields for {len(header)} columns"):
            return
        ok = all(SIX.fullmatch(v) for v in row[:-1])
        report.check(ok, path, lineno, "a value that is not a number with 6 decimals")
        if not ok:
            return
        table.append([float(v) for v in row[:-1]])
        mark = row[-1]
        if mark:
            if report.check(re.fullmatch(r"[1-9]\d*", mark) is not None, path, lineno,
                            f"waypoint `{mark}` is not a positive integer"):
                marks.append((int(mark), lineno, len(table) - 1))
    if not report.check(len(table) >= 2, path, None, "fewer than two rows"):
        return
    data = np.array(table)
    times = data[:, 0]
    report.check(times[0] == 0, path, offset + 1, "time does not start at 0")
    bad = np.nonzero(np.diff(times) <= 0)[0]
    report.check(len(bad) == 0, path, offset + 2 + (int(bad[0]) if len(bad) else 0),
                 "time is not strictly increasing")
    common.check_waypoint_marks(report, path, [(k, None) for k, _, _ in marks], export)
    if export.model == "scout_v2":
        check_route(report, path, data, marks, export)
    else:
        check_joints(report, path, data, marks, export, joints, offset)


def check_joints(report, path, data, marks, export, joints, offset):
    n = len(joints)
    q, v, a = data[:, 1:1 + n], data[:, 1 + n:1 + 2 * n], data[:, 1 + 2 * n:1 + 3 * n]
    vmax = np.array([export.rho * j.velocity for j in joints])
    report.check(bool(np.all(np.abs(q[0] - np.asarray(export.q0)) <= 1e-6)), path, offset + 1,
                 "the first row is not q0")
    for row in range(len(q)):
        common.check_joint_limits(report, path, offset + 1 + row, joints, q[row])
    fast = np.nonzero(np.any(np.abs(v) > vmax * 1.01 + 1e-6, axis=1))[0]
    report.check(len(fast) == 0, path, offset + 1 + (int(fast[0]) if len(fast) else 0),
                 "a velocity above rho*v_max")
    dt = np.diff(data[:, 0])[:, None]
    chord = np.abs(np.diff(q, axis=0)) / np.where(dt > 0, dt, np.inf)
    slow = np.nonzero(np.any(chord > vmax * 1.01 + 2e-6 / np.where(dt > 0, dt, 1), axis=1))[0]
    report.check(len(slow) == 0, path, offset + 2 + (int(slow[0]) if len(slow) else 0),
                 "a joint chord speed above rho*v_max")
    report.check(not np.any(v[-1]), path, offset + len(q), "the last row is not at rest "
                 "(velocity 0)")
    report.check(a.shape == v.shape, path, None, "acceleration columns missing")
    if export.model in ("ur3", "kr600_fortec"):
        for number, lineno, index in marks:
            common.check_waypoint_fk(report, path, lineno, export, number, list(q[index]))


def check_route(report, path, data, marks, export):
    report.check(bool(np.all(np.abs(data[:, 3]) <= np.pi + 1e-6)), path, None,
                 "yaw_rad outside [-pi, pi]")
    for number, lineno, index in marks:
        if 1 <= number <= len(export.floor):
            gap = float(np.linalg.norm(data[index, 1:3] - np.asarray(export.floor[number - 1])))
            report.check(gap <= 0.1, path, lineno,
                         f"route point {number}: the predicted base is {gap:.3f} m away (> 0.1 m)")
