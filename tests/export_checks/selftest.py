"""`check_exports.py --self-test`: corrupts each export's files in memory, the ways a naive
post-processor (or a typo) would, and asserts the checks catch each one: the corrupted run
must report a failure that the clean run did not.

A corruption whose pattern does not occur in a file is skipped (noted in the report).
"""

import os
import re

import check_exports
import common
import grammar_samples
import krl_grammar
import urscript_grammar


def _sub(pattern, repl, count=1, flags=0):
    def corrupt(text):
        new = re.sub(pattern, repl, text, count=count, flags=flags)
        return new if new != text else None
    return corrupt


def _negate_first_waypoint_x(text):
    m = re.search(r"(# waypoint \d+: tool0 p\[)(-?)(\d)", text)
    if not m:
        return None
    sign = "" if m.group(2) else "-"
    return text[:m.start(2)] + sign + text[m.end(2):]


def _bump_servoj(text):
    lines = text.split("\n")
    servos = [i for i, l in enumerate(lines) if l.startswith("  servoj([")]
    if len(servos) < 3:
        return None
    i = servos[len(servos) // 2]
    head, rest = lines[i].split("[", 1)
    first, tail = rest.split(",", 1)
    lines[i] = f"{head}[{float(first) + 0.3:.6f},{tail}"
    return "\n".join(lines)


def _flip_a1_a4_a6(text):
    """The 'KUKA A1/A4/A6 are inverted' folklore applied to every point."""
    def flip(v):
        sign = "" if v.group(2) else "-"
        return v.group(0) if float(v.group(3)) == 0 else f"{v.group(1)} {sign}{v.group(3)}"
    new = re.sub(r"\b(A[146]) (-?)(\d+\.\d+)", flip, text)
    return new if new != text else None


def _second_time_zero(text):
    times = [m for m in re.finditer(r"time_from_start: \{sec: \d+, nanosec: \d+\}", text)]
    if len(times) < 2:
        return None
    m = times[1]
    return text[:m.start()] + "time_from_start: {sec: 0, nanosec: 0}" + text[m.end():]


def _drop_one_velocity(text):
    m = re.search(r"(velocities: \[)([^\],]+), ", text)
    return text[:m.start(2)] + text[m.end():] if m else None


def _swap_csv_times(text):
    lines = text.split("\n")
    rows = [i for i, l in enumerate(lines) if re.match(r"-?\d+\.\d{6},", l)]
    if len(rows) < 3:
        return None
    a, b = rows[1], rows[2]
    ta, ra = lines[a].split(",", 1)
    tb, rb = lines[b].split(",", 1)
    lines[a], lines[b] = f"{tb},{ra}", f"{ta},{rb}"
    return "\n".join(lines)


# (file suffix, what, corruption): the corruption returns the new text, or None when it
# does not apply to this file.
CORRUPTIONS = {
    "urscript": [
        (".script", "unclosed call", _sub(r"^(  movej\(.*)\)$", r"\1", flags=re.M)),
        (".script", "no end", _sub(r"\nend\n", "\n")),
        (".script", "missing comma in a joint list", _sub(r"(\(\[-?\d+\.\d+),", r"\1")),
        (".script", "an unindented line", _sub(r"^  set_tcp", "set_tcp", flags=re.M)),
        (".script", "a comment before def", lambda t: "# orcestra\n" + t),
        (".script", "text after end", lambda t: t + "extra()\n"),
        (".script", "non-ASCII rho", _sub(r"playback rate", "playback \u03c1")),
        (".script", "servoj t is not the period", _sub(r", 0\.00[28], ", ", 0.01, ", count=0)),
        (".script", "servoj gain out of range", _sub(r", 300\)", ", 3000)", count=0)),
        (".script", "a servoj step above rho*v_max*dt", _bump_servoj),
        (".script", "no final stopj", _sub(r"\n  stopj\([^)]*\)\n", "\n")),
        (".script", "mirrored x in a waypoint p[] (pi yaw forgotten)", _negate_first_waypoint_x),
        (".script", "the move to q0 blends", _sub(r"^(  movej\(.*r=)0\)$", r"\g<1>0.05)",
                                                   flags=re.M)),
        (".script", "set_payload", _sub(r"^(  set_tcp.*)$", r"\1\n  set_payload(1.0)",
                                         flags=re.M)),
    ],
    "krl": [
        (".src", "C_PTPX", _sub(r" C_PTP\b", " C_PTPX")),
        (".src", "an approximated last point", _sub(r"^(PTP XP\d+)((?: ;[^\r\n]*)?)\r\nEND",
                                                     r"\1 C_PTP\2\r\nEND", flags=re.M)),
        (".src", "LF instead of CRLF", lambda t: t.replace("\r\n", "\n")),
        (".src", "indentation", _sub(r"\r\nPTP XQ0", "\r\n  PTP XQ0")),
        (".src", "$APO.CPTP in mm", _sub(r"\$APO\.CPTP = \d+", "$APO.CPTP = 500")),
        (".src", "DECL with initialisation in the .src", _sub(
            r"\r\n\$ADVANCE = 3", "\r\nDECL E6AXIS XT={A1 0.0}\r\n$ADVANCE = 3")),
        (".src", "DEF name differs from the file", _sub(r"^DEF (\w+)\( \)", r"DEF \1x( )",
                                                         flags=re.M)),
        (".dat", "missing comma in an aggregate", _sub(r",A2 ", " A2 ")),
        (".dat", "-0.0000", _sub(r"A4 0\.0000", "A4 -0.0000")),
        (".dat", "A1/A4/A6 sign flips (OPW folklore)", _flip_a1_a4_a6),
        (".dat", "a used point not declared", _sub(r"^DECL E6AXIS XP1=", "DECL E6AXIS XPZ=",
                                                   flags=re.M)),
        (".dat", "E6 missing", _sub(r",E6 0\.0\}", "}")),
    ],
    "ros2": [
        (".yaml", "a typo field", _sub(r"- positions:", "- position:")),
        (".yaml", "a typo field (Nav2 goal)", _sub(r"^behavior_tree:", "behaviour_tree:",
                                                    flags=re.M)),
        (".yaml", "times not increasing", _second_time_zero),
        (".yaml", "a string position", _sub(r"(positions: \[)(-?\d)", r"\1'x\2")),
        (".yaml", "a float sec", _sub(r"\{sec: (\d+),", r"{sec: \1.5,")),
        (".yaml", "negative nanosec", _sub(r"nanosec: (\d+)\}", r"nanosec: -\1}", count=0)),
        (".yaml", "5 of 6 velocities", _drop_one_velocity),
        (".yaml", "KUKA names on the UR controller", _sub(r"shoulder_pan_joint", "joint_1")),
        (".yaml", "UR names on the KUKA controller", _sub(r"\bjoint_1\b", "shoulder_pan_joint")),
        (".yaml", "effort not empty", _sub(r"effort: \[\]", "effort: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]")),
        (".yaml", "a stamp in the past", _sub(r"stamp: \{sec: 0,", "stamp: {sec: 17,")),
        (".yaml", "frame odom", _sub(r"frame_id: base_link", "frame_id: odom")),
        (".yaml", "a non-unit quaternion", _sub(r"w: 1\.0\b", "w: 2.0")),
    ],
    "csv": [
        (".csv", "time not increasing", _swap_csv_times),
        (".csv", "a renamed column", _sub(r"^time_s,", "t,", flags=re.M)),
        (".csv", "an exponent", _sub(r"(\n[^#\n]*?,)(-?\d+\.\d{6})(,)", r"\g<1>1.000000e-03\3")),
    ],
}


def failure_keys(report):
    return {(f["file"], f["line"], f["what"]) for f in report.failures}


_UR = grammar_samples.URSCRIPT
_SRC = grammar_samples.krl(grammar_samples.KRL_SRC)
_DAT = grammar_samples.krl(grammar_samples.KRL_DAT)
# (grammar, known-good text, what, typo)
GRAMMAR_TYPOS = [
    ("urscript", _UR, "unclosed call", lambda t: t.replace("r=0)\n", "r=0\n", 1)),
    ("urscript", _UR, "no end", lambda t: t.replace("\nend\n", "\n")),
    ("urscript", _UR, "missing comma", lambda t: t.replace("a=orc_a, v", "a=orc_a v", 1)),
    ("src", _SRC, "C_PTPX", lambda t: t.replace(" C_PTP", " C_PTPX", 1)),
    ("src", _SRC, "no END", lambda t: t.replace("\r\nEND\r\n", "\r\n")),
    ("src", _SRC, "unclosed call", lambda t: t.replace("(#INITMOV,0 )", "(#INITMOV,0 ")),
    ("dat", _DAT, "missing comma", lambda t: t.replace(",A2 ", " A2 ", 1)),
    ("dat", _DAT, "no ENDDAT", lambda t: t.replace("ENDDAT", "")),
]


def _parses(kind, text):
    try:
        if kind == "urscript":
            urscript_grammar.parse(text)
        else:
            krl_grammar.parse(text, kind)
        return True
    except (urscript_grammar.ParseFailure, krl_grammar.ParseFailure):
        return False


def grammar_self_test(report):
    """The grammars parse the research notes' examples and reject typos of them."""
    for kind, text in (("urscript", _UR), ("src", _SRC), ("dat", _DAT)):
        report.check(_parses(kind, text), f"grammar_samples:{kind}", None,
                     f"self-test: the {kind} grammar rejects the notes' example")
    for kind, text, what, typo in GRAMMAR_TYPOS:
        bad = typo(text)
        report.check(bad != text and not _parses(kind, bad), f"grammar_samples:{kind}", None,
                     f"self-test: the {kind} grammar accepts the example with `{what}`")


def _size(entry):
    return sum(os.path.getsize(f) for f in entry.get("files", []) if os.path.isfile(f))


def _target(entry, suffix):
    """The file of `entry` a corruption for `suffix` edits (the main file, not a twin)."""
    return next((f for f in entry.get("files", []) if f.endswith(suffix) and not
                 f.endswith(("_pendant.script", ".approach.yaml", ".speed_limit.yaml",
                             ".path.yaml"))), None)


def run(report, entries, vendor):
    """The grammar self-test, then each corruption of each format once, on the smallest
    export it applies to: the corrupted run must report a failure the clean run did not."""
    grammar_self_test(report)
    done = set()
    for entry in sorted(entries, key=_size):
        fmt = entry.get("format")
        todo = [c for c in CORRUPTIONS.get(fmt, []) if (fmt, c[1]) not in done]
        if not todo:
            continue
        clean = common.Report()
        check_exports.check_export(clean, entry, vendor)
        baseline = failure_keys(clean)
        for suffix, what, corrupt in todo:
            path = _target(entry, suffix)
            if path is None:
                continue
            with open(path, "rb") as f:
                new = corrupt(f.read().decode("latin-1"))
            if new is None:
                continue
            done.add((fmt, what))
            common.OVERRIDES[path] = new.encode("utf-8")
            try:
                dirty = common.Report()
                check_exports.check_export(dirty, entry, vendor)
            finally:
                del common.OVERRIDES[path]
            caught = failure_keys(dirty) - baseline
            report.check(bool(caught), path, None, f"self-test: `{what}` was not caught")
    formats = {e.get("format") for e in entries}
    for fmt in sorted(formats & set(CORRUPTIONS)):
        skipped = [what for _, what, _ in CORRUPTIONS[fmt] if (fmt, what) not in done]
        if skipped:
            report.notes.append(f"self-test: no {fmt} export to corrupt with {skipped}")
