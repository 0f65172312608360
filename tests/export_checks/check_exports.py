"""Third-party checks of orcestra's controller exports.

    python check_exports.py MANIFEST.json              # check every export, reject every corrupt file
    python check_exports.py --self-test MANIFEST.json  # also corrupt the exports in memory and
                                                       # assert each corruption is caught

The manifest (schema_version 1, written by the Rust test) lists the exports (episode file,
model, format, style, options, files, playback rate) and corrupt files that must be rejected.
Prints a JSON report {"checked": n, "failures": [{"file", "line", "what"}...]} and exits 1 on
any failure (2 on bad usage or an unreadable manifest).
"""

import json
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import check_csv  # noqa: E402
import check_krl  # noqa: E402
import check_ros2  # noqa: E402
import check_unitree  # noqa: E402
import check_urscript  # noqa: E402
import common  # noqa: E402
import standalone  # noqa: E402

CHECKERS = {"urscript": check_urscript.check, "krl": check_krl.check, "ros2": check_ros2.check,
            "unitree": check_unitree.check, "csv": check_csv.check}
FORMATS = {"ur3": {"urscript", "ros2", "csv"}, "kr600_fortec": {"krl", "ros2", "csv"},
           "scout_v2": {"ros2", "csv"}, "g1": {"unitree", "csv"}}


def check_export(report, entry, vendor):
    """Runs the format's checks on one manifest entry; a crash of a checker is a failure."""
    files = entry.get("files", [])
    try:
        export = common.Export(entry, vendor)
        if not report.check(export.format in FORMATS.get(export.model, ()), files, None,
                            f"format {export.format!r} is not exported for {export.model!r}"):
            return None
        CHECKERS[export.format](report, export)
        return export
    except Exception as e:  # a checker bug or a file shape nobody expected: report, go on
        where = traceback.extract_tb(e.__traceback__)[-1]
        report.fail(files, None, f"checker crashed: {type(e).__name__}: {e} "
                                 f"({os.path.basename(where.filename)}:{where.lineno})")
        return None


def check_corrupt(report, entry):
    """A corrupt file must be rejected by the format's standalone checks."""
    path, fmt = entry.get("file"), entry.get("format")
    if entry.get("expect", "rejected") != "rejected":
        report.fail(path, None, f"unknown expectation {entry.get('expect')!r}")
        return
    problems = standalone.problems(fmt, path)
    report.check(bool(problems), path, None,
                 f"corrupt {fmt} file accepted (it must be rejected)")


def run(manifest_path, self_test=False):
    with open(manifest_path) as f:
        manifest = json.load(f)
    if manifest.get("schema_version") != 1:
        raise ValueError(f"manifest schema_version {manifest.get('schema_version')!r} != 1")
    vendor = manifest.get("vendor_robots") or os.environ.get("ORCESTRA_VENDOR_ROBOTS")
    report = common.Report()
    for entry in manifest.get("exports", []):
        check_export(report, entry, vendor)
    for entry in manifest.get("corrupt", []):
        check_corrupt(report, entry)
    if self_test:
        import selftest
        selftest.run(report, manifest.get("exports", []), vendor)
    return report


def main(argv):
    args = [a for a in argv if a != "--self-test"]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        report = run(args[0], self_test="--self-test" in argv)
    except (OSError, ValueError, KeyError) as e:
        print(f"check_exports: cannot read the manifest {args[0]}: {e}", file=sys.stderr)
        return 2
    print(json.dumps(report.json(), indent=1))
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
