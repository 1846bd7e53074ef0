"""The roll's staircase, climb by climb, from a roll-up's channels (issue 37 item 4).

Once a turn the roll climbs the step that the quilt's start makes: its axis rises by about a
layer over a ramp, and the torque rises above its plateau while it does. :func:`climbs` measures
each climb the same way on a run's records and on the semi-analytic roll's channels, so the two
methods can be compared on the staircase and not only on the peak. Plain numpy (SI; angles in
degrees of the drive, as the channels carry them).
"""

from __future__ import annotations

import numpy as np

GRID_DEG = 0.5
"""Drive-angle spacing the channels are resampled to [deg]."""

PLATEAU_DEG = 60.0
"""Each climb's plateaus: the first and the last this many degrees of the turn centred on it [deg]."""


def _moving_mean(x: np.ndarray, points: int) -> np.ndarray:
    if points <= 1:
        return x.copy()
    kernel = np.ones(points) / points
    pad = np.pad(x, (points // 2, points - 1 - points // 2), mode="edge")
    return np.convolve(pad, kernel, mode="valid")


def _crossing(theta: np.ndarray, y: np.ndarray, level: float, start: int, step: int) -> float:
    """The angle where ``y`` crosses ``level`` first, walking from index ``start`` by ``step``
    (linear between the grid's points); NaN if it never does."""
    i = start
    above = y[i] >= level
    while 0 <= i + step < len(y):
        j = i + step
        if (y[j] >= level) != above:
            pair = np.array([i, j])[np.argsort(y[[i, j]])]
            return float(np.interp(level, y[pair], theta[pair]))
        i = j
    return float("nan")


KINK_DEG = 1.0
"""A slope change of more than this between two points of the grid is a kink of the roof (its foot)
[deg]: the axis's height above the roof jumps there, and that is no climb."""


def climbs(drive_deg, height_m, torque_Nm, *, thickness_m: float, window_deg: float,
           smooth_deg: float = 10.0, slope_deg=None) -> list[dict]:
    """Each whole climb of a roll-up: ``drive_deg`` the drive's angle [deg] (increasing),
    ``height_m`` the axis above the roof [m], ``torque_Nm`` the drive torque [N m];
    ``thickness_m`` the quilt's free thickness h [m]; ``window_deg`` the drive angle of the
    torque's averaging window (the 1 s peak's: the speed times 1 s) [deg]; ``smooth_deg`` the
    height's moving mean before the climbs are found (a run's records are noisy) [deg].

    A climb is a maximum of the height's rise per degree that is more than twice the mean rise of
    a turn ``h / 360``, at least 200 deg from the next larger one. Each climb with a whole turn
    (180 deg on either side) in the channels gives ``drive_deg`` (its centre), ``rise_m`` (the
    plateau after it less the one before: medians of the height over the first and last
    :data:`PLATEAU_DEG` of that turn), ``ramp_deg`` (the drive angle over which the height goes
    from 10 % to 90 % of the rise; a half-sine ramp of width ``w`` gives ``0.590 w``),
    ``rate_m_rad`` (the height's steepest rise per radian of the drive: in the quasi-static
    balance, how far ahead of the axis the support then sits), ``peak_Nm`` (the largest windowed
    torque in the turn, at ``at_peak_deg``) and ``extra_Nm`` (that less the plateaus' windowed
    torque there: the line from the median before the climb to the median after it). With the roof's ``slope_deg`` at the contact, the height's
    jumps within ``smooth_deg`` of a kink (:data:`KINK_DEG`) are no climb, and a climb whose turn
    spans a kink has ``"foot": True`` (its plateaus and its torque are not the same roof's). A
    record with a value that is not finite is left out. A ramp wider than about 200 deg rises
    slower than the threshold and is no climb: a roll of nearly even growth has none."""
    from scipy.signal import find_peaks

    cols = [np.asarray(v, dtype=float) for v in (drive_deg, height_m, torque_Nm)]
    if slope_deg is not None:
        cols.append(np.asarray(slope_deg, dtype=float))
    ok = np.all([np.isfinite(c) for c in cols], axis=0)   # a record that is not finite is left out
    cols = [c[ok] for c in cols]
    if len(cols[0]) < 2:
        return []
    d = np.maximum.accumulate(cols[0])
    theta = np.arange(d[0], d[-1], GRID_DEG)
    if len(theta) < 3:
        return []
    y = _moving_mean(np.interp(theta, d, cols[1]), int(round(smooth_deg / GRID_DEG)))
    tq = _moving_mean(np.interp(theta, d, cols[2]), int(round(window_deg / GRID_DEG)))
    rate = np.gradient(y, theta)
    kink = np.zeros(len(theta), dtype=bool)
    if slope_deg is not None:
        jumps = np.abs(np.diff(np.interp(theta, d, cols[3]))) > KINK_DEG
        kink[1:] |= jumps
        near = _moving_mean(kink.astype(float), 2 * int(round(max(smooth_deg, 2 * GRID_DEG) / GRID_DEG)) + 1) > 0
        rate = np.where(near, 0.0, rate)
    mean_rate = thickness_m / 360.0
    peaks, _ = find_peaks(rate, height=2.0 * mean_rate, distance=int(200.0 / GRID_DEG))
    half, flat = int(180.0 / GRID_DEG), int(PLATEAU_DEG / GRID_DEG)
    out = []
    for c in peaks:
        if c - half < 0 or c + half >= len(theta):
            continue
        before = slice(c - half, c - half + flat)
        after = slice(c + half - flat, c + half + 1)
        base, top = float(np.median(y[before])), float(np.median(y[after]))
        rise = top - base
        lo = _crossing(theta, y, base + 0.1 * rise, c, -1)
        hi = _crossing(theta, y, base + 0.9 * rise, c, +1)
        turn = slice(c - half, c + half + 1)
        j = c - half + int(np.argmax(tq[turn]))
        # the plateaus' line, from the one before to the one after, where the peak lies
        ends = (theta[c - half] + 0.5 * PLATEAU_DEG, theta[c + half] - 0.5 * PLATEAU_DEG)
        plateau = float(np.interp(theta[j], ends, (np.median(tq[before]), np.median(tq[after]))))
        out.append({"drive_deg": float(theta[c]), "rise_m": rise, "ramp_deg": hi - lo,
                    "rate_m_rad": float(np.degrees(rate[turn].max())), "peak_Nm": float(tq[j]),
                    "extra_Nm": float(tq[j]) - plateau, "at_peak_deg": float(theta[j]),
                    "foot": bool(kink[turn].any())})
    return out
