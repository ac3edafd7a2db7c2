#!/usr/bin/python3
"""A model of gyrocomp's strong and weak scaling over MPI ranks (issue 23):
slabs along the mold axis z, one neighbour-list cell of ghosts on each side,
the wall load passed down a chain of ranks. The formulas and assumptions are
in bench/scaling_model_formulas.md.

usage:
  scaling_model.py model [inputs] [--out-md bench/scaling_model.md] [--out-png bench/scaling_model.png]
      strong scaling to --max-ranks (64) for --strong-n (1e5 1e6), weak
      scaling at N/P = each of those over --max-ranks; a markdown table
      and a PNG plot
  scaling_model.py check [inputs] --measured ranks.json | --cell N:FLUID:PLATE:NS1[:NS2[:GHOST[:COMM_US]]] ...
      the model's 1- and 2-rank predictions for the reference scene
      (bench/peers, 40 mm mold) against measured figures: ranks.json from
      bench/ranks_table.py --json (bench/run_ranks.sh writes it), or cells
      given here
inputs (command line, or --inputs FILE.json with the same names, underscores
for dashes; the command line wins):
  --cost-dry-ns, --cost-wet-ns   ns per particle-step on 1 rank
  --latency-us, --bandwidth-gbps MPI point-to-point figures (bench/mpi_pingpong.cc)
  --allreduce-us, --bcast-us     one stage of a global OR / broadcast (default: the latency)
  --pingpong FILE                read those four from mpi_pingpong's output
  --ghost-fraction-2, --comm-us-2  measured at 2 ranks (check mode shows them
                                 against the model; `model` notes them)
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from dataclasses import dataclass

HERE = os.path.dirname(os.path.abspath(__file__))


# ---------------------------------------------------------------------------
# inputs
# ---------------------------------------------------------------------------

@dataclass
class Inputs:
    cost_dry_ns: float = 48.7      # RESULTS.md, N = 5000, one thread, quiet cores (2026-12-22)
    cost_wet_ns: float = 153.6     # the same run at 100 cP
    latency_us: float = 1.5        # half round trip, 8 bytes (mpi_pingpong, this VM; see --pingpong)
    bandwidth_gbps: float = 1.1    # one-way, 256 KiB messages
    allreduce_us: float | None = None  # one stage of the global OR; None: latency_us
    bcast_us: float | None = None      # one stage of a broadcast; None: latency_us
    d_mm: float = 2.0              # mean diameter
    dmin_ratio: float = 0.8        # diameters uniform in [dmin, dmax] x d
    dmax_ratio: float = 1.2
    skin_mm: float = 0.2           # neighbour-list skin (the reference scene: 0.1 d)
    wet_h_max_d: float = 1.0       # lubrication cut-off h_max in d (0 dry)
    phi: float = 0.6               # solid fraction of the specimen
    aspect: float = 1.0            # specimen height / diameter (strong scaling, weak "H = D")
    mold_diameter_mm: float = 40.0  # the reference scene's mold (check mode)
    doubles_per_ghost: int = 15    # sent per ghost particle per step
    ghost_weight: float = 1.0      # a ghost's compute cost in owned particle-steps
    rebuild_interval: float = 0.0  # steps between neighbour-list rebuilds (0: none, as in the timed runs)
    doubles_per_migrant: int = 30  # a migrating particle: its state and contact histories
    ghost_fraction_2: float | None = None  # measured at 2 ranks (reported, not used by the model)
    comm_us_2: float | None = None

    def mean_volume_mm3(self) -> float:
        # <d^3> for d uniform in [a, b] d: (b^4 - a^4) / (4 (b - a)) d^3
        a, b = self.dmin_ratio, self.dmax_ratio
        return math.pi / 6.0 * (b ** 4 - a ** 4) / (4.0 * (b - a)) * self.d_mm ** 3

    def cell_mm(self, wet: bool) -> float:
        # 2 r_max + h_max + skin
        return self.dmax_ratio * self.d_mm + (self.wet_h_max_d * self.d_mm if wet else 0.0) + self.skin_mm

    def cost_ns(self, wet: bool) -> float:
        return self.cost_wet_ns if wet else self.cost_dry_ns


def read_pingpong(path: str) -> dict[str, float]:
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("pingpong "):
                kv = dict(t.split("=", 1) for t in line.split()[1:] if "=" in t)
                return {"latency_us": float(kv["latency_us"]), "bandwidth_gbps": float(kv["bandwidth_GBps"]),
                        "allreduce_us": float(kv["allreduce_us"]), "bcast_us": float(kv["bcast_us"])}
    raise SystemExit("%s: no 'pingpong ...' line (mpi_pingpong's output)" % path)


# ---------------------------------------------------------------------------
# the model
# ---------------------------------------------------------------------------

@dataclass
class Specimen:
    n: float           # particles
    height_mm: float   # H, the length the slabs cut
    diameter_mm: float


def specimen_aspect(inp: Inputs, n: float) -> Specimen:
    """A specimen of N spheres at phi with height = aspect x diameter."""
    volume = n * inp.mean_volume_mm3() / inp.phi
    d = (4.0 * volume / (math.pi * inp.aspect)) ** (1.0 / 3.0)
    return Specimen(n, inp.aspect * d, d)


def specimen_in_mold(inp: Inputs, n: float, diameter_mm: float, height_mm: float | None = None) -> Specimen:
    """N spheres at phi in a mold of the given diameter (height from phi unless given)."""
    if height_mm is None:
        height_mm = n * inp.mean_volume_mm3() / inp.phi / (math.pi * diameter_mm ** 2 / 4.0)
    return Specimen(n, height_mm, diameter_mm)


@dataclass
class Step:
    """The model's time per step on P ranks, for the slowest rank."""
    ranks: int
    feasible: bool       # every slab at least one cell thick
    layers: int          # cells along z: the most ranks 1-D slabs allow
    slab_cells: float    # slab thickness / cell thickness
    ghost_fraction: float  # ghosts / owned on the rank with most ghosts
    compute_us: float
    ghost_latency_us: float
    ghost_bytes_us: float
    or_us: float
    chain_us: float
    migration_us: float

    @property
    def comm_us(self) -> float:
        return self.ghost_latency_us + self.ghost_bytes_us + self.or_us + self.chain_us + self.migration_us

    @property
    def total_us(self) -> float:
        return self.compute_us + self.comm_us


