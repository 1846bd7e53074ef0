"""Calibrate the quilt from a measured torque curve with the semi-analytic roll
(``quiltroll validate MEASURED --calibrate-quilt``; issue 25).

A current log converted to drive torque (:mod:`quiltroll.validation`) is compared with the
semi-analytic roll (:mod:`quiltroll.roll_model`) of the scenario, both as 1 s moving means, and
the rolling resistance ``k`` and the felt's compression modulus ``E_c`` are fitted by least
squares (``scipy.optimize.least_squares``, ``E_c`` on a log scale), the time shift between the
log and the model first found by cross-correlation as the validation finds it. The fit returns
the values as a ``[quilt]`` / ``[theory]`` TOML set to paste into the scenario. The mean torque
pins ``k``; the climbs over the layer's step pin ``E_c`` only weakly (the peak moves by 10 % over
1-50 kPa, docs/roll_model.md), so measure ``E_c`` by a stack test where you can and fit ``k`` alone
(``fields``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd
from scipy import optimize

from quiltroll import roll_model
from quiltroll.geometry import build_profile
from quiltroll.validation import best_shift_s

FIELDS = {"rolling_resistance_k": (0.0, 0.5), "compression_modulus_Pa": (200.0, 1.0e6)}
"""Fitted field -> allowed range."""

GRID_S = 0.05
"""Spacing [s] of the common time grid the curves are compared on."""


def _mean_1s(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    n = max(1, int(round(1.0 / GRID_S)))
    return pd.Series(y).rolling(n, center=True, min_periods=1).mean().to_numpy()


def fit_quilt(t_s, torque_Nm, sc, fields: tuple[str, ...] = tuple(FIELDS), max_shift_s: float = 10.0) -> dict:
    """Fit ``fields`` (of :data:`FIELDS`) of the semi-analytic roll of scenario ``sc`` to a measured
    roll-up torque (``t_s`` [s], ``torque_Nm`` [N m]). A rigid scenario (``compression_modulus_Pa =
    0``) starts from a 5 kPa felt. Returns the fitted values, ``rms_before_Nm`` / ``rms_after_Nm``
    of the 1 s means, ``shift_s`` and ``toml`` (the set to paste)."""
    unknown = [f for f in fields if f not in FIELDS]
    if unknown:
        raise ValueError(f"cannot fit {unknown}; fields: {list(FIELDS)}")
    base = roll_model.RollInputs.from_scenario(sc)
    if not math.isfinite(base.compression_modulus_Pa):
        base = replace(base, compression_modulus_Pa=5000.0)
    profile = build_profile(sc.greenhouse, sc.base_dir)
    t_meas, tq_meas = np.asarray(t_s, dtype=float), np.asarray(torque_Nm, dtype=float)

    def model(inp):
        ch = roll_model.roll_up(inp, profile)
        return ch["t_s"], ch["torque_Nm"]

    def inputs(x):
        vals = {}
        for f, v in zip(fields, x):
            vals[f] = 10.0**v if f == "compression_modulus_Pa" else v
        return replace(base, **vals), vals

    bounds = ([math.log10(FIELDS[f][0]) if f == "compression_modulus_Pa" else FIELDS[f][0] for f in fields],
              [math.log10(FIELDS[f][1]) if f == "compression_modulus_Pa" else FIELDS[f][1] for f in fields])
    x = np.clip([math.log10(getattr(base, f)) if f == "compression_modulus_Pa" else getattr(base, f) for f in fields],
                bounds[0], bounds[1])
    before = None
    # twice: the shift from the model as it stands, then the fit on it (the second pass starts from the
    # first fit, so its shift no longer carries the starting model's error)
    for _ in range(2):
        t0, y0 = model(inputs(x)[0])
        shift = best_shift_s(t_meas, tq_meas, t0, y0, max_shift_s, GRID_S / 5)
        lo, hi = max(t0[0], t_meas[0] + shift), min(t0[-1], t_meas[-1] + shift)
        if hi - lo < 2.0:
            raise ValueError("the measured curve and the model overlap by less than 2 s")
        grid = np.arange(lo, hi, GRID_S)
        target = _mean_1s(grid, np.interp(grid, t_meas + shift, tq_meas))

        def residual(xx):
            t, y = model(inputs(xx)[0])
            return _mean_1s(grid, np.interp(grid, t, y)) - target

        if before is None:
            before = float(np.sqrt(np.mean(residual(x) ** 2)))
        sol = optimize.least_squares(residual, x, bounds=bounds, x_scale="jac", diff_step=1e-3)
        x = sol.x
    _, vals = inputs(sol.x)
    lines = []
    if "compression_modulus_Pa" in vals:
        lines += ["[quilt]", f"compression_modulus_Pa = {vals['compression_modulus_Pa']:.4g}"]
    if "rolling_resistance_k" in vals:
        lines += ["[theory]", f"rolling_resistance_k = {vals['rolling_resistance_k']:.4g}"]
    return vals | {"rms_before_Nm": before, "rms_after_Nm": float(np.sqrt(np.mean(sol.fun**2))), "shift_s": shift,
                   "toml": "# fitted by quiltroll validate --calibrate-quilt (the semi-analytic roll)\n"
                           + "\n".join(lines) + "\n"}
