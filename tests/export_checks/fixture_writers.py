"""Writers of the hand-made fixtures (make_fixtures.py), one per format of export_spec.md."""

import math
import os
import shutil

import numpy as np

import fk

VERSION = "0.1.0"


def num(value, decimals):
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def provenance(episode, extra=()):
    return [f"orcestra export of episode {episode['name']}",
            f"episode {episode['name']}", f"model {episode['model']}", f"orcestra {VERSION}",
            f"playback rate {episode['playback_rate']}", f"sha256 {episode['_sha256']}",
            f"created {episode['created']}", *extra,
            "generated from a simulation; first run at reduced speed"]


def ur_pose(chain, q):
    pose = fk.transform(fk.rot_z(math.pi), [0, 0, 0]) @ chain.fk(q)
    return list(pose[:3, 3]) + list(fk.rotation_vector(pose[:3, :3]))


def joint_list(q, decimals=6):
    return "[" + ", ".join(num(v, decimals) for v in q) + "]"


def write_urscript(stem, episode, chain, knots, samples, marks, style):
    ident = episode["name"]
    rho = episode["playback_rate"]
    v = 0.25 * rho * min(j.velocity for j in chain.actuated)
    lines = [f"def {ident}():"] + [f"  # {c}" for c in provenance(episode)]
    lines += ["  set_tcp(p[0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000])",
              f'  textmsg("orcestra: {ident}, move to q0")',
              f"  movej({joint_list(knots[0])}, a={num(2 * v, 6)}, v={num(v, 6)}, r=0)"]
    mark_at = {index: n for n, index in enumerate(marks, 1)}
    if style == "dense":
        for index, (_, q, _, _) in enumerate(samples[1:], 1):
            if index in mark_at:
                lines.append(waypoint_comment(mark_at[index], chain, q))
            lines.append(f"  servoj({joint_list(q)}, 0, 0, 0.008, 0.1, 300)")
        lines.append("  stopj(2.0)")
    else:
        for n, q in enumerate(knots[1:], 1):
            r = 0 if n in (1, len(knots) - 1) else 0.01
            lines.append(waypoint_comment(n, chain, q))
            lines.append(f"  movej({joint_list(q)}, a={num(2 * rho * 3.14159, 4)}, "
                         f"v={num(rho * 3.14159, 4)}, r={num(r, 4)})")
    lines += [f'  textmsg("orcestra: {ident} done")', "end"]
    text = "\n".join(lines) + "\n"
    with open(stem + ".script", "w") as f:
        f.write(text)
    with open(stem + "_pendant.script", "w") as f:
        f.write(text + f"{ident}()\n")


def waypoint_comment(n, chain, q):
    return f"  # waypoint {n}: tool0 p[" + ", ".join(num(v, 6) for v in ur_pose(chain, q)) + "]"


def kuka_abc(rotation):
    r = rotation
    if abs(r[2, 0]) > 1 - 1e-10:
        b = -math.copysign(math.pi / 2, r[2, 0])
        return math.atan2(-r[0, 1], r[1, 1]), b, 0.0
    b = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    return math.atan2(r[1, 0], r[0, 0]), b, math.atan2(r[2, 1], r[2, 2])