def ghost_fraction(cell: float, slab: float, ranks: int) -> float:
    """Ghosts / owned on the worst rank: an interior slab has a cell of ghosts on
    both sides (2 c / t), an end slab on one (c / t); 1 rank has none."""
    if ranks == 1:
        return 0.0
    return (2.0 if ranks >= 3 else 1.0) * cell / slab


def model_step(inp: Inputs, spec: Specimen, ranks: int, wet: bool, servo: bool = True) -> Step:
    cell = inp.cell_mm(wet)
    layers = max(1, int(math.floor(spec.height_mm / cell)))
    slab = spec.height_mm / ranks
    gf = ghost_fraction(cell, slab, ranks)
    owned = spec.n / ranks
    compute = owned * (1.0 + inp.ghost_weight * gf) * inp.cost_ns(wet) * 1e-3  # us
    alpha = inp.latency_us
    a_or = inp.allreduce_us if inp.allreduce_us is not None else alpha
    a_bc = inp.bcast_us if inp.bcast_us is not None else alpha
    stages = math.ceil(math.log2(ranks)) if ranks > 1 else 0
    neighbours = min(ranks - 1, 2)
    bytes_per_us = inp.bandwidth_gbps * 1e3  # GB/s = 1e3 bytes/us
    ghosts = gf * owned
    ghost_lat = neighbours * alpha
    ghost_bytes = ghosts * inp.doubles_per_ghost * 8.0 / bytes_per_us
    or_us = stages * a_or
    chain = ((ranks - 1) * alpha + stages * a_bc) if servo else 0.0
    migration = 0.0
    if inp.rebuild_interval > 0 and ranks > 1:
        # at most the particles within half a skin of each boundary cross it
        migrants = neighbours * spec.n / spec.height_mm * 0.5 * inp.skin_mm
        migration = (neighbours * alpha + migrants * inp.doubles_per_migrant * 8.0 / bytes_per_us) \
            / inp.rebuild_interval
    return Step(ranks, ranks <= layers, layers, slab / cell, gf, compute, ghost_lat, ghost_bytes, or_us,
                chain, migration)


