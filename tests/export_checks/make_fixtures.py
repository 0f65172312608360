"""Hand-made exports that follow export_spec.md, to test the checks without the exporter.

    python make_fixtures.py OUT_DIR [EPISODES_DIR]

Writes, for the example episodes (and a made-up G1 episode), every format the contract lists
plus OUT_DIR/manifest.json. The trajectories are simple (numerical IK on the vendor URDF holding
q0's orientation, quintic rest-to-rest segments at rho*v_max), not orcestra's: only their
form follows the contract.
"""

import hashlib
import json
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import fk  # noqa: E402
import fixture_writers as w  # noqa: E402

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "../.."))
VENDOR = os.environ.get("ORCESTRA_VENDOR_ROBOTS") or os.path.normpath(
    os.path.join(REPO, "../shared/robots"))


def ik(chain, target_pos, target_rot, seed):
    """Damped least squares on position and orientation (numerical Jacobian)."""
    q = np.array(seed, dtype=float)
    for _ in range(500):
        pose = chain.fk(q)
        err = np.concatenate([target_pos - pose[:3, 3],
                              fk.rotation_vector(target_rot @ pose[:3, :3].T)])
        if np.linalg.norm(err) < 1e-12:
            break
        jac = np.zeros((6, len(q)))
        for j in range(len(q)):
            dq = np.zeros(len(q))
            dq[j] = 1e-7
            p2 = chain.fk(q + dq)
            jac[:3, j] = (p2[:3, 3] - pose[:3, 3]) / 1e-7
            jac[3:, j] = fk.rotation_vector(p2[:3, :3] @ pose[:3, :3].T) / 1e-7
        step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-10 * np.eye(6), err)
        q = q + step * min(1.0, 0.2 / max(float(np.max(np.abs(step))), 1e-300))
    return q


def quintic_segments(knots, vmax, dt):
    """Samples (t, q, v, a) through `knots`, at rest at each, every `dt`, each knot a sample."""
    samples = [(0.0, knots[0], np.zeros(len(knots[0])), np.zeros(len(knots[0])))]
    marks = [0]
    t0 = 0.0
    for qa, qb in zip(knots, knots[1:]):
        span = np.asarray(qb) - np.asarray(qa)
        duration = max(float(np.max(1.875 * np.abs(span) / vmax)), dt)
        steps = math.ceil(duration / dt - 1e-9)
        duration = steps * dt
        for k in range(1, steps + 1):
            s = k / steps
            pos = 10 * s**3 - 15 * s**4 + 6 * s**5
            vel = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration
            acc = (60 * s - 180 * s**2 + 120 * s**3) / duration**2
            samples.append((t0 + k * dt, qa + span * pos, span * vel, span * acc))
        t0 += duration
        marks.append(len(samples) - 1)
    return samples, marks[1:]


def load_episode(path):
    with open(path, "rb") as f:
        raw = f.read()
    episode = json.loads(raw)
    episode["_sha256"] = hashlib.sha256(raw).hexdigest()
    episode["_path"] = os.path.abspath(path)
    return episode


def arm_knots(episode):
    chain = fk.arm_chain(episode["model"], VENDOR)
    q0 = np.array(episode["q0"])
    rot = chain.fk(q0)[:3, :3]
    knots, seed = [q0], q0
    for wp in episode["waypoints"]["tcp"]:
        seed = ik(chain, np.array(wp["position"]), rot, seed)
        knots.append(seed)
    return chain, knots


