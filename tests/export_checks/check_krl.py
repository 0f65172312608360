"""Checks of a KRL export (KR 600): the .src program and its .dat data list."""

import math
import os
import re

import numpy as np
from robodk import robomath

import common
import fk
import krl_grammar

HEADER = ["&ACCESS RVP", "&REL 1", r"&PARAM TEMPLATE = C:\KRC\Roboter\Template\vorgabe",
          "&PARAM EDITMASK = *"]
INI = [";FOLD INI", "GLOBAL INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )",
       "INTERRUPT ON 3", "BAS (#INITMOV,0 )", ";ENDFOLD (INI)"]
KEYWORDS = {"DEF", "END", "DEFDAT", "ENDDAT", "PTP", "LIN", "CIRC", "IF", "THEN", "ELSE",
            "ENDIF", "WHILE", "ENDWHILE", "LOOP", "ENDLOOP", "FOR", "TO", "ENDFOR", "DECL",
            "GLOBAL", "INT", "REAL", "BOOL", "CHAR", "WAIT", "HALT", "RETURN", "EXIT", "SWITCH",
            "CASE", "DEFAULT", "ENDSWITCH", "INTERRUPT", "TRIGGER", "REPEAT", "UNTIL", "GOTO",
            "STRUC", "ENUM", "SIGNAL", "CONST", "PUBLIC", "EXT", "DEFFCT", "ENDFCT", "AND",
            "OR", "NOT", "EXOR"}
NUM = r"-?\d+\.\d+"
PTP_LINE = re.compile(r"^PTP (\w+)( C_PTP)?(?: ;(.*))?$")
FLANGE = re.compile(
    rf"taught waypoint (\d+)\b.*flange \{{X ({NUM}),Y ({NUM}),Z ({NUM}),A ({NUM}),B ({NUM}),C ({NUM})\}}")
DECL_E6AXIS = re.compile(r"^DECL E6AXIS (\w+)=\{(.*)\}$")
DAT_ITEM = re.compile(r"^(A[1-6]|E[1-6]) (-?\d+\.\d+)$")


def check(report, export):
    src, dat = export.file_with(".src"), export.file_with(".dat")
    if not report.check(src is not None and dat is not None, export.files, None,
                        "krl export needs X.src and X.dat"):
        return
    if not (common.exists(report, src) and common.exists(report, dat)):
        return
    stem = os.path.splitext(os.path.basename(src))[0]
    report.check(stem == os.path.splitext(os.path.basename(dat))[0], dat, None,
                 ".src and .dat stems differ")
    report.check(len(stem) <= 24 and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", stem) is not None
                 and stem.upper() not in KEYWORDS, src, None,
                 f"file stem {stem!r} is not a legal KRL name (<= 24 chars, no keyword)")
    src_lines = read_krl(report, src, "src", export)
    dat_lines = read_krl(report, dat, "dat", export)
    if src_lines is None or dat_lines is None:
        return
    points = check_dat(report, dat, dat_lines, stem, export)
    check_src(report, src, src_lines, stem, export, points)


def read_krl(report, path, kind, export):
    """The file's lines (CRLF split) after the text rules and the grammar; None if unreadable."""
    text = common.read_text(report, path)
    if text is None:
        return None
    report.check(text.endswith("\r\n"), path, None, "the file does not end with CRLF")
    body = text[:-2] if text.endswith("\r\n") else text
    lines = body.split("\r\n")
    for lineno, line in enumerate(lines, 1):
        report.check("\n" not in line and "\r" not in line, path, lineno, "a line not ended by CRLF")
        report.check("\t" not in line, path, lineno, "tab character")
        report.check(not line.startswith(" "), path, lineno, "indented line")
        report.check(line == line.rstrip(), path, lineno, "trailing whitespace")
    common.check_numbers(report, path, lines, ";")
    common.check_no_wall_clock(report, path, text, export)
    try:
        krl_grammar.parse(text, kind)
        report.check(True, path, None, "")
    except krl_grammar.ParseFailure as e:
        report.check(False, path, e.line, f"KRL .{kind} does not parse: {e.message}")
    report.check(lines[:len(HEADER)] == HEADER or [l for l in lines if l.startswith("&")
                 and not l.startswith("&COMMENT")] == HEADER, path, 1,
                 f"header lines are not {HEADER}")
    return lines


def leading_comments(lines, start):
    out = []
    for line in lines[start:]:
        if not line.startswith(";"):
            break
        out.append(line[1:].strip())
    return out