def speedup(inp: Inputs, spec: Specimen, ranks: int, wet: bool, servo: bool = True) -> float:
    return model_step(inp, spec, 1, wet, servo).total_us / model_step(inp, spec, ranks, wet, servo).total_us


# ---------------------------------------------------------------------------
# model: tables and plot
# ---------------------------------------------------------------------------

def rank_list(max_ranks: int) -> list[int]:
    out, p = [], 1
    while p <= max_ranks:
        out.append(p)
        p *= 2
    if out[-1] != max_ranks:
        out.append(max_ranks)
    return out


def fmt_input(inp: Inputs) -> list[str]:
    a_or = inp.allreduce_us if inp.allreduce_us is not None else inp.latency_us
    a_bc = inp.bcast_us if inp.bcast_us is not None else inp.latency_us
    lines = [
        "- cost on 1 rank: %.1f ns per particle-step dry, %.1f wet" % (inp.cost_dry_ns, inp.cost_wet_ns),
        "- MPI: latency %.2f us, bandwidth %.2f GB/s, a global-OR stage %.2f us, a broadcast stage %.2f us"
        % (inp.latency_us, inp.bandwidth_gbps, a_or, a_bc),
        "- spheres: d = %.2f mm (uniform %.1f-%.1f d), phi %.2f; skin %.2f mm; cell = 2 r_max + h_max + "
        "skin = %.2f mm dry, %.2f mm wet (h_max = %.1f d)"
        % (inp.d_mm, inp.dmin_ratio, inp.dmax_ratio, inp.phi, inp.skin_mm, inp.cell_mm(False),
           inp.cell_mm(True), inp.wet_h_max_d),
        "- %d doubles per ghost per step; a ghost costs %.2f of an owned particle-step; %s"
        % (inp.doubles_per_ghost, inp.ghost_weight,
           "no rebuilds" if inp.rebuild_interval <= 0 else
           "a rebuild every %.0f steps (%d doubles per migrant)" % (inp.rebuild_interval, inp.doubles_per_migrant)),
    ]
    if inp.ghost_fraction_2 is not None or inp.comm_us_2 is not None:
        lines.append("- measured at 2 ranks: ghost fraction %s, communication %s us per step"
                     % (inp.ghost_fraction_2, inp.comm_us_2))
    return lines


