"""The rules that score the letter's findings after the loading transient, on
synthetic data: each gets data that agrees, data that disagrees, and (F4) a
flat plateau that must not agree. No daemon."""

from __future__ import annotations

import dataclasses
import json
import math
import os

import numpy as np
import pytest

from gyrocomp import study_findings as sf

RNG = np.random.default_rng(7)
X = np.geomspace(10, 1000, 120)  # T_hat or T_tilde over the window after the transient


def _log(offset: float, slope: float = 0.01, x: np.ndarray = X, noise: float = 0.0) -> sf.Curve:
    return x, 0.57 + slope * np.log10(x) + offset + noise * RNG.standard_normal()


def _seeds(offset: float, seeds: int = 3, scatter: float = 0.0005, **kw) -> list[sf.Curve]:
    """Replicates of one point: the same curve shifted by a packing scatter."""
    return [_log(offset + scatter * (k - (seeds - 1) / 2), **kw) for k in range(seeds)]


# Helpers --------------------------------------------------------------------------------------------

def test_after_cuts_the_window():
    t = np.linspace(0, 1, 11)
    x, y = sf.after(t, t * 10, t * 2, 0.5)
    assert x[0] == pytest.approx(5) and len(x) == 6 and y[-1] == pytest.approx(2)


def test_levels_mean_and_seed_se():
    lv = sf.levels({1.0: [_log(0.0), _log(0.002)], 2.0: [_log(0.01), _log(0.012)]})
    assert lv.valid and lv.replicated and lv.seeds == [2, 2]
    assert lv.rms() == pytest.approx(0.01, abs=1e-9)
    # SE of a mean of two values 0.002 apart: 0.001; of the spread: sqrt(2) x 0.001.
    assert lv.rms_se() == pytest.approx(math.sqrt(2) * 0.001, rel=1e-6)
    one = sf.levels({1.0: [_log(0.0)], 2.0: [_log(0.01)]})
    assert not one.replicated and math.isnan(one.rms_se())
    assert one.noise()[0] == sf.MERGE_TOLERANCE and "one seed" in one.noise()[1]


def test_power_law_exponent_and_ci():
    n = np.array([10, 30, 100, 300, 10, 30, 100, 300], dtype=float)
    slope = 1e-3 * (n / 30) ** 0.5 * (1 + 0.01 * np.array([1, -1, 1, -1, -1, 1, -1, 1]))
    law = sf.power_law(n, slope, 0.02 * slope)
    assert law.exponent == pytest.approx(0.5, abs=0.01) and law.ci[0] < 0.5 < law.ci[1]
    flat = sf.power_law(n, np.full(8, 1e-3) * (1 + 0.05 * np.array([1, -1, 1, -1, -1, 1, -1, 1])), np.full(8, 1e-4))
    assert flat.ci[0] < 0 < flat.ci[1]
    dropped = sf.power_law([10, 30, 100], [1e-3, -1e-4, 1e-3], [1e-4] * 3)
    assert dropped.dropped == 1 and math.isnan(dropped.exponent)
    assert sf.t975(1) == pytest.approx(12.706) and sf.t975(11) == pytest.approx(2.228) and sf.t975(100) == 1.96


# F1 ---------------------------------------------------------------------------------------------------

PRESSURES = {10.0: _seeds(-0.02), 100.0: _seeds(0.0), 1000.0: _seeds(0.02)}
FLAT_CREEP = {n: [(1e-3 * (1 + 0.03 * k), 5e-5) for k in (-1, 0, 1)] for n in (10.0, 30.0, 100.0, 300.0)}


def test_f1_agrees_when_speed_hardly_matters():
    speeds = {n: _seeds(0.0005 * i) for i, n in enumerate((10.0, 30.0, 100.0, 300.0))}
    v = sf.speed_rule(speeds, PRESSURES, FLAT_CREEP)
    assert v.verdict == sf.AGREE, v.reason
    assert v.values["ratio"] < sf.SPEED_RATIO_AGREE
    assert v.values["creep_exponent_ci"][0] < 0 < v.values["creep_exponent_ci"][1]


