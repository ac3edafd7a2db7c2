"""The compaction laws the daemon fits (docs/physics.md section 6), as functions.

Each law's parameters are named as in the result (``FitParameter.name``);
:func:`evaluate` computes phi(t) for a fit so a plot can overlay it.
"""

from __future__ import annotations

from typing import Callable, Mapping

import numpy as np

LawFunction = Callable[[np.ndarray, Mapping[str, float]], np.ndarray]


def mehta(t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
    """phi = a0 - a1 exp(-a3 t) - a4 exp(-a5 t)."""
    return p["a0"] - p["a1"] * np.exp(-p["a3"] * t) - p["a4"] * np.exp(-p["a5"] * t)


def knight(t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
    """phi = phi_f - dphi_inf / (1 + B ln(1 + t / tau))."""
    return p["phi_f"] - p["dphi_inf"] / (1.0 + p["B"] * np.log1p(t / p["tau"]))


def stretched_exponential(t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
    """phi = phi_f - (phi_f - phi_0) exp(-(t / tau)^beta)."""
    return p["phi_f"] - (p["phi_f"] - p["phi_0"]) * np.exp(-np.power(t / p["tau"], p["beta"]))


def log_linear(t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
    """phi = a + k log10(t) (NaN at t <= 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(t > 0, p["a"] + p["k"] * np.log10(np.where(t > 0, t, 1.0)), np.nan)


LAWS: dict[str, LawFunction] = {
    "mehta": mehta,
    "knight": knight,
    "stretched_exponential": stretched_exponential,
    "log_linear": log_linear,
}

# For legends: the law's name and formula as a person reads them.
TITLES: dict[str, str] = {
    "mehta": "Mehta",
    "knight": "Knight",
    "stretched_exponential": "stretched exp.",
    "log_linear": "log-linear",
}


def evaluate(law: str, t: np.ndarray, parameters: Mapping[str, float]) -> np.ndarray:
    """phi(t) of a fitted law."""
    return LAWS[law](np.asarray(t, dtype=float), parameters)