def strong_table(inp: Inputs, ns: list[float], ranks: list[int]) -> list[str]:
    out = ["| N | fluid | D = H, mm | layers (max ranks) | P | slab, cells | ghost fraction | compute us | "
           "comm us (ghost latency + ghost bytes + OR + chain and migration) | step us | ns / particle-step | speed-up | efficiency |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for n in ns:
        spec = specimen_aspect(inp, n)
        for wet in (False, True):
            t1 = model_step(inp, spec, 1, wet).total_us
            for p in ranks:
                s = model_step(inp, spec, p, wet)
                head = "| %.0e | %s | %.1f | %d | %d |" % (n, "wet" if wet else "dry", spec.height_mm, s.layers, p)
                if not s.feasible:
                    out.append(head + " %.2f | - | - | - | - | - | beyond 1-D slabs | - |" % s.slab_cells)
                    continue
                out.append(head + " %.1f | %.3f | %.1f | %.1f (%.1f + %.1f + %.1f + %.1f) | %.1f | %.1f | %.2f | %.2f |" % (
                    s.slab_cells, s.ghost_fraction, s.compute_us, s.comm_us, s.ghost_latency_us,
                    s.ghost_bytes_us, s.or_us, s.chain_us + s.migration_us, s.total_us,
                    1e3 * s.total_us / n, t1 / s.total_us, t1 / s.total_us / p))
    return out


def best_slabs(inp: Inputs, spec: Specimen, wet: bool) -> tuple[int, float]:
    """The rank count with the highest speed-up among the feasible ones, and that speed-up."""
    layers = model_step(inp, spec, 1, wet).layers
    best = max(range(1, layers + 1), key=lambda p: speedup(inp, spec, p, wet))
    return best, speedup(inp, spec, best, wet)


def weak_specimen(inp: Inputs, n0: float, p: int, growth: str) -> Specimen:
    if growth == "aspect":
        return specimen_aspect(inp, n0 * p)
    d0 = specimen_aspect(inp, n0).diameter_mm  # the 1-rank specimen's diameter, kept
    return specimen_in_mold(inp, n0 * p, d0)


def weak_table(inp: Inputs, per_rank: list[float], ranks: list[int]) -> list[str]:
    out = ["| N / P | fluid | specimen | P | N | H, mm | slab, cells | ghost fraction | comm us | step us | "
           "efficiency |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for n0 in per_rank:
        for wet in (False, True):
            for growth, text in (("aspect", "H = D"), ("column", "D fixed, taller")):
                t1 = model_step(inp, weak_specimen(inp, n0, 1, growth), 1, wet).total_us
                for p in ranks:
                    spec = weak_specimen(inp, n0, p, growth)
                    s = model_step(inp, spec, p, wet)
                    head = "| %.0f | %s | %s | %d | %.0f | %.1f |" % (n0, "wet" if wet else "dry", text, p, spec.n,
                                                                    spec.height_mm)
                    if not s.feasible:
                        out.append(head + " %.2f | - | - | - | beyond 1-D slabs |" % s.slab_cells)
                        continue
                    out.append(head + " %.1f | %.3f | %.1f | %.1f | %.2f |" % (
                        s.slab_cells, s.ghost_fraction, s.comm_us, s.total_us, t1 / s.total_us))
    return out


def plot(inp: Inputs, ns: list[float], per_rank: list[float], max_ranks: int, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    ps = np.arange(1, max_ranks + 1)
    styles = {(False,): "-", (True,): "--"}
    colors = ["C0", "C1", "C2", "C3"]
    for i, n in enumerate(ns):
        spec = specimen_aspect(inp, n)
        for wet in (False, True):
            steps = [model_step(inp, spec, int(p), wet) for p in ps]
            t1 = steps[0].total_us
            ok = np.array([s.feasible for s in steps])
            sp = np.array([t1 / s.total_us for s in steps])
            gf = np.array([s.ghost_fraction for s in steps])
            share = np.array([s.comm_us / s.total_us for s in steps])
            label = "N = %.0e, %s (P <= %d)" % (n, "wet" if wet else "dry", steps[0].layers)
            ls = styles[(wet,)]
            ax[0].plot(ps[ok], sp[ok], ls, color=colors[i], label=label)
            if (~ok).any():
                ax[0].plot(ps[ok][-1], sp[ok][-1], "x", color=colors[i], ms=8)
            ax[1].plot(ps[ok], gf[ok], ls, color=colors[i], label=label)
            ax[1].plot(ps[ok], share[ok], ":", color=colors[i], lw=1)
    ax[0].plot(ps, ps, color="0.6", lw=0.8, label="ideal")
    ax[0].set(xscale="log", yscale="log", xlabel="ranks P", ylabel="speed-up over 1 rank",
              title="strong scaling, 1-D slabs (x: last feasible P)")
    ax[0].legend(fontsize=7)
    ax[1].set(xscale="log", xlabel="ranks P", ylabel="ghosts / owned (solid); comm share of the step (dotted)",
              title="ghost fraction and communication")
    ax[1].legend(fontsize=7)
    for i, n0 in enumerate(per_rank):
        for wet in (False, True):
            for growth, ls in (("aspect", "-"), ("column", "-.")):
                t1 = model_step(inp, weak_specimen(inp, n0, 1, growth), 1, wet).total_us
                xs, ys = [], []
                for p in ps:
                    s = model_step(inp, weak_specimen(inp, n0, int(p), growth), int(p), wet)
                    if not s.feasible:
                        break
                    xs.append(p)
                    ys.append(t1 / s.total_us)
                ax[2].plot(xs, ys, ls, color=colors[2 * i + (1 if wet else 0)],
                           label="N/P = %.0f, %s, %s" % (n0, "wet" if wet else "dry",
                                                         "H = D" if growth == "aspect" else "D fixed"))
    ax[2].set(xscale="log", ylim=(0, 1.05), xlabel="ranks P", ylabel="efficiency T(1, n0) / T(P, P n0)",
              title="weak scaling")
    ax[2].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def cmd_model(inp: Inputs, a) -> int:
    ns = [float(x) for x in a.strong_n]
    ranks = rank_list(a.max_ranks)
    per_rank = [n / a.max_ranks for n in ns]
    lines = ["# gyrocomp on MPI ranks: the scaling model (1-D slabs along z)", "",
             "Made by `bench/scaling_model.py model%s`; the formulas: "
             "[scaling_model_formulas.md](scaling_model_formulas.md). Inputs:" % (
                 (" " + " ".join(a.argv_text)) if a.argv_text else ""), ""]
    lines += fmt_input(inp)
    if a.note:
        lines += ["", a.note]
    lines += ["", "Specimen: height = %.1f x diameter at phi %.2f; the servo plate's load chain is on." % (
        inp.aspect, inp.phi), ""]
    lines += ["## Strong scaling", ""] + strong_table(inp, ns, ranks) + [""]
    for n in ns:
        spec = specimen_aspect(inp, n)
        for wet in (False, True):
            best, s = best_slabs(inp, spec, wet)
            layers = model_step(inp, spec, 1, wet).layers
            lines.append("- N = %.0e %s: at most %d slabs (H = %.1f mm / cell %.2f mm); the best 1-D speed-up "
                         "is %.1f at P = %d; the compute alone is bounded by H / (2 w c) = %.1f" % (
                             n, "wet" if wet else "dry", layers, spec.height_mm, inp.cell_mm(wet), s, best,
                             spec.height_mm / (2.0 * inp.ghost_weight * inp.cell_mm(wet))))
    lines += ["", "Beyond `layers` ranks a slab would be thinner than one cell and its ghosts would reach "
              "past the neighbouring rank: 1-D slabs stop scaling there (\"beyond 1-D slabs\"), and well "
              "before it the ghosts, 2 c / t of the owned particles, cost more than the split saves. "
              "More ranks need a 2-D or 3-D decomposition (cut the slabs across as well: the ghost "
              "fraction then falls with the sub-domain's size in every direction, not with its thickness "
              "alone).", ""]
    ref = []
    for n in (5000, 20000):
        h = bed_height_mm(a.peers, n)
        if h is None:
            continue
        spec = specimen_in_mold(inp, n, inp.mold_diameter_mm, h)
        for wet in (False, True):
            for servo in (True, False):
                s1, s2 = model_step(inp, spec, 1, wet, servo), model_step(inp, spec, 2, wet, servo)
                ref.append("| %d | %.1f | %s | %s | %.3f | %.0f | %.1f | %.1f / %.1f | %.2f |" % (
                    n, h, "wet" if wet else "dry", "servo" if servo else "fixed", s2.ghost_fraction,
                    s2.ghost_fraction * n / 2, s2.comm_us, 1e3 * s1.total_us / n, 1e3 * s2.total_us / n,
                    s1.total_us / s2.total_us))
    if ref:
        lines += ["## The reference scene on 2 ranks", "",
                  "What `bench/run_ranks.sh` will measure, as the model sees it: the beds of bench/peers "
                  "(a %.0f mm mold, H the plate height), the 1-rank costs above for every N. Issue 23 "
                  "asks for a speed-up of at least 1.7 at N = 20,000." % inp.mold_diameter_mm, "",
                  "| N | H, mm | fluid | plate | ghost fraction | ghosts a rank | comm us / step "
                  "| ns / particle-step, 1 / 2 ranks | speed-up |",
                  "|---|---|---|---|---|---|---|---|---|"] + ref + [""]
    lines += ["## Weak scaling", "", "N / P fixed at %s (the strong-scaling sizes over %d ranks). \"H = D\": "
              "the specimen grows in every direction (slabs get thinner as P^(-2/3)); \"D fixed, taller\": a "
              "column of the 1-rank specimen's diameter grows in height (slabs keep their thickness; the "
              "load chain grows with P)." % (", ".join("%.0f" % x for x in per_rank), a.max_ranks), ""]
    lines += weak_table(inp, per_rank, ranks) + [""]
    text = "\n".join(lines) + "\n"
    if a.out_md:
        with open(a.out_md, "w", encoding="utf-8") as f:
            f.write(text)
        print("wrote %s" % a.out_md, file=sys.stderr)
    else:
        sys.stdout.write(text)
    if a.out_png:
        plot(inp, ns, per_rank, a.max_ranks, a.out_png)
        print("wrote %s" % a.out_png, file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------
# check: the model against measured 1- and 2-rank figures
# ---------------------------------------------------------------------------

def bed_height_mm(peers: str, n: int) -> float | None:
    path = os.path.join(peers, "data", "dense_%d.plate" % n)
    try:
        with open(path, encoding="utf-8") as f:
            return 1e3 * float(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def parse_cell(text: str) -> dict:
    parts = text.split(":")
    if len(parts) < 4:
        raise SystemExit("--cell %s: expected N:FLUID:PLATE:NS1[:NS2[:GHOST[:COMM_US]]]" % text)
    vals = [float(x) if x not in ("", "-") else None for x in parts[3:]] + [None] * 4
    return {"n": int(parts[0]), "fluid": parts[1], "plate": parts[2], "ns_t1": vals[0], "ns_r2": vals[1],
            "ghost_fraction_r2": vals[2], "comm_us_per_step_r2": vals[3]}


def cmd_check(inp: Inputs, a, explicit: set[str]) -> int:
    cells = []
    if a.measured:
        with open(a.measured, encoding="utf-8") as f:
            m = json.load(f)
        cells += list(m.get("cells", {}).values())
        ping = m.get("pingpong") or {}
        if ping and not a.pingpong:
            for key, src in (("latency_us", "latency_us"), ("bandwidth_gbps", "bandwidth_GBps"),
                             ("allreduce_us", "allreduce_us"), ("bcast_us", "bcast_us")):
                if key not in explicit and src in ping:
                    setattr(inp, key, float(ping[src]))
    cells += [parse_cell(c) for c in a.cell or []]
    if not cells:
        raise SystemExit("check: nothing measured (--measured ranks.json or --cell ...)")
    # The 1-rank cost: given, or the smallest N's 1-rank figure of the same fluid and plate.
    base: dict[tuple[str, str], tuple[int, float]] = {}
    for c in cells:
        one = c.get("ns_r1") or c.get("ns_t1")
        key = (c["fluid"], c["plate"])
        if one and (key not in base or c["n"] < base[key][0]):
            base[key] = (c["n"], one)
    print("# the model against measured figures: the reference scene, a %.0f mm mold" % inp.mold_diameter_mm)
    print()
    for line in fmt_input(inp)[1:]:
        print(line)
    print()
    print("| N | fluid | plate | H, mm | 1 rank: model (cost from) / measured ns | 2 ranks: model / measured ns "
          "| speed-up model / measured | ghost fraction model / measured | comm us model / measured "
          "| ghost weight matching the measured 2 ranks |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    worst1 = worst2 = None
    for c in sorted(cells, key=lambda c: (c["fluid"], c["plate"], c["n"])):
        wet = c["fluid"] == "wet"
        key = (c["fluid"], c["plate"])
        flag = "cost_wet_ns" if wet else "cost_dry_ns"
        given = getattr(inp, flag)
        if flag in explicit or key not in base:
            cost1, src = given, "given"
        else:
            cost1, src = base[key][1], "N = %d" % base[key][0]
        m1 = c.get("ns_r1") or c.get("ns_t1")
        m2 = c.get("ns_r2")
        h = bed_height_mm(a.peers, c["n"])
        spec = specimen_in_mold(inp, c["n"], inp.mold_diameter_mm, h)
        servo = c["plate"] == "servo"
        # 1 rank: the cost carried over from another N (constant cost per particle-step);
        # 2 ranks: from this cell's own 1-rank figure, so that only the split is modelled.
        setattr(inp, flag, cost1)
        p1 = 1e3 * model_step(inp, spec, 1, wet, servo).total_us / c["n"]
        setattr(inp, flag, m1 if m1 else cost1)
        s1 = model_step(inp, spec, 1, wet, servo)
        s2 = model_step(inp, spec, 2, wet, servo)
        setattr(inp, flag, given)
        p2 = 1e3 * s2.total_us / c["n"]
        gm, cm = c.get("ghost_fraction_r2"), c.get("comm_us_per_step_r2")
        weight = "-"
        if m2 and m1:
            comm = cm if cm is not None else s2.comm_us
            compute = m2 * 1e-3 * c["n"] - comm  # us
            owned_cost = c["n"] / 2 * m1 * 1e-3
            gf = gm if gm is not None else s2.ghost_fraction
            weight = "%.2f" % ((compute / owned_cost - 1.0) / gf) if gf > 0 else "-"
            worst2 = max(worst2 or 0.0, abs(p2 / m2 - 1.0))
        carried = src == "given" or base[key][0] != c["n"]  # else p1 is m1 itself
        if m1 and carried:
            worst1 = max(worst1 or 0.0, abs(p1 / m1 - 1.0))

        def pair(model, meas, spec_):
            return "%s / %s" % (format(model, spec_), "-" if meas is None else format(meas, spec_))
        print("| %d | %s | %s | %.1f%s | %.1f (%s) / %s | %s | %s | %s | %s | %s |" % (
            c["n"], c["fluid"], c["plate"], spec.height_mm, "" if h else " (from phi)", p1, src,
            "-" if m1 is None else "%.1f" % m1, pair(p2, m2, ".1f"),
            pair(s1.total_us / s2.total_us, (m1 / m2) if (m1 and m2) else None, ".2f"),
            pair(s2.ghost_fraction, gm, ".3f"), pair(s2.comm_us, cm, ".1f"), weight))
    print()
    print("1 rank: the model takes the cost per particle-step as constant in N, so it carries the "
          "smallest N's 1-rank figure to the larger N (the row of the smallest N matches by "
          "construction); 2 ranks: the model starts from the cell's own 1-rank figure (1 rank under "
          "mpirun where measured, else 1 thread), so it checks the split alone. The servo plate's load "
          "chain is counted on the servo scene only. Largest relative error of a predicted ns per "
          "particle-step: %s on 1 rank, %s on 2 ranks (-: nothing to compare)." % (
              "-" if worst1 is None else "%.0f%%" % (100 * worst1),
              "-" if worst2 is None else "%.0f%%" % (100 * worst2)))
    worst = max(worst1 or 0.0, worst2 or 0.0)
    if a.tolerance is not None and worst > a.tolerance:
        print("check: the model is off by more than %.0f%%" % (100 * a.tolerance), file=sys.stderr)
        return 1
    return 0


# ---------------------------------------------------------------------------

def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("model", "check"))
    ap.add_argument("--inputs", help="a JSON file of inputs (names as the options, with underscores)")
    ap.add_argument("--pingpong", help="mpi_pingpong's output (latency, bandwidth, OR, broadcast)")
    for name, f in Inputs.__dataclass_fields__.items():
        ap.add_argument("--" + name.replace("_", "-"), type=float if f.type != "int" else int, dest=name,
                        default=None)
    ap.add_argument("--strong-n", nargs="+", default=["1e5", "1e6"], help="particle counts (model)")
    ap.add_argument("--max-ranks", type=int, default=64)
    ap.add_argument("--out-md", help="markdown output (model; default: stdout)")
    ap.add_argument("--out-png", help="plot (model)")
    ap.add_argument("--note", help="a line on where the inputs come from (model: printed under them)")
    ap.add_argument("--measured", help="ranks.json of bench/ranks_table.py --json (check)")
    ap.add_argument("--cell", action="append", help="N:FLUID:PLATE:NS1[:NS2[:GHOST[:COMM_US]]] (check)")
    ap.add_argument("--peers", default=os.path.join(HERE, "peers"),
                    help="the beds' folder, for the plate heights (check)")
    ap.add_argument("--tolerance", type=float, help="check: fail above this relative error (e.g. 0.15)")
    a = ap.parse_args(argv)

    inp = Inputs()
    explicit: set[str] = set()
    if a.inputs:
        with open(a.inputs, encoding="utf-8") as f:
            for k, v in json.load(f).items():
                if k not in Inputs.__dataclass_fields__:
                    raise SystemExit("%s: unknown input %s" % (a.inputs, k))
                setattr(inp, k, v)
                explicit.add(k)
    if a.pingpong:
        for k, v in read_pingpong(a.pingpong).items():
            setattr(inp, k, v)
            explicit.add(k)
    for k in Inputs.__dataclass_fields__:
        v = getattr(a, k)
        if v is not None:
            setattr(inp, k, v)
            explicit.add(k)
    a.argv_text, skip = [], False
    for x in argv[1:]:
        if skip or x.startswith("--out-") or x == "--note":
            skip = x in ("--out-md", "--out-png", "--note")
            continue
        a.argv_text.append(x)
    if a.mode == "model":
        return cmd_model(inp, a)
    return cmd_check(inp, a, explicit)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
