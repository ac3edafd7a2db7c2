"""``python3 -m gyrocomp``: the command-line client, as the C++ ``gyrocomp``.

Commands: submit, watch, wait, list, show, result, fit, cancel, delete,
sweep, server-info, plot, snapshot, picture, study (gyrocomp.study_cli). Exit codes are those of :mod:`gyrocomp.exit_codes`.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Optional, Sequence, TextIO

from google.protobuf import json_format

from gyrocomp import exit_codes, study_cli
from gyrocomp.client import Client, raise_for_state
from gyrocomp.errors import GyrocompError, NotFound
from gyrocomp.job import Job, Progress, StateChanged
from gyrocomp.result import Result, write_csv
from gyrocomp.spec import describe, gyratory_value

EPILOG = """\
examples:
  python3 -m gyrocomp submit --pressure 100kPa --speed 30rpm --viscosity 100cP --duration 0.2s --watch
  python3 -m gyrocomp submit --spec docs/examples/gyratory_small.json --set seed=2
  python3 -m gyrocomp result JOB_ID --csv curve.csv
  python3 -m gyrocomp sweep --spec base.json --pressures 10kPa,100kPa --speeds 30rpm --wait
  python3 -m gyrocomp plot ID1 ID2 --x T_tilde --out curves.png
  python3 -m gyrocomp snapshot ID --at 0.1s --vtk t0.1.vtp --lammps t0.1.dump
  python3 -m gyrocomp picture ID --section section.png --stages stages.png
  python3 -m gyrocomp study letter --quick --wait --out /tmp/study

exit codes (as the C++ gyrocomp): 0 ok, 1 other error, 2 job failed, 3 job
cancelled, 4 not found, 5 refused by the server (invalid spec or argument, a
limit, a missing or wrong token), 64 usage, 69 daemon unavailable.
environment: GYROCOMP_ADDRESS (default 127.0.0.1:50051), GYROCOMP_TOKEN.
"""

# --flag: (parameter of Client.submit, help).
UNIT_FLAGS = {
    "pressure": "sigma_n, e.g. 100kPa (Pa, kPa, MPa, bar)",
    "speed": "gyration speed n, e.g. 30rpm (rpm, rps)",
    "viscosity": "fluid viscosity eta_f, e.g. 100cP (cP, mPa s, Pa s); 0 = dry",
    "angle": "tilt theta, e.g. 0.25deg (deg, rad)",
    "particles": "particle count N",
    "gyrations": "stop after this many gyrations",
    "duration": "stop after this much gyration time, e.g. 0.2s (s, ms)",
    "sample_interval": "curve sampling interval, e.g. 2ms",
    "seed": "random seed of the packing",
    "ranks": "MPI ranks that run the job together (default 1; the server's max-ranks-per-job at most)",
}


class UsageError(Exception):
    """A bad command line (exit 64)."""


class Parser(argparse.ArgumentParser):
    """argparse with exit code 64 for a bad command line."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(exit_codes.USAGE, f"{self.prog}: error: {message}\n")


def _params(args: argparse.Namespace) -> dict[str, Any]:
    params: dict[str, Any] = {}
    for name in UNIT_FLAGS:
        value = getattr(args, name, None)
        if value is not None:
            params[name] = value
    for item in getattr(args, "set", None) or []:
        field, sep, value = item.partition("=")
        if not sep:
            raise UsageError(f"--set wants FIELD=VALUE, got {item!r}")
        params[field.strip()] = value.strip()
    return params