def write_krl(stem, episode, flange, knots, samples, marks, style):
    name = os.path.basename(stem)
    rho = episode["playback_rate"]
    header = ["&ACCESS RVP", "&REL 1", r"&PARAM TEMPLATE = C:\KRC\Roboter\Template\vorgabe",
              "&PARAM EDITMASK = *"]
    if style == "dense":
        keep = sorted(set(range(4, len(samples), 5)) | set(marks) | {len(samples) - 1})
        points = [(samples[i][1], marks.index(i) + 1 if i in marks else None) for i in keep]
    else:
        points = [(q, n) for n, q in enumerate(knots[1:], 1)]
    src = header + [f"DEF {name}( )", ";FOLD orcestra provenance"]
    src += [f";  {c}" for c in provenance(episode)] + [";ENDFOLD"]
    src += [";FOLD INI", ";FOLD BASISTECH INI",
            "GLOBAL INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )", "INTERRUPT ON 3",
            "BAS (#INITMOV,0 )", ";ENDFOLD (BASISTECH INI)", ";ENDFOLD (INI)",
            "$TOOL = $NULLFRAME", "$BASE = $NULLFRAME"]
    src += [f"$VEL_AXIS[{i}] = {round(100 * rho)}" for i in range(1, 7)]
    src += [f"$ACC_AXIS[{i}] = {round(100 * rho * rho)}" for i in range(1, 7)]
    src += ["$APO.CPTP = 50", "$ADVANCE = 3", "PTP XQ0"]
    dat = header + [f"DEFDAT {name}"] + [f"; {c}" for c in provenance(episode)]
    dat.append(e6axis("XQ0", knots[0]))
    for n, (q, taught) in enumerate(points, 1):
        line = f"PTP XP{n}" + ("" if n == len(points) else " C_PTP")
        if taught:
            pose = flange.fk(q)
            a, b, c = (math.degrees(v) for v in kuka_abc(pose[:3, :3]))
            x, y, z = pose[:3, 3] * 1000
            line += (f" ; taught waypoint {taught}, flange {{X {num(x, 3)},Y {num(y, 3)},"
                     f"Z {num(z, 3)},A {num(a, 4)},B {num(b, 4)},C {num(c, 4)}}}")
        src.append(line)
        dat.append(e6axis(f"XP{n}", q))
    src.append("END")
    dat.append("ENDDAT")
    for suffix, lines in ((".src", src), (".dat", dat)):
        with open(stem + suffix, "w", newline="") as f:
            f.write("\r\n".join(lines) + "\r\n")


def e6axis(name, q):
    axes = ",".join(f"A{i} {num(math.degrees(v), 4)}" for i, v in enumerate(q, 1))
    return f"DECL E6AXIS {name}={{{axes},E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}}"


def trajectory_yaml(episode, names, points, marks=()):
    lines = [f"# {c}" for c in provenance(episode)]
    lines += ["header:", "  stamp: {sec: 0, nanosec: 0}", "  frame_id: ''",
              "joint_names: [" + ", ".join(names) + "]", "points:"]
    mark_at = {index: n for n, index in enumerate(marks, 1)}
    for index, (t, q, v, a) in enumerate(points):
        if index in mark_at:
            lines.append(f"# waypoint {mark_at[index]}")
        sec = int(math.floor(t + 1e-12))
        nanosec = int(round((t - sec) * 1e9))
        lines += [f"- positions: {joint_list(q, 9)}", f"  velocities: {joint_list(v, 9)}",
                  f"  accelerations: {joint_list(a, 9)}", "  effort: []",
                  f"  time_from_start: {{sec: {sec}, nanosec: {nanosec}}}"]
    return "\n".join(lines) + "\n"


def write_joint_trajectory(stem, episode, names, samples, marks):
    text = trajectory_yaml(episode, names, samples, marks)
    with open(stem + ".yaml", "w") as f:
        f.write(text)
    q0 = samples[0][1]
    zero = np.zeros(len(q0))
    with open(stem + ".approach.yaml", "w") as f:
        f.write(trajectory_yaml(episode, names, [(10.0, q0, zero, zero)]))
    files = [stem + ".yaml", stem + ".approach.yaml"]
    if len(text) > 120000:
        import yaml
        import rosmsg_check
        store = rosmsg_check.typestore_for("humble")
        msg = rosmsg_check.build(store, "trajectory_msgs/msg/JointTrajectory", yaml.safe_load(text))
        topic = ("/scaled_joint_trajectory_controller/joint_trajectory" if episode["model"] == "ur3"
                 else "/joint_trajectory_controller/joint_trajectory")
        write_bag(stem + "_bag", store, topic, "trajectory_msgs/msg/JointTrajectory", [msg])
        files.append(stem + "_bag")
    return files


def write_bag(folder, store, topic, typename, messages, period_ns=20_000_000):
    from rosbags.rosbag2 import StoragePlugin, Writer
    if os.path.exists(folder):
        shutil.rmtree(folder)
    with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(topic, typename, typestore=store)
        for i, msg in enumerate(messages):
            writer.write(conn, i * period_ns, store.serialize_cdr(msg, typename))