def make_arm(episode, out, exports):
    chain, knots = arm_knots(episode)
    rho = episode["playback_rate"]
    vmax = np.array([rho * j.velocity for j in chain.actuated])
    model, name = episode["model"], episode["name"]
    samples, marks = quintic_segments(knots, vmax, 0.008 if model == "ur3" else 0.05)
    entry = lambda fmt, files, style=None, options=None: exports.append({  # noqa: E731
        "episode_file": episode["_path"], "model": model, "format": fmt, "style": style,
        "options": options or {}, "files": files, "playback_rate": rho})
    if model == "ur3":
        for style in ("dense", "waypoints"):
            stem = os.path.join(out, f"{name}_{style}")
            w.write_urscript(stem, episode, chain, knots, samples, marks, style)
            entry("urscript", [stem + ".script", stem + "_pendant.script"], style,
                  {"ur_series": "cb3"})
    else:
        for style in ("dense", "waypoints"):
            stem = os.path.join(out, f"{name[:16]}_{style[0]}")
            w.write_krl(stem, episode, fk.arm_chain(model, VENDOR, "flange"), knots, samples,
                        marks, style)
            entry("krl", [stem + ".src", stem + ".dat"], style, {})
    ros_samples, ros_marks = quintic_segments(knots, vmax, 0.02)
    stem = os.path.join(out, f"{name}_ros")
    names = ([j.name for j in chain.actuated] if model == "ur3" else
             [f"joint_{i}" for i in range(1, 7)])
    files = w.write_joint_trajectory(stem, episode, names, ros_samples, ros_marks)
    entry("ros2", files, None, {"ros_distro": "humble", "kuka_names": "kroshu"})
    stem = os.path.join(out, f"{name}.csv")
    w.write_arm_csv(stem, episode, [j.name for j in chain.actuated], samples, marks)
    entry("csv", [stem])


def make_scout(episode, out, exports):
    rho, name = episode["playback_rate"], episode["name"]
    for distro in ("humble", "rolling"):
        stem = os.path.join(out, f"{name}_{distro}")
        files = w.write_nav2(stem, episode, distro)
        exports.append({"episode_file": episode["_path"], "model": "scout_v2", "format": "ros2",
                        "style": None, "options": {"ros_distro": distro}, "files": files,
                        "playback_rate": rho})
    stem = os.path.join(out, f"{name}.csv")
    w.write_scout_csv(stem, episode)
    exports.append({"episode_file": episode["_path"], "model": "scout_v2", "format": "csv",
                    "style": None, "options": {}, "files": [stem], "playback_rate": rho})


def make_g1(out, exports):
    urdf = fk.load_model("g1", VENDOR)
    joints = urdf.actuated_joints()
    q0 = [0.0] * 29
    q0[15], q0[22] = 0.3, 0.3
    episode = {"schema_version": 1, "name": "g1_wave", "robot_id": "g1", "model": "g1",
               "embodiment": "humanoid",
               "world_from_base_at_record": {"position": [0, 0, 0.793],
                                             "orientation": [0, 0, 0, 1]},
               "q0": q0, "waypoints": {"hand": {"hand": "left", "targets": [[0.3, 0.2, 0.1]]}},
               "playback_rate": 0.5, "created": "2026-12-17T04:51:39Z"}
    path = os.path.join(out, "g1_wave.json")
    with open(path, "w") as f:
        json.dump(episode, f, indent=1)
    episode = load_episode(path)
    target = np.array(q0)
    target[15:22] = [-0.6, 0.5, 0.2, 0.9, 0.1, 0.0, 0.0]
    vmax = np.minimum([0.5 * j.velocity for j in joints], 0.5)
    samples, _ = quintic_segments([np.array(q0), target, np.array(q0)], vmax, 0.02)
    bag = os.path.join(out, "g1_wave_arm_sdk")
    w.write_unitree_bag(bag, [s[1] for s in samples])
    exports.append({"episode_file": path, "model": "g1", "format": "unitree", "style": None,
                    "options": {}, "files": [bag], "playback_rate": 0.5})


def main(argv):
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    out = os.path.abspath(argv[0])
    episodes = argv[1] if len(argv) > 1 else os.path.join(REPO, "episodes")
    os.makedirs(out, exist_ok=True)
    exports = []
    for file in ("ur3_pick_and_place.json", "kr600_crate_inspection.json", "scout_patrol.json"):
        episode = load_episode(os.path.join(episodes, file))
        (make_scout if episode["model"] == "scout_v2" else make_arm)(episode, out, exports)
    make_g1(out, exports)
    manifest = {"schema_version": 1, "vendor_robots": VENDOR, "exports": exports, "corrupt": []}
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    print(os.path.join(out, "manifest.json"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