def check_dat(report, path, lines, stem, export):
    """Returns {point name: (line, [A1..A6 deg])}."""
    defdat = next((i for i, l in enumerate(lines) if l.upper().startswith("DEFDAT")), None)
    if not report.check(defdat is not None and lines[defdat] == f"DEFDAT {stem}", path,
                        defdat + 1 if defdat is not None else None,
                        f"no `DEFDAT {stem}` (DEFDAT name = file stem)"):
        return {}
    common.check_provenance(report, path, leading_comments(lines, defdat + 1), export)
    report.check(lines[-1] == "ENDDAT", path, len(lines), "the last line is not ENDDAT")
    points = {}
    for lineno, line in enumerate(lines[defdat + 1:-1], defdat + 2):
        if line.startswith(";") or not line:
            continue
        m = DECL_E6AXIS.match(line)
        if not report.check(m is not None, path, lineno, "not a `DECL E6AXIS Xn={...}` line"):
            continue
        name, items = m.group(1), m.group(2).split(",")
        values = {}
        for item in items:
            im = DAT_ITEM.match(item)
            if report.check(im is not None, path, lineno, f"malformed E6AXIS item `{item}`"):
                values[im.group(1)] = im.group(2)
        names = [f"A{i}" for i in range(1, 7)] + [f"E{i}" for i in range(1, 7)]
        if not report.check(list(values) == names, path, lineno,
                            f"{name}: items {list(values)} are not A1..A6, E1..E6 in order"):
            continue
        report.check(all(re.fullmatch(r"-?\d+\.\d{4}", values[a]) for a in names[:6]), path,
                     lineno, f"{name}: A1..A6 need 4 decimals (deg)")
        report.check(all(float(values[e]) == 0 for e in names[6:]), path, lineno,
                     f"{name}: E1..E6 are not 0")
        degrees = [float(values[a]) for a in names[:6]]
        report.check(name not in points, path, lineno, f"{name} declared twice")
        points[name] = (lineno, degrees)
        common.check_joint_limits(report, path, lineno, export.chain().actuated,
                                  [math.radians(d) for d in degrees], f"{name} (deg->rad)")
    q0 = points.get("XQ0")
    if report.check(q0 is not None, path, None, "no XQ0 in the .dat"):
        error = max(abs(d - math.degrees(q)) for d, q in zip(q0[1], export.q0))
        report.check(error <= 1e-4, path, q0[0], f"XQ0 is not q0 in degrees (off {error:.5f} deg)")
    return points


def check_src(report, path, lines, stem, export, points):
    def_line = next((i for i, l in enumerate(lines) if l.upper().startswith("DEF ")), None)
    if not report.check(def_line is not None and lines[def_line] == f"DEF {stem}( )", path,
                        def_line + 1 if def_line is not None else None,
                        f"no `DEF {stem}( )` (DEF name = file stem)"):
        return
    comments = leading_comments(lines, def_line + 1)
    report.check(bool(comments) and comments[0] == "FOLD orcestra provenance", path, def_line + 2,
                 "no `;FOLD orcestra provenance` right after DEF")
    common.check_provenance(report, path, comments, export)
    report.check(lines[-1] == "END", path, len(lines), "the last line is not END")
    check_in_order(report, path, lines, INI, "the INI fold")
    first_ptp = next((i for i, l in enumerate(lines) if l.startswith("PTP")), len(lines))
    settings = {}
    for lineno, line in enumerate(lines[:first_ptp], 1):
        m = re.fullmatch(r"(\$[A-Z_.]+(?:\[\d\])?) = (\S+)", line)
        if m:
            settings[m.group(1)] = (lineno, m.group(2))
    for key in ["$TOOL", "$BASE"]:
        report.check(settings.get(key, (0, ""))[1] == "$NULLFRAME", path, None,
                     f"no `{key} = $NULLFRAME` before the first motion")
    percent_keys = [f"$VEL_AXIS[{i}]" for i in range(1, 7)] + \
        [f"$ACC_AXIS[{i}]" for i in range(1, 7)] + ["$APO.CPTP"]
    for key in percent_keys:
        value = settings.get(key, (None, ""))[1]
        report.check(re.fullmatch(r"\d+", value) is not None and 1 <= int(value) <= 100, path,
                     settings.get(key, (None,))[0], f"`{key} = {value}` is not an integer in 1..100")
    report.check(settings.get("$ADVANCE", (0, ""))[1] == "3", path, None, "no `$ADVANCE = 3`")
    check_motions(report, path, lines, export, points)


