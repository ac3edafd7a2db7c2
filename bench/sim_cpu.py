"""Runs `gyrocomp-sim` and measures the CPU time of each stage of a gyratory job.

`gyrocomp-sim` prints "stage NAME done: ..." on stderr (flushed) as each
stage of a gyratory job ends (fill, settle, tilt, load_and_gyrate). This
module reads that stream as it comes and, at each such line, reads the
process's own CPU time (user + system, all its threads) from
/proc/PID/stat. The CPU time of a stage is the difference between the marks
at its end and at the end of the stage before it; the whole process's CPU
time comes from getrusage(RUSAGE_CHILDREN) once it has exited.

CPU time, not wall time: the machines this runs on are shared, and a stage's
wall time (the result's stages[].wall_seconds) counts the time another
process held the core. Resolution: one clock tick (10 ms on Linux), and the
few microseconds between the line's flush and the read.

Only the standard library (Linux: /proc).
"""

from __future__ import annotations

import os
import re
import resource
import subprocess
import time
from typing import Mapping, Optional, Sequence

STAGE_LINE = re.compile(r"^stage (\w+) done:")
STAGES = ("fill", "settle", "tilt", "load_and_gyrate")


def parse_proc_stat_cpu(text: str, ticks_per_second: float) -> float:
    """User + system CPU seconds from the text of /proc/PID/stat.

    The second field (the command name) is in parentheses and may contain
    spaces or parentheses itself, so fields are counted after the last ')':
    utime and stime are the 14th and 15th fields of the line."""
    rest = text[text.rindex(")") + 2:].split()
    # rest[0] is field 3 (state); utime is field 14, stime field 15.
    return (int(rest[11]) + int(rest[12])) / ticks_per_second


def process_cpu_seconds(pid: int) -> Optional[float]:
    """CPU seconds the live process `pid` has used, or None if it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            text = f.read()
    except OSError:
        return None
    return parse_proc_stat_cpu(text, float(os.sysconf("SC_CLK_TCK")))


def stage_cpu(marks: Mapping[str, float]) -> dict[str, float]:
    """CPU seconds of each stage from the cumulative marks at their ends.

    A stage whose end, or the end of the stage before it, was not marked is
    left out. Also "settle+tilt": the CPU time before loading (all three
    stages before stage IV)."""
    out: dict[str, float] = {}
    prev = 0.0
    prev_known = True
    for name in STAGES:
        if name in marks and prev_known:
            out[name] = marks[name] - prev
        prev_known = name in marks
        prev = marks.get(name, prev)
    if "tilt" in marks:
        out["settle+tilt"] = marks["tilt"]
    return out


def run_sim(cmd: Sequence[str], stderr_path: os.PathLike | str) -> dict:
    """Runs `cmd` (a gyrocomp-sim command line), its stderr copied to
    `stderr_path`; returns rc, cpu_s (whole process), wall_s, the cumulative
    CPU marks at each stage's end (stage_marks) and each stage's CPU seconds
    (stage_cpu_s)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.monotonic()
    marks: dict[str, float] = {}
    with open(stderr_path, "w") as log:
        proc = subprocess.Popen(list(cmd), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True, bufsize=1)
        assert proc.stderr is not None
        for line in proc.stderr:
            m = STAGE_LINE.match(line)
            if m:
                cpu = process_cpu_seconds(proc.pid)
                if cpu is not None:
                    marks[m.group(1)] = cpu
            log.write(line)
        rc = proc.wait()
    wall_s = time.monotonic() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"rc": rc, "cpu_s": cpu_s, "wall_s": wall_s, "stage_marks": marks,
            "stage_cpu_s": stage_cpu(marks)}