def test_f1_disagrees_when_speed_matters_like_pressure():
    speeds = {n: _seeds(0.01 * i) for i, n in enumerate((10.0, 30.0, 100.0, 300.0))}
    v = sf.speed_rule(speeds, PRESSURES, FLAT_CREEP)
    assert v.verdict == sf.DISAGREE and v.values["ratio"] > sf.SPEED_RATIO_DISAGREE, v.reason


def test_f1_disagrees_when_the_creep_slope_follows_speed():
    speeds = {n: _seeds(0.0005 * i) for i, n in enumerate((10.0, 30.0, 100.0, 300.0))}
    creep = {n: [(1e-3 * (n / 30) ** 0.8 * (1 + 0.03 * k), 5e-5) for k in (-1, 0, 1)] for n in speeds}
    v = sf.speed_rule(speeds, PRESSURES, creep)
    assert v.verdict == sf.DISAGREE and "creep" in v.reason
    assert v.values["creep_exponent"] == pytest.approx(0.8, abs=0.05)


def test_f1_needs_the_gyration_to_drive_the_creep():
    speeds = {n: _seeds(0.0005 * i) for i, n in enumerate((10.0, 30.0, 100.0, 300.0))}
    driven = sf.speed_rule(speeds, PRESSURES, FLAT_CREEP, upright=(30.0, 1e-4, 5e-5))
    assert driven.verdict == sf.AGREE and driven.values["gyration_driven"] is True, driven.reason
    assert "upright" in driven.reason
    # The upright mold creeps as fast as the gyrating one: speed independence says nothing.
    slope = np.mean([s for s, _ in FLAT_CREEP[30.0]])
    trivial = sf.speed_rule(speeds, PRESSURES, FLAT_CREEP, upright=(30.0, slope, 5e-5))
    assert trivial.verdict == sf.CANNOT_TELL and trivial.values["gyration_driven"] is False
    assert "upright mold creeps about as fast" in trivial.reason
    # No gyrating run at the control's speed: the control is reported, not judged.
    alone = sf.speed_rule(speeds, PRESSURES, FLAT_CREEP, upright=(3.0, 1e-4, 5e-5))
    assert alone.values["gyration_driven"] is None and alone.verdict == sf.AGREE


def test_f1_cannot_tell_without_a_pressure_effect_or_a_second_curve():
    speeds = {n: _seeds(0.0) for n in (10.0, 30.0)}
    tiny = {10.0: _seeds(0.0), 1000.0: _seeds(0.0002)}
    assert sf.speed_rule(speeds, tiny).verdict == sf.CANNOT_TELL
    assert sf.speed_rule({30.0: _seeds(0.0)}, PRESSURES).verdict == sf.CANNOT_TELL


def test_f1_with_one_seed_says_so():
    speeds = {n: [_log(0.0003 * i)] for i, n in enumerate((10.0, 30.0, 100.0))}
    pressures = {p: [c[0]] for p, c in PRESSURES.items()}
    v = sf.speed_rule(speeds, pressures)
    assert v.verdict == sf.AGREE and "SE unknown" in v.reason


# F2 ---------------------------------------------------------------------------------------------------

def _merging(merge_phi: float, seeds: int = 3, x: np.ndarray = X) -> dict:
    """Viscosity curves apart by 0.02 exp(-x / 50), about 0.0003 at x = 200; each curve is
    merge_phi at x = 200 and rises 0.01 a decade."""
    out = {}
    for k, eta in enumerate((1.0, 100.0, 1000.0)):
        base = merge_phi + 0.01 * np.log10(x / 200)
        out[eta] = [(x, base - k * 0.01 * np.exp(-x / 50) + 2e-4 * (s - 1)) for s in range(seeds)]
    return out


def test_f2_agrees_with_a_merge_near_059():
    v = sf.merge_rule({100.0: _merging(0.59), 600.0: _merging(0.595)},
                      {100.0: _merging(0.60), 600.0: _merging(0.605)})
    assert v.verdict == sf.AGREE, v.reason
    m = v.values["whole"]["100kPa"]
    assert m["merged"] and not m["always"] and abs(m["phi"] - 0.59) < 0.01 and m["replicated"]
    assert v.values["core"]["100kPa"]["merged"]


