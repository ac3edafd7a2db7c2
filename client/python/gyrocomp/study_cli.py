"""``python3 -m gyrocomp study``: submit a study preset, and report on it.

  study letter [--size reduced|letter|quick] [--quick] [--preset FILE] [--manifest FILE] [--wait] [--out DIR]
  study run [--size S] [--quick] [--preset FILE] [--priority P] [--wait-timeout S] --out DIR
  study report [--points DIR | --manifest FILE | --sweeps ID,ID,ID | --size S] [--preset FILE]
               [--tolerance PHI] --out DIR
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import TYPE_CHECKING

from gyrocomp import exit_codes
from gyrocomp import study as studies
from gyrocomp.sweep import Counts

if TYPE_CHECKING:  # pragma: no cover
    from gyrocomp.client import Client

HELP = """\
The letter's parametric study (docs/study/README.md): speeds, viscosities at
100 and 600 kPa, pressures, and the baseline on three seeds (20 distinct
points), and the controls (an upright mold; full stiffness at 600 kPa).
'study run' runs each point without a file in DIR/points as one job and
writes its file as it finishes; 'study letter' submits one sweep per group
instead (sizes whose groups have one base each) and writes a manifest;
'study report' draws Figures 2-5 and writes summary.md with the findings.
"""


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Adds ``study`` and its subcommands to the CLI's subparsers."""
    p = commands.add_parser("study", help="the letter's parametric study: submit it, report on it",
                            description=HELP)
    sub = p.add_subparsers(dest="study_command", metavar="SUBCOMMAND")
    sub.required = True

    s = sub.add_parser("letter", help="submit the letter's study (a sweep per group) and write its manifest")
    s.add_argument("--size", default=None, help="reduced (default: the 20 d mold, hours on 2 cores), letter "
                   "(the letter's set-up: core-days a point, for a cluster) or quick (CI, minutes)")
    s.add_argument("--quick", action="store_true", help="the same as --size quick")
    s.add_argument("--preset", metavar="FILE", help="a study preset JSON (default: the built-in one, "
                                                    "docs/study/letter_study.json)")
    s.add_argument("--manifest", metavar="FILE", help="where to write the manifest "
                                                      "(default: study-letter-SIZE.json, or DIR/manifest.json with --out)")
    s.add_argument("--priority", type=int, default=0, help="higher runs first (default 0)")
    s.add_argument("--wait", action="store_true", help="until every point is finished")
    s.add_argument("--wait-timeout", type=float, default=None, metavar="S", help="give up waiting after S seconds")
    s.add_argument("--out", metavar="DIR", help="then write the report into DIR (implies --wait)")

    u = sub.add_parser("run", help="run the study's points that have no file in DIR/points yet, one job each, "
                                   "saving each as it finishes; then write the report from the files")
    u.add_argument("--size", default=None, help="reduced (default), letter or quick, as for 'study letter'")
    u.add_argument("--quick", action="store_true", help="the same as --size quick")
    u.add_argument("--preset", metavar="FILE", help="a study preset JSON (default: the built-in one)")
    u.add_argument("--priority", type=int, default=0, help="higher runs first (default 0)")
    u.add_argument("--wait-timeout", type=float, default=None, metavar="S",
                   help="stop waiting after S seconds (the finished points are saved; run again to go on)")
    u.add_argument("--out", required=True, metavar="DIR", help="the study's folder, e.g. docs/study")

    r = sub.add_parser("report", help="write the figures, summary.md and findings.json of a finished study")
    source = r.add_mutually_exclusive_group()
    source.add_argument("--points", metavar="DIR", help="from the point files of 'study run' in DIR/points "
                                                        "(no daemon needed)")
    source.add_argument("--manifest", metavar="FILE", help="the manifest 'study letter' wrote")
    source.add_argument("--sweeps", metavar="ID,ID,ID", help="the study's sweep ids")
    r.add_argument("--size", default=None, help="without --manifest or --sweeps: find the study of this size "
                                                "on the daemon (default reduced)")
    r.add_argument("--preset", metavar="FILE", help="the preset the study was submitted with (default: built-in)")
    r.add_argument("--tolerance", type=float, default=None, metavar="PHI",
                   help="merge tolerance of the viscosity curves (default 0.002)")
    r.add_argument("--wait", action="store_true", help="wait for unfinished points first")
    r.add_argument("--out", required=True, metavar="DIR", help="output folder, e.g. docs/study")


def _size(args: argparse.Namespace) -> str:
    if getattr(args, "quick", False):
        if args.size not in (None, "quick"):
            raise ValueError(f"--quick and --size {args.size} disagree")
        return "quick"
    return args.size or "reduced"