def write_arm_csv(path, episode, names, samples, marks):
    lines = [f"# {c}" for c in provenance(episode)]
    lines.append(",".join(["time_s"] + [f"{n}_pos" for n in names] + [f"{n}_vel" for n in names]
                          + [f"{n}_acc" for n in names] + ["waypoint"]))
    mark_at = {index: n for n, index in enumerate(marks, 1)}
    for index, (t, q, v, a) in enumerate(samples):
        values = [t, *q, *v, *a]
        lines.append(",".join(num(x, 6) for x in values) + "," + str(mark_at.get(index, "")))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def quaternion_yaw(yaw):
    return {"x": 0.0, "y": 0.0, "z": round(math.sin(yaw / 2), 9), "w": round(math.cos(yaw / 2), 9)}


def pose_stamped(x, y, yaw):
    q = quaternion_yaw(yaw)
    return ("{header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}, pose: {position: "
            f"{{x: {x!r}, y: {y!r}, z: 0.0}}, orientation: {{x: 0.0, y: 0.0, z: {q['z']!r}, "
            f"w: {q['w']!r}}}}}}}")


def route_poses(episode):
    previous, out = (0.0, 0.0), []
    for x, y in episode["waypoints"]["floor"]:
        out.append((float(x), float(y), math.atan2(y - previous[1], x - previous[0])))
        previous = (x, y)
    return out


def write_nav2(stem, episode, distro):
    head = [f"# {c}" for c in provenance(episode)]
    poses = [pose_stamped(*p) for p in route_poses(episode)]
    if distro == "rolling":
        body = ["poses:", "  header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}",
                "  poses:"] + [f"  - {p}" for p in poses]
    else:
        body = ["poses:"] + [f"- {p}" for p in poses]
    files = {stem + ".yaml": head + body + ["behavior_tree: ''"],
             stem + ".speed_limit.yaml": head + [
                 "header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}",
                 "percentage: true", f"speed_limit: {100 * episode['playback_rate']!r}"],
             stem + ".path.yaml": head + [
                 "header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}", "poses:"]
             + [f"- {p}" for p in [pose_stamped(0.0, 0.0, 0.0)] + poses]}
    for path, lines in files.items():
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
    return list(files)


def write_scout_csv(path, episode):
    lines = [f"# {c}" for c in provenance(episode)] + ["time_s,x_m,y_m,yaw_rad,waypoint"]
    t = 0.0
    lines.append("0.000000,0.000000,0.000000,0.000000,")
    previous = (0.0, 0.0)
    for n, (x, y, yaw) in enumerate(route_poses(episode), 1):
        t += math.hypot(x - previous[0], y - previous[1]) / 0.75
        lines.append(f"{num(t, 6)},{num(x, 6)},{num(y, 6)},{num(yaw, 6)},{n}")
        previous = (x, y)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_unitree_bag(folder, motion):
    import rosmsg_check
    store = rosmsg_check.typestore_for("humble")
    low_cmd = store.types["unitree_hg/msg/LowCmd"]
    motor = store.types["unitree_hg/msg/MotorCmd"]
    ramp = [k / 50 for k in range(51)]
    frames = ([(motion[0], w) for w in ramp] + [(q, 1.0) for q in motion[1:]]
              + [(motion[-1], w) for w in reversed(ramp)])
    messages = []
    for q, weight in frames:
        motors = []
        for k in range(35):
            if 12 <= k <= 28:
                motors.append(motor(mode=1, q=float(q[k]), dq=0.0, tau=0.0, kp=60.0, kd=1.5,
                                    reserve=0))
            else:
                motors.append(motor(mode=0, q=weight if k == 29 else 0.0, dq=0.0, tau=0.0,
                                    kp=0.0, kd=0.0, reserve=0))
        messages.append(low_cmd(mode_pr=0, mode_machine=0, motor_cmd=motors,
                                reserve=np.zeros(4, dtype=np.uint32), crc=0))
    write_bag(folder, store, "/arm_sdk", "unitree_hg/msg/LowCmd", messages)
    # rosbags names the file X.mcap; `ros2 bag record` (and the contract) X_0.mcap.
    stem = os.path.basename(folder)
    os.rename(os.path.join(folder, f"{stem}.mcap"), os.path.join(folder, f"{stem}_0.mcap"))
    metadata = os.path.join(folder, "metadata.yaml")
    with open(metadata) as f:
        text = f.read()
    with open(metadata, "w") as f:
        f.write(text.replace(f"{stem}.mcap", f"{stem}_0.mcap"))