def _add_spec_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--spec", metavar="FILE", help="JSON job spec (docs/spec.md); flags override it")
    for name, text in UNIT_FLAGS.items():
        parser.add_argument("--" + name.replace("_", "-"), dest=name, metavar="VALUE", help=text)
    parser.add_argument("--set", action="append", metavar="FIELD=VALUE",
                        help="any gyratory field, e.g. --set stiffness_scale=0.01 (repeatable)")
    parser.add_argument("--priority", type=int, default=0, help="higher runs first (default 0)")
    parser.add_argument("--request-id", help="makes a retried submit idempotent")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="python3 -m gyrocomp", description="Client of gyrocompd, the gyratory-compaction service.",
                    epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--address", help="host:port of gyrocompd (default $GYROCOMP_ADDRESS or 127.0.0.1:50051)")
    parser.add_argument("--token", help="bearer token (default $GYROCOMP_TOKEN)")
    parser.add_argument("--tls", action="store_true", help="connect over TLS")
    parser.add_argument("--ca", metavar="FILE", help="PEM root certificates for TLS (implies --tls)")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds per call (default 30)")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    commands.required = True

    p = commands.add_parser("submit", help="queue a job (prints its id)")
    _add_spec_flags(p)
    p.add_argument("--watch", action="store_true", help="then watch it to the end")
    p.add_argument("--json", action="store_true", help="print the job as JSON")

    p = commands.add_parser("watch", help="follow a job's progress to the end")
    p.add_argument("id")
    p.add_argument("--from", dest="from_sample", type=int, default=0, metavar="INDEX", help="first sample index")

    p = commands.add_parser("wait", help="wait until a job is finished")
    p.add_argument("id")
    p.add_argument("--wait-timeout", type=float, default=None, metavar="S", help="give up after S seconds")

    p = commands.add_parser("list", help="list jobs")
    p.add_argument("--state", help="QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED")
    p.add_argument("--sweep", help="only this sweep's points")
    p.add_argument("--json", action="store_true")

    p = commands.add_parser("show", help="one job")
    p.add_argument("id")
    p.add_argument("--json", action="store_true")

    p = commands.add_parser("result", help="a job's result: summary, --csv or --json")
    p.add_argument("id")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--csv", metavar="PATH", help="the curve as CSV ('-': stdout)")
    group.add_argument("--gyrations-csv", metavar="PATH", help="the per-gyration table as CSV ('-': stdout)")
    group.add_argument("--json", action="store_true", help="the whole result as JSON")

    p = commands.add_parser("fit", help="a job's fitted compaction laws")
    p.add_argument("id")
    p.add_argument("--json", action="store_true")

    p = commands.add_parser("cancel", help="cancel a job")
    p.add_argument("id")
    p.add_argument("--wait", action="store_true", help="until it is finished")

    p = commands.add_parser("delete", help="delete a finished job")
    p.add_argument("id")

    p = commands.add_parser("sweep", help="submit a sweep over pressures, speeds and viscosities")
    _add_spec_flags(p)
    p.add_argument("--pressures", help="e.g. 10kPa,100kPa,1MPa")
    p.add_argument("--speeds", help="e.g. 3rpm,30rpm")
    p.add_argument("--viscosities", help="e.g. 0cP,100cP")
    p.add_argument("--wait", action="store_true", help="until every point is finished")

    p = commands.add_parser("server-info", help="the daemon's version, limits and load")
    p.add_argument("--json", action="store_true")

    p = commands.add_parser("plot", help="write a PNG of one or more results")
    p.add_argument("ids", nargs="*", metavar="ID", help="job ids")
    p.add_argument("--sweep", help="plot a sweep's succeeded points (with or instead of ids)")
    p.add_argument("--kind", choices=["curve", "collapse", "histogram", "fits"], default="curve")
    p.add_argument("--x", choices=["t", "T_hat", "T_tilde", "gyrations"], default="T_tilde",
                   help="abscissa of --kind curve (default T_tilde)")
    p.add_argument("--linear", action="store_true", help="linear rather than logarithmic time axis")
    p.add_argument("--out", required=True, metavar="FILE.png")

    p = commands.add_parser("snapshot", help="list a job's snapshots, or write them for ParaView / OVITO")
    p.add_argument("id")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--at", metavar="TIME", help="the stage IV snapshot asked for at this time, e.g. 0.1s")
    which.add_argument("--index", type=int, help="the snapshot of this index")
    which.add_argument("--stage", choices=["fill", "settle", "tilt"], help="the one at the end of this stage")
    which.add_argument("--all", action="store_true", help="every snapshot (the default for .pvd and dumps)")
    p.add_argument("--vtk", metavar="PATH", help="PATH.vtp (one snapshot, with _contacts and _walls) or PATH.pvd (series)")
    p.add_argument("--lammps", metavar="PATH", help="a LAMMPS text dump, one frame per snapshot (contacts in PATH_contacts)")

    p = commands.add_parser("picture", help="PNG pictures of the specimen from a job's snapshots")
    p.add_argument("id")
    p.add_argument("--section", metavar="FILE.png", help="a vertical section through the axis")
    p.add_argument("--at", metavar="TIME", help="the section's stage IV snapshot (default: the last one)")
    p.add_argument("--color", choices=["normal_force", "displacement"], default="normal_force",
                   help="colour the cut spheres by their summed contact normal force, or by their vertical "
                        "displacement since loading (t = 0)")
    p.add_argument("--stages", metavar="FILE.png", help="the four stages side by side")

    p = commands.add_parser("compactor", help="a gyratory job's per-gyration export as a compactor writes one")
    p.add_argument("id")
    p.add_argument("--binder-content", type=float, metavar="PERCENT",
                   help="binder content P_b, %% of the mix's mass: adds %%Gmm (docs/lab.md)")
    p.add_argument("--binder-gravity", type=float, default=1.03, help="G_b (default 1.03)")
    p.add_argument("--aggregate-gravity", type=float, help="G_sb (default: the spec's density / 1000)")
    p.add_argument("--csv", metavar="PATH", help="the table as CSV ('-': stdout); the summary goes to stderr")

    study_cli.add_parser(commands)
    return parser


