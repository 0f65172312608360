"""Checks one file on its own, without its episode: what a corrupt file must fail.

URScript: the grammar and the port-30002 rules. KRL: the grammar and the text rules (CRLF, no
tabs, no indentation, no -0). ROS 2 YAML: the strict message build, the CDR round trip and the
JTC rules (joint names one of the drivers' lists). CSV: header, 6-decimal numbers, time
strictly increasing. A bag: it opens and deserialises.
"""

import os
import re

import yaml

import check_csv
import check_ros2
import check_urscript
import common
import krl_grammar
import rosmsg_check
import urscript_grammar

DRIVER_NAME_LISTS = [v for v in check_ros2.JOINT_NAMES.values()]


def problems(fmt, path):
    """The problems found in `path` read as a `fmt` file ([] when it looks valid)."""
    report = common.Report()
    if fmt == "unitree" or (path and os.path.isdir(path)):
        return bag_problems(report, path)
    text = common.read_text(report, path) if path else None
    if text is None:
        return [f["what"] for f in report.failures] or ["unreadable"]
    checker = {"urscript": urscript, "krl": krl, "ros2": ros2, "csv": csv}.get(fmt)
    if checker is None:
        return [f"unknown format {fmt!r}"]
    checker(report, path, text)
    return [f"line {f['line']}: {f['what']}" for f in report.failures]


def urscript(report, path, text):
    body = text
    m = re.match(r"def ([A-Za-z_]\w*)\(\):", text)
    ident = m.group(1) if m else "?"
    if path.endswith("_pendant.script"):
        suffix = f"{ident}()\n"
        report.check(text.endswith("end\n" + suffix), path, None,
                     "the pendant file does not end with `end` and the call line")
        body = text[:-len(suffix)] if text.endswith(suffix) else text
    check_urscript.check_port_rules(report, path, body, ident)
    try:
        urscript_grammar.parse(text)
    except urscript_grammar.ParseFailure as e:
        report.check(False, path, e.line, f"does not parse: {e.message}")
    common.check_numbers(report, path, text.split("\n"), "#")


def krl(report, path, text):
    kind = "dat" if path.lower().endswith(".dat") else "src"
    report.check(text.endswith("\r\n"), path, None, "no final CRLF")
    lines = (text[:-2] if text.endswith("\r\n") else text).split("\r\n")
    for lineno, line in enumerate(lines, 1):
        report.check("\n" not in line and "\r" not in line, path, lineno, "not CRLF")
        report.check("\t" not in line and not line.startswith(" "), path, lineno,
                     "tab or indentation")
    common.check_numbers(report, path, lines, ";")
    try:
        krl_grammar.parse(text, kind)
    except krl_grammar.ParseFailure as e:
        report.check(False, path, e.line, f"does not parse: {e.message}")


def ros2(report, path, text):
    try:
        value = yaml.load(text, Loader=check_ros2.SAFE_LOADER)
    except yaml.YAMLError as e:
        report.check(False, path, None, f"YAML does not load: {e}")
        return
    common.check_numbers(report, path, text.split("\n"), "#")
    if not isinstance(value, dict):
        report.check(False, path, None, "not a YAML mapping")
        return
    if "joint_names" in value or "points" in value:
        typename = check_ros2.JT
    elif "speed_limit" in value:
        typename = "nav2_msgs/msg/SpeedLimit"
    elif "behavior_tree" in value:
        typename = rosmsg_check.NAV_GOAL_TYPE
    else:
        typename = "nav_msgs/msg/Path"
    distro = "rolling" if isinstance(value.get("poses"), dict) else "humble"
    store = rosmsg_check.typestore_for(distro)
    message = check_ros2.strict(report, path, store, typename, value)
    if message is not None and typename == check_ros2.JT:
        names = list(message.joint_names)
        known = names in DRIVER_NAME_LISTS
        report.check(known, path, None, f"joint names {names} are no driver's list")
        for problem in rosmsg_check.joint_trajectory_problems(message, names):
            report.check(False, path, None, f"JTC: {problem}")


def csv(report, path, text):
    lines = [line for line in text.rstrip("\n").split("\n") if not line.startswith("#")]
    if not report.check(bool(lines), path, None, "no header"):
        return
    header = lines[0].split(",")
    report.check(header[0] == "time_s" and header[-1] == "waypoint", path, None,
                 "the header is not time_s,...,waypoint")
    previous = None
    for lineno, line in enumerate(lines[1:], 2):
        row = line.split(",")
        if not report.check(len(row) == len(header), path, lineno, "field count"):
            continue
        if not report.check(all(check_csv.SIX.fullmatch(v) for v in row[:-1]), path, lineno,
                            "a value that is not a number with 6 decimals"):
            continue
        t = float(row[0])
        report.check(previous is None or t > previous, path, lineno, "time not increasing")
        previous = t


def bag_problems(report, path):
    if not path or not os.path.isdir(path):
        return ["not a bag folder"]
    store = rosmsg_check.typestore_for("humble")
    info = check_ros2.bag_metadata(report, path)
    if info is not None:
        check_ros2.read_bag(report, path, store, "unitree_hg/msg/LowCmd")
    return [f["what"] for f in report.failures]