def test_f2_disagrees_with_a_merge_far_from_059():
    v = sf.merge_rule({100.0: _merging(0.54), 600.0: _merging(0.545)})
    assert v.verdict == sf.DISAGREE, v.reason


def test_f2_disagrees_when_the_pressures_merge_at_different_phi():
    v = sf.merge_rule({100.0: _merging(0.575), 600.0: _merging(0.605)})
    assert v.verdict == sf.DISAGREE and "different phi" in v.reason, v.reason


def test_f1_cannot_tell_between_the_thresholds():
    speeds = {n: _seeds(0.007 * i) for i, n in enumerate((10.0, 30.0, 100.0))}  # ratio 0.014 / 0.04
    v = sf.speed_rule(speeds, PRESSURES, FLAT_CREEP)
    assert sf.SPEED_RATIO_AGREE < v.values["ratio"] < sf.SPEED_RATIO_DISAGREE
    assert v.verdict == sf.CANNOT_TELL and "between" in v.reason


def test_f2_disagrees_when_still_apart_beyond_059():
    apart = {eta: [(X, 0.58 + 0.01 * np.log10(X) + 0.01 * k + 2e-4 * s) for s in range(3)]
             for k, eta in enumerate((1.0, 100.0))}
    v = sf.merge_rule({100.0: apart})
    assert v.verdict == sf.DISAGREE and v.values["whole"]["100kPa"]["reached"] > 0.59, v.reason


def test_f2_cannot_tell_when_the_runs_end_below_059():
    apart = {eta: [(X, 0.54 + 0.005 * np.log10(X) + 0.01 * k)] for k, eta in enumerate((1.0, 100.0))}
    v = sf.merge_rule({100.0: apart})
    assert v.verdict == sf.CANNOT_TELL and "below" in v.reason
    assert "one seed" in v.reason  # the tolerance stands in for the seed SE, and it says so


# F3 ---------------------------------------------------------------------------------------------------

EDGES = np.geomspace(1e-3, 10, 41)
CENTERS = np.sqrt(EDGES[:-1] * EDGES[1:])


def _histogram(beta: float, alpha: float) -> np.ndarray:
    density = np.where(CENTERS >= 1, 2.0 * np.exp(-beta * CENTERS), 2.0 * np.exp(-beta) * CENTERS**alpha)
    density[0] = 50.0  # the underflow bin: every f/<f> <= 1e-3 lumped in, not a density of its width
    return density


def _tails(beta: float, alpha: float, seeds: int = 3) -> list[sf.ForceTail]:
    return [sf.force_tail(CENTERS, _histogram(beta * (1 + 0.02 * (s - 1)), alpha), np.full(len(CENTERS), 100),
                          lower_fit_min=1e-4, edges=EDGES) for s in range(seeds)]


def test_force_tail_leaves_the_underflow_bin_out():
    density = _histogram(1.5, 0.3)
    fixed = sf.force_tail(CENTERS, density, np.full(len(CENTERS), 100), lower_fit_min=1e-4, edges=EDGES)
    assert fixed.alpha == pytest.approx(0.3, rel=1e-9) and fixed.alpha_r_squared == pytest.approx(1.0)
    lumped = sf.force_tail(CENTERS, density, np.full(len(CENTERS), 100), lower_fit_min=1e-4)
    assert lumped.alpha < 0.2 and lumped.bins_below == fixed.bins_below + 1  # bin 0 biases the old fit


def test_f3_agrees_when_both_branches_are_the_same():
    v = sf.tail_rule({10.0: _tails(1.5, 0.3), 100.0: _tails(1.55, 0.32), 1000.0: _tails(1.45, 0.28)})
    assert v.verdict == sf.AGREE, v.reason
    assert v.values["alpha_r_squared"] == pytest.approx(1.0)


def test_f3_disagrees_when_the_tail_changes_with_pressure():
    v = sf.tail_rule({10.0: _tails(1.0, 0.3), 100.0: _tails(1.6, 0.3), 1000.0: _tails(2.5, 0.3)})
    assert v.verdict == sf.DISAGREE and v.values["beta_relative_spread"] > sf.TAIL_SPREAD_DISAGREE, v.reason