def _job_json(job: Job) -> str:
    return json_format.MessageToJson(job.proto, preserving_proto_field_name=True)


def _print_progress(event: Progress | StateChanged, out: TextIO) -> None:
    if isinstance(event, StateChanged):
        reason = f": {event.failure_reason}" if event.failure_reason else ""
        print(f"state {event.state}{reason}", file=out, flush=True)
    else:
        print(f"{100 * event.fraction_done:5.1f}%  sample {event.index}  t={event.t:.4g} s  "
              f"N={event.gyrations:.3f}  phi={event.phi:.4f}  p={event.pressure / 1e3:.3g} kPa",
              file=out, flush=True)


def _watch(client: Client, job_id: str, from_sample: int = 0) -> int:
    for event in client.watch(job_id, from_sample=from_sample):
        _print_progress(event, sys.stdout)
    job = client.get(job_id)
    raise_for_state(job)
    return exit_codes.OK


def _summary(result: Result) -> str:
    lines = [f"job {result.job_id}: {result.status}" + (f" ({result.stop_reason})" if result.stop_reason else "")]
    if result.failure:
        lines.append(f"failure: {result.failure}")
    if len(result):
        lines.append(f"samples: {len(result)}, t = {result.t[-1]:.4g} s, N = {result.gyrations[-1]:.3f}, "
                     f"phi: {result.phi[0]:.4f} -> {result.phi[-1]:.4f}")
    lines.append(f"particles: {result.particle_count}, steps: {result.stats.steps}, "
                 f"wall: {result.stats.wall_seconds:.2f} s, {result.stats.ns_per_particle_step:.1f} ns/particle-step")
    if result.fits:
        lines.append(f"best fit: {result.best_fit or 'none identifiable'}")
    return "\n".join(lines)


def _fit_table(result: Result) -> str:
    rows = [f"{'law':<22} {'status':<16} {'R^2':>8} {'RMSE':>10} {'AIC':>10}  parameters (± SE)"]
    for fit in result.fits.values():
        params = ", ".join(f"{k}={v:.4g}±{fit.standard_errors[k]:.2g}" for k, v in fit.parameters.items())
        if fit.solved:
            scores = f"{fit.r_squared:8.4f} {fit.rmse:10.3g} {fit.aic:10.4g}"
        else:  # no solution: no scores to show, only why
            scores = f"{'-':>8} {'-':>10} {'-':>10}"
            params = fit.message
        rows.append(f"{fit.law:<22} {fit.status:<16} {scores}  {params}")
        if fit.solved and not fit.identifiable and fit.message:
            rows.append(f"{'':<22} {fit.message}")
    rows.append(f"best: {result.best_fit or 'none'}; fits use t >= {result.fit_start:.4g} s")
    for name, creep in (("whole", result.creep), ("core", result.core_creep)):
        if creep is not None and creep.points >= 3:
            rows.append(f"creep d phi / d ln t ({name}), t = {creep.window[0]:.3g}..{creep.window[1]:.3g} s: "
                        f"{creep.slope:.3g} ± {creep.standard_error:.2g}")
    return "\n".join(rows)


def _write_table(result: Result, path: str, table: str) -> None:
    if path == "-":
        write_csv(result, sys.stdout, table)
    else:
        result.to_csv(path, table)