def check_in_order(report, path, lines, wanted, what):
    at = 0
    for line in lines:
        if at < len(wanted) and line == wanted[at]:
            at += 1
    report.check(at == len(wanted), path, None,
                 f"{what}: missing or out of order: `{wanted[at] if at < len(wanted) else ''}`")


def check_motions(report, path, lines, export, points):
    motions = [(i + 1, l) for i, l in enumerate(lines)
               if re.match(r"(PTP|LIN|CIRC|SPTP|SLIN|SPL)\b", l, re.I)]
    if not report.check(len(motions) >= 2, path, None, "fewer than two motions"):
        return
    lineno, first = motions[0]
    report.check(first == "PTP XQ0", path, lineno, "the first motion is not the exact `PTP XQ0`")
    used, marks, n = ["XQ0"], [], 0
    for lineno, line in motions[1:]:
        m = PTP_LINE.match(line)
        if not report.check(m is not None, path, lineno, f"not `PTP XPn [C_PTP] [; ...]`: {line}"):
            continue
        n += 1
        name, approx, comment = m.group(1), m.group(2), m.group(3) or ""
        last = lineno == motions[-1][0]
        report.check(name == f"XP{n}", path, lineno, f"point {name} out of sequence (XP{n})")
        exact = last or "taught waypoint" in comment or "gripper:" in comment
        report.check(bool(approx) != exact, path, lineno,
                     "the last PTP and the taught waypoints must be exact, every other one C_PTP")
        used.append(name)
        if "taught waypoint" in comment:
            fm = FLANGE.search(comment)
            if report.check(fm is not None, path, lineno, "malformed taught waypoint comment"):
                marks.append((int(fm.group(1)), name, lineno, fm))
    report.check(sorted(used) == sorted(points), path, None,
                 f"points used in the .src {sorted(set(used) - set(points))} not declared, "
                 f"declared {sorted(set(points) - set(used))} not used")
    style = export.style or "dense"
    if style == "waypoints":
        report.check(n == len(export.tcp), path, None,
                     f"waypoints style: {n} points for {len(export.tcp)} taught waypoints")
    common.check_waypoint_marks(report, path, [(k, None) for k, *_ in marks], export)
    flange = export.chain("flange")
    for number, name, lineno, fm in marks:
        if name not in points:
            continue
        q = [math.radians(d) for d in points[name][1]]
        common.check_waypoint_fk(report, path, lineno, export, number, q)
        check_flange_comment(report, path, lineno, number, flange.fk(q), fm)


def check_flange_comment(report, path, lineno, number, pose, fm):
    """The comment's {X,Y,Z,A,B,C} against robodk Pose_2_KUKA of FK to `flange` (the .dat's
    rounded degrees: 0.02 mm / 0.002 deg covers their rounding)."""
    x, y, z, a, b, c = (float(fm.group(i)) for i in range(2, 8))
    report.check(all(re.fullmatch(r"-?\d+\.\d{3}", fm.group(i)) for i in range(2, 5)) and
                 all(re.fullmatch(r"-?\d+\.\d{4}", fm.group(i)) for i in range(5, 8)), path, lineno,
                 "flange values need mm with 3 decimals and deg with 4")
    pose_mm = pose.copy()
    pose_mm[:3, 3] *= 1000.0
    oracle = robomath.Pose_2_KUKA(robomath.Mat(pose_mm.tolist()))
    error = max(abs(v - o) for v, o in zip((x, y, z), oracle[:3]))
    report.check(error <= 0.02, path, lineno,
                 f"taught waypoint {number}: flange XYZ {error:.4f} mm off robodk Pose_2_KUKA")
    angles = max(abs((v - o + 180.0) % 360.0 - 180.0) for v, o in zip((a, b, c), oracle[3:]))
    if angles > 2e-3:
        # Near B = +-90 deg only A-C (or A+C) is defined: compare the rotations.
        ours = fk.rot_z(math.radians(a)) @ fk.rot_y(math.radians(b)) @ fk.rot_x(math.radians(c))
        gap = float(np.linalg.norm(fk.rotation_vector(ours.T @ pose[:3, :3])))
        angles = math.degrees(gap) if abs(abs(oracle[4]) - 90.0) < 0.01 else angles
    report.check(angles <= 2e-3, path, lineno,
                 f"taught waypoint {number}: flange ABC ({a}, {b}, {c}) != robodk Pose_2_KUKA "
                 f"({oracle[3]:.4f}, {oracle[4]:.4f}, {oracle[5]:.4f})")
    if abs(abs(b) - 90.0) < 5e-5:
        report.check(c == 0, path, lineno, "at B = +-90 deg C must be 0 (canonical form)")