def test_f3_disagrees_when_the_power_law_changes_with_pressure():
    v = sf.tail_rule({10.0: _tails(1.5, -0.3), 1000.0: _tails(1.5, 0.6)})
    assert v.verdict == sf.DISAGREE and v.values["alpha_relative_spread"] > sf.TAIL_SPREAD_DISAGREE, v.reason


def test_f3_cannot_tell_with_too_few_bins():
    edges = np.geomspace(0.5, 3, 5)
    centers = np.sqrt(edges[:-1] * edges[1:])
    coarse = [sf.force_tail(centers, np.exp(-1.5 * centers), edges=edges)]
    v = sf.tail_rule({10.0: coarse, 100.0: coarse})
    assert v.verdict == sf.CANNOT_TELL and "few bins" in v.reason


# F4 ---------------------------------------------------------------------------------------------------

def _family(pressures, delta, slope, seeds=3, correction=1.0):
    """phi(T_tilde) = 0.57 + slope log10 T_tilde + delta(p); T_hat = T_tilde x 10^(p index / 2)
    (T_tilde / T_hat goes as sqrt(sigma_n): one decade over 10-1000 kPa)."""
    raw, corrected, control = {}, {}, {}
    for i, p in enumerate(pressures):
        curves = [(X, 0.57 + slope * np.log10(X) + delta[i] + 3e-4 * (s - 1)) for s in range(seeds)]
        raw[p] = curves
        corrected[p] = [(x, y - correction * delta[i]) for x, y in curves]
        control[p] = [(x * 10.0 ** (0.5 * i), y - correction * delta[i]) for x, y in curves]
    return raw, corrected, control


PRESS = (10.0, 100.0, 1000.0)
DELTA = (0.0, 0.006, 0.015)


def test_f4_agrees_with_a_collapse_of_rising_curves():
    v = sf.collapse_rule(*_family(PRESS, DELTA, slope=0.01))
    assert v.verdict == sf.AGREE, v.reason
    assert v.values["ratio"] < 0.1 and v.values["control_ratio"] < 0.1


def test_f4_disagrees_when_the_correction_does_not_collapse():
    v = sf.collapse_rule(*_family(PRESS, DELTA, slope=0.01, correction=-0.5))  # makes the spread larger
    assert v.verdict == sf.DISAGREE and v.values["ratio"] > 1, v.reason


def test_f4_disagrees_when_t_hat_collapses_better():
    # Curves that coincide against T_hat (the control) are apart against T_tilde.
    raw, corrected, control = {}, {}, {}
    for i, p in enumerate(PRESS):
        t_hat = X * 10.0 ** (0.5 * i)
        curves = [(t_hat / 10.0 ** (0.5 * i), 0.57 + 0.01 * np.log10(t_hat) + 3e-4 * (s - 1)) for s in range(3)]
        raw[p] = corrected[p] = curves
        control[p] = [(t_hat, y) for _, y in curves]
    v = sf.collapse_rule(raw, corrected, control)
    assert v.verdict == sf.DISAGREE and v.values["control_ratio"] > 1, v.reason


def test_f4_flat_plateau_is_not_a_collapse():
    v = sf.collapse_rule(*_family(PRESS, DELTA, slope=0.0))
    assert v.verdict != sf.AGREE
    assert v.verdict == sf.CANNOT_TELL and "plateau" in v.reason
    # The same with one seed, and a plateau that creeps below the noise.
    v = sf.collapse_rule(*_family(PRESS, DELTA, slope=0.0005, seeds=1))
    assert v.verdict == sf.CANNOT_TELL, v.reason


# The report's findings() on synthetic runs --------------------------------------------------------

from gyrocomp import study_report  # noqa: E402
from gyrocomp.result import Result  # noqa: E402
from gyrocomp.study import StudyRun  # noqa: E402
from gyrocomp.v1 import result_pb2, spec_pb2  # noqa: E402

FIT_START = 0.1  # s: the end of the synthetic loading transient