def _snapshot_command(client: Client, args: argparse.Namespace) -> int:
    from gyrocomp import snapshot as snapshots_io

    single = args.at is not None or args.index is not None or args.stage is not None
    if args.vtk and not args.vtk.endswith((".vtp", ".pvd")):
        raise UsageError(f"--vtk {args.vtk}: allowed a .vtp file (one snapshot) or a .pvd file (a series)")
    if args.vtk and args.vtk.endswith(".vtp") and not single:
        raise UsageError(f"--vtk {args.vtk}: a .vtp file holds one snapshot: choose it with --at, --index or "
                         "--stage, or give a .pvd path for the series")
    if args.vtk and args.vtk.endswith(".pvd") and single:
        raise UsageError(f"--vtk {args.vtk}: a .pvd series takes every snapshot; give a .vtp path for one")
    if not args.vtk and not args.lammps:
        if single:
            raise UsageError("say what to write: --vtk PATH.vtp and/or --lammps PATH.dump")
        print(f"{'INDEX':>5}  {'STAGE':<16} {'T_S':>10} {'PARTICLES':>9} {'CONTACTS':>8} {'STORED_KB':>9}")
        for info in client.snapshots(args.id):
            print(f"{info.index:>5}  {info.stage:<16} {info.scheduled_time:>10.4g} {info.particles:>9} "
                  f"{info.contacts:>8} {info.stored_bytes / 1024:>9.1f}")
        return exit_codes.OK
    if single:
        chosen = [client.snapshot(args.id, at=args.at, index=args.index, stage=args.stage)]
    else:
        chosen = client.all_snapshots(args.id)
        if not chosen:
            raise NotFound(f"job {args.id} has no snapshots (its spec asks for them: snapshot_times, "
                                "snapshot_interval, snapshot_stages; docs/snapshots.md)")
    written: list[str] = []
    if args.vtk:
        written += (snapshots_io.write_vtk_series(chosen, args.vtk) if args.vtk.endswith(".pvd")
                    else snapshots_io.write_vtk(chosen[0], args.vtk))
    if args.lammps:
        written += snapshots_io.write_lammps(chosen, args.lammps)
    print("\n".join(written))
    return exit_codes.OK


def _stage_labels(client: Client, job_id: str) -> dict[str, str]:
    """What each stage's panel says of the spec."""
    job = client.get(job_id)
    # The daemon's effective spec has every default filled in; the spec alone, what it sets.
    spec = job.effective_spec if job.effective_spec.HasField("gyratory") else job.spec
    if not spec.HasField("gyratory"):
        return {}
    tilt, pressure, speed = (gyratory_value(spec, name) for name in ("tilt_deg", "pressure_kpa", "speed_rpm"))
    return {"tilt": f"theta = {describe(tilt)} deg (too small to see)",
            "load_and_gyrate": f"{describe(pressure)} kPa, {describe(speed)} rpm"}


def _picture_command(client: Client, args: argparse.Namespace) -> int:
    from gyrocomp import pictures

    if not args.section and not args.stages:
        raise UsageError("picture wants --section FILE.png and/or --stages FILE.png")
    infos = client.snapshots(args.id)
    timed = [i for i in infos if i.stage in ("load_and_gyrate", "free_scene")]
    if args.section:
        if args.at is not None:
            snap = client.snapshot(args.id, at=args.at)
        elif timed:
            snap = client.snapshot(args.id, index=timed[-1].index)
        else:
            raise NotFound(f"job {args.id} has no stage IV snapshots to draw (its spec's snapshot_times or "
                                "snapshot_interval asks for them; docs/snapshots.md)")
        reference = None
        if args.color == "displacement":
            start = [i for i in timed if i.scheduled_time == 0.0]
            if not start:
                raise NotFound(f"job {args.id} has no snapshot at t = 0 to measure displacements from "
                                    "(add 0 to its snapshot_times)")
            reference = client.snapshot(args.id, index=start[0].index)
        print(pictures.plot_section(snap, args.section, color=args.color, reference=reference))
    if args.stages:
        print(pictures.plot_stages(client.all_snapshots(args.id), args.stages,
                                   labels=_stage_labels(client, args.id)))
    return exit_codes.OK