def _print_counts(counts: dict[str, Counts]) -> None:
    parts = [f"{name}: {c.succeeded + c.failed + c.cancelled}/{c.total} done"
             + (f" ({c.failed} failed)" if c.failed else "") for name, c in counts.items()]
    print("  " + "; ".join(parts), flush=True)


def _finish(counts: dict[str, Counts]) -> int:
    failed = sum(c.failed for c in counts.values())
    cancelled = sum(c.cancelled for c in counts.values())
    total = sum(c.total for c in counts.values())
    print(f"done: {total - failed - cancelled} succeeded, {failed} failed, {cancelled} cancelled", flush=True)
    return exit_codes.JOB_FAILED if failed else exit_codes.JOB_CANCELLED if cancelled else exit_codes.OK


def _report(client: "Client", manifest: studies.Manifest, out: str, tolerance: float | None) -> None:
    from gyrocomp import study_report  # matplotlib only when reporting
    from gyrocomp.study_findings import MERGE_TOLERANCE

    runs = studies.collect(client, manifest)
    files = study_report.write_report(manifest, runs, out, MERGE_TOLERANCE if tolerance is None else tolerance)
    for path in files:
        print(path)


def _report_points(preset: str | None, size: str, out: str, points_dir: str, tolerance: float | None,
                   address: str = "") -> int:
    from gyrocomp import study_points, study_report
    from gyrocomp.study_findings import MERGE_TOLERANCE

    points, found = study_points.load(points_dir, preset, size)
    print(f"{len(found)} of {len(points)} points of size {size} have files in {points_dir}/points", flush=True)
    if not found:
        return exit_codes.OK
    manifest = study_points.manifest(preset, size, points, address)
    runs = study_points.runs_of(points, found)
    snapshots = study_points.load_snapshots(points_dir, preset, size)
    for path in study_report.write_report(manifest, runs, out, MERGE_TOLERANCE if tolerance is None else tolerance,
                                          snapshots=snapshots):
        print(path)
    return exit_codes.OK


def run(client: "Client", args: argparse.Namespace) -> int:
    """Runs ``study letter``, ``study run`` or ``study report``."""
    if args.study_command == "run":
        from gyrocomp import study_points

        size = _size(args)

        def said(state: str, point: "study_points.Point", job_id: str) -> None:
            g = point.spec.gyratory
            print(f"  {state.lower()}: {g.pressure_kpa:g} kPa, {g.speed_rpm:g} rpm, {g.viscosity_cp:g} cP, "
                  f"seed {g.seed} (job {job_id}, point {point.key})", flush=True)

        _, _, failed = study_points.run(client, args.out, args.preset, size, priority=args.priority,
                                        timeout=args.wait_timeout, on_point=said)
        _report_points(args.preset, size, args.out, args.out, None, client.address)
        return exit_codes.JOB_FAILED if failed else exit_codes.OK
    if args.study_command == "letter":
        size = _size(args)
        manifest = studies.submit(client, args.preset, size, priority=args.priority)
        path = args.manifest or (os.path.join(args.out, "manifest.json") if args.out else f"study-letter-{size}.json")
        manifest.save(path)
        print(f"study {manifest.study}, size {size}: {sum(g.points for g in manifest.groups)} points; "
              f"manifest {path}")
        for g in manifest.groups:
            print(f"  {g.name}: sweep {g.sweep_id} ({g.points} points)")
        if not (args.wait or args.out):
            return exit_codes.OK
        counts = studies.wait(client, manifest, timeout=args.wait_timeout, on_progress=_print_counts)
        code = _finish(counts)
        if args.out:
            _report(client, manifest, args.out, None)
        return code
    if args.study_command == "report":
        if args.points:
            return _report_points(args.preset, args.size or "reduced", args.out, args.points, args.tolerance)
        if args.manifest:
            manifest = studies.Manifest.load(args.manifest)
        elif args.sweeps:
            ids = [s.strip() for s in args.sweeps.split(",") if s.strip()]
            manifest = studies.from_sweeps(client, ids, args.preset, args.size)
        else:
            manifest = studies.find(client, args.preset, args.size or "reduced")
        manifest.address = manifest.address or client.address
        if args.wait:
            studies.wait(client, manifest, on_progress=_print_counts)
        _report(client, manifest, args.out, args.tolerance)
        return exit_codes.OK
    print(f"gyrocomp: unknown study command {args.study_command!r}", file=sys.stderr)  # pragma: no cover
    return exit_codes.USAGE  # pragma: no cover