def _run(group: str, p: float, n: float, eta: float, seed: int, speed_effect: float = 0.0) -> StudyRun:
    """A run whose visco-plastic phi rises 0.01 a decade of T_tilde after the
    transient, whatever the speed (unless ``speed_effect`` per decade of n);
    before fit_start a load ramp whose spread across pressures and speeds is
    large (what the earlier rule scored)."""
    t = np.geomspace(1e-3, 10, 160)
    t_hat = t * math.sqrt(9.81 / 1e-3)
    t_tilde = t * math.sqrt(p * 1e3 / 2500) / 2e-3
    scatter = 2e-4 * (seed - 2)
    vp = 0.55 + 0.01 * np.log10(t_tilde) + speed_effect * math.log10(n / 30) + scatter
    vp = np.where(t < FIT_START, vp - 0.03 * (1 - t / FIT_START) * math.log10(n), vp)  # the ramp
    delta = 0.002 * math.log10(p)
    phi = vp + delta
    g = result_pb2.GyratoryResult(status=result_pb2.GyratoryResult.SUCCEEDED)
    for k in range(len(t)):
        g.samples.add(t=t[k], t_hat=t_hat[k], t_tilde=t_tilde[k], solid_fraction=phi[k],
                      visco_plastic_solid_fraction=vp[k], core_solid_fraction=phi[k] + 0.01)
    g.fits.fit_start = FIT_START
    g.fits.creep.slope, g.fits.creep.standard_error = 0.0043 * (1 + 0.02 * (seed - 2)), 1e-4
    edges = np.geomspace(1e-3, 10, 41)
    centers = np.sqrt(edges[:-1] * edges[1:])
    density = np.where(centers >= 1, 2 * np.exp(-1.5 * centers), 2 * math.exp(-1.5) * centers**0.3)
    density[0] = 50.0
    for when in (0.01, 10.0):  # one histogram in the ramp (ignored), one after it
        g.histograms.add(t=when, edges=edges, density=density * (1 + when), counts=[100] * len(centers))
    spec = spec_pb2.JobSpec(gyratory=spec_pb2.GyratoryScene(pressure_kpa=p, speed_rpm=n, viscosity_cp=eta,
                                                              seed=seed))
    return StudyRun(group, f"{group}-{p:g}-{n:g}-{eta:g}-{seed}", "SUCCEEDED", "",
                    Result(result_pb2.JobResult(gyratory=g), spec=spec))


def _study(speed_effect: float = 0.0, seeds=(1, 2, 3)) -> list[StudyRun]:
    runs = []
    for s in seeds:
        runs += [_run("speeds", 100, n, 100, s, speed_effect) for n in (10, 30, 100, 300)]
        runs += [_run("viscosities", p, 30, eta, s) for p in (100, 600) for eta in (1, 100, 1000)]
        runs += [_run("pressures", p, 30, 100, s) for p in (10, 100, 1000)]
    return runs


def test_report_findings_score_after_the_transient_with_seeds():
    found = study_report.findings(_study())
    assert [f.number for f in found] == [1, 2, 3, 4]
    verdicts = {f.number: f.verdict for f in found}
    assert verdicts[1] == sf.AGREE, found[0].reason
    assert verdicts[3] == sf.AGREE, found[2].reason
    assert verdicts[4] == sf.AGREE, found[3].reason
    assert all(f.verdict in (sf.AGREE, sf.DISAGREE, sf.CANNOT_TELL) and f.reason for f in found)
    for f in found:
        assert "t >= fit_start" in f.method and "seeds 1, 2, 3" in f.method
    assert found[0].values["speed_seeds"] == [3, 3, 3, 3]  # the repeated point of every group counts once a seed
    assert min(found[3].values["rises"]) > 0.005  # one decade of T_tilde in common, 0.01 a decade
    merge = found[1].values["whole"]["100kPa"]
    assert merge["replicated"] and math.isfinite(merge["reached"])


def test_report_findings_disagree_when_speed_matters_after_the_transient():
    found = study_report.findings(_study(speed_effect=0.008))
    assert found[0].verdict == sf.DISAGREE, found[0].reason


def test_report_findings_with_one_seed_say_the_se_is_unknown():
    found = study_report.findings(_study(seeds=(2,)))
    assert "SE unknown" in found[0].reason
    assert found[0].values["speed_spread_se"] is None or math.isnan(found[0].values["speed_spread_se"])