def run(args: argparse.Namespace) -> int:
    """Runs one parsed command; raises GyrocompError and friends."""
    client = Client(args.address, token=args.token, tls=args.tls or bool(args.ca),
                    root_certificates=args.ca, timeout=args.timeout)
    with client:
        command = args.command
        if command == "submit":
            job = client.submit(args.spec, priority=args.priority, request_id=args.request_id, **_params(args))
            print(_job_json(job) if args.json else job.id, flush=True)
            return _watch(client, job.id) if args.watch else exit_codes.OK
        if command == "watch":
            return _watch(client, args.id, args.from_sample)
        if command == "wait":
            job = client.wait(args.id, timeout=args.wait_timeout)
            print(job)
            return exit_codes.OK
        if command == "list":
            jobs = client.list_jobs(state=args.state, sweep_id=args.sweep)
            if args.json:
                print(json.dumps([json.loads(_job_json(j)) for j in jobs], indent=2))
            else:
                for job in jobs:
                    print(job)
            return exit_codes.OK
        if command == "show":
            job = client.get(args.id)
            print(_job_json(job) if args.json else job)
            return exit_codes.OK
        if command in ("result", "fit"):
            result = client.result(args.id)
            if command == "fit":
                if args.json:
                    print(json_format.MessageToJson(result.gyratory.fits, preserving_proto_field_name=True))
                else:
                    print(_fit_table(result))
            elif args.json:
                print(json_format.MessageToJson(result.proto, preserving_proto_field_name=True))
            elif args.csv:
                _write_table(result, args.csv, "curve")
            elif args.gyrations_csv:
                _write_table(result, args.gyrations_csv, "gyrations")
            else:
                print(_summary(result))
            return exit_codes.OK
        if command == "cancel":
            job = client.cancel(args.id)
            if args.wait:
                job = client.wait(job, check=False)
            print(job)
            return exit_codes.OK
        if command == "delete":
            client.delete(args.id)
            return exit_codes.OK
        if command == "sweep":
            sweep = client.sweep(args.spec, args.pressures, args.speeds, args.viscosities,
                                 priority=args.priority, request_id=args.request_id, **_params(args))
            print(sweep.id)
            for jid in sweep.job_ids:
                print(f"  {jid}")
            if args.wait:
                sweep = client.wait_sweep(sweep)
                c = sweep.counts
                print(f"done: {c.succeeded} succeeded, {c.failed} failed, {c.cancelled} cancelled")
                if c.failed:
                    return exit_codes.JOB_FAILED
                if c.cancelled:
                    return exit_codes.JOB_CANCELLED
            return exit_codes.OK
        if command == "server-info":
            info = client.server_info()
            if args.json:
                print(json.dumps({k: (v.isoformat() if hasattr(v, "isoformat") else
                                      v.__dict__ if hasattr(v, "__dict__") else v)
                                  for k, v in info.__dict__.items()}, indent=2))
            else:
                c = info.job_counts
                print(f"gyrocompd {info.version} at {client.address}, started {info.start_time}, "
                      f"{info.workers} workers\nlimits: {info.max_particles} particles, "
                      f"{info.max_duration_s:g} s, {info.max_queue} queued, {info.max_request_bytes} bytes, "
                      f"{info.max_particle_steps:g} particle-steps, {info.max_result_rows} result rows, "
                      f"{info.max_ranks_per_job} MPI ranks per job\n"
                      f"jobs: {c.queued} queued, {c.running} running, {c.succeeded} succeeded, "
                      f"{c.failed} failed, {c.cancelled} cancelled")
            return exit_codes.OK
        if command == "plot":
            from gyrocomp import plot  # matplotlib only when plotting

            if not args.ids and not args.sweep:
                raise UsageError("plot wants job ids or --sweep")
            results = [client.result(i) for i in args.ids]
            if args.sweep:
                results += client.sweep_results(args.sweep)
            options: dict[str, Any] = {"logx": not args.linear}
            if args.kind == "curve":
                options["x"] = args.x
            if args.kind == "histogram":
                options.pop("logx")
            print(plot.plot(results, args.kind, args.out, **options))
            return exit_codes.OK
        if command == "snapshot":
            return _snapshot_command(client, args)
        if command == "picture":
            return _picture_command(client, args)
        if command == "compactor":
            from gyrocomp import lab

            export = lab.compactor_export(client.result(args.id), args.binder_content, args.binder_gravity,
                                          args.aggregate_gravity)
            if args.csv:
                if args.csv == "-":
                    export.write_csv(sys.stdout)
                else:
                    with open(args.csv, "w", encoding="utf-8") as file:
                        export.write_csv(file)
                print(export.summary(), file=sys.stderr)
            else:
                export.write_csv(sys.stdout)
                print(export.summary())
            return exit_codes.OK
        if command == "study":
            return study_cli.run(client, args)
    raise UsageError(f"unknown command {command!r}")  # pragma: no cover


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The entry point: parses ``argv``, runs it, and returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return run(args)
    except UsageError as error:
        print(f"gyrocomp: {error}", file=sys.stderr)
        return exit_codes.USAGE
    except GyrocompError as error:
        print(f"gyrocomp: {error.message.rstrip()}", file=sys.stderr)
        return error.exit_code
    except FileNotFoundError as error:
        print(f"gyrocomp: {error.strerror}: {error.filename}", file=sys.stderr)
        return exit_codes.USAGE
    except ValueError as error:  # a bad unit or parameter
        print(f"gyrocomp: {error}", file=sys.stderr)
        return exit_codes.USAGE
    except KeyboardInterrupt:
        return 130