def test_runs_that_end_in_the_transient_are_left_out_and_said():
    short = (np.array([5.0]), np.array([0.56]))  # one sample after fit_start
    lv = sf.levels({1.0: [_log(0.0), short], 2.0: [_log(0.01)]})
    assert lv.valid and lv.dropped == 1 and lv.seeds == [1, 1]
    v = sf.speed_rule({10.0: [_log(0.0)], 30.0: [short]}, PRESSURES)
    assert v.verdict == sf.CANNOT_TELL and "1 run(s)" in v.reason


def test_single_seed_levels_take_the_pooled_seed_scatter():
    # The baseline on three seeds (scatter 0.001), the other levels on one.
    lv = sf.levels({30.0: _seeds(0.0, seeds=3, scatter=0.001), 10.0: [_log(0.002)], 100.0: [_log(0.004)]})
    assert lv.replicated and lv.pooled and lv.seeds == [1, 3, 1]
    assert lv.se[0] == pytest.approx(np.full(len(lv.grid), 0.001))  # sd of (-1, 0, 1) x 0.001, over sqrt(1)
    assert lv.se[1] == pytest.approx(np.full(len(lv.grid), 0.001 / math.sqrt(3)))
    assert "pooled" in lv.noise()[1]


def test_report_findings_use_the_baseline_seeds_of_another_group():
    runs = _study(seeds=(1,)) + [_run("seeds", 100, 30, 100, s) for s in (1, 2, 3)]
    found = study_report.findings(runs)
    assert found[0].values["speed_seeds"] == [1, 3, 1, 1]  # 10, 30, 100, 300 rpm: the baseline on 3 seeds
    assert "pooled" in found[0].reason and "SE unknown" not in found[0].reason
    assert found[0].verdict == sf.AGREE, found[0].reason


def _control(group: str, creep: float, tilt: float = 0.0, stiffness: float = 1.0) -> StudyRun:
    run = _run(group, 100, 30, 100, 1)
    run.result.spec.gyratory.tilt_deg = tilt
    run.result.spec.gyratory.stiffness_scale = stiffness
    run.result.creep = dataclasses.replace(run.result.creep, slope=creep)
    return run


def test_report_keeps_controls_out_of_the_families_and_scores_the_upright_one(tmp_path):
    from gyrocomp.study import Manifest, load_preset

    preset = load_preset()
    manifest = Manifest("letter", "reduced", [], preset, "", "")
    runs = _study()
    # An upright mold that creeps as fast as the gyrating runs: F1 cannot agree.
    trivial = study_report.findings(runs, controls=[_control("upright", 0.0043)])
    assert trivial[0].verdict == sf.CANNOT_TELL and "upright" in trivial[0].reason
    files = study_report.write_report(manifest, runs + [_control("upright", 1e-4)], tmp_path)
    names = {os.path.basename(f) for f in files}
    assert "figC_controls.png" in names and "fig2a_speeds.png" in names
    text = (tmp_path / "summary.md").read_text()
    assert "## Controls" in text and "**upright**" in text
    found = json.loads((tmp_path / "findings.json").read_text())
    assert found["findings"][0]["verdict"] == sf.AGREE  # the control is no replicate of the baseline
    assert found["findings"][0]["values"]["gyration_driven"] is True
    assert found["findings"][0]["values"]["speed_seeds"] == [3, 3, 3, 3]
    upright = found["controls"]["upright"]
    assert upright["control_creep"][0] == pytest.approx(1e-4) and upright["solid_fraction"]["rms"] < 1e-12


def test_every_figure_states_size_stiffness_seeds_and_window():
    from gyrocomp.study import Manifest, load_preset

    manifest = Manifest("letter", "reduced", [], load_preset(), "", "")
    words = study_report.caption(manifest, _study())
    assert words.startswith("study letter, size reduced")
    assert "E = 0 GPa" in words  # the synthetic runs carry no modulus; a real one says e.g. 6
    assert "seeds 1, 2, 3 (band: mean ± SE of the seeds)" in words
    assert f"fit_start = {FIT_START:.3g} s" in words
