"""Short reference runs of the default and every example, against which refactors are tested.

Writing them: ``python tests/reference/cases.py --write [CASE ...]`` from the repository root, in
the project's environment (``.venv/bin/python``; all cases when none is named; about 4 runs a case,
3-4 min on 2 cores). It runs each case and records its channels (exact float64) and its summary
(less wall times) into ``tests/reference/<case>.npz``, with the versions of MuJoCo and numpy and the
processor class it ran with. Then it measures which of it another machine can reproduce: it reruns
the case three times with one input moved by one ulp (:data:`TWINS`) and stores, for each channel,
the records up to the first where a twin moved by more than ``TOL / MARGIN`` (``steady``), and the
summary figures that moved so (``unsteady``: a peak's time, a count of contacts). It prints each
case's steady part. ``--no-check`` skips the twins (a quarter of the time); its references are then
compared whole on other machines.

``tests/test_reference_runs.py`` reruns the cases and compares them (:func:`differences`): where
the versions are those the references were written with, bit for bit (a refactor of the engine, the
model builder or the CLI must not change a single bit); on any other machine, the steady records
and figures within :data:`TOL`. A change that is meant to change results rewrites the references
in the same commit and says why.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import mujoco
import numpy as np

HERE = Path(__file__).parent
EXAMPLES = HERE.parent.parent / "examples"

# name -> (scenario file or None, overrides, duration [s] or None: until the stop condition)
CASES: dict[str, tuple[str | None, dict, float | None]] = {
    "default": (None, {}, 0.6),
    # a whole roll-up and release on a small grid: the wound stop, the reversal, the sleepers waking
    "release_small": (None, {"quilt": {"length_m": 0.6, "rows": 12, "columns": 1},
                             "greenhouse": {"apron_m": 0.0}, "drive": {"direction": "release"},
                             "numerics": {"record_interval_s": 0.2}}, None),
    "double_control": ("double_uneven_quilt.toml", {"control": {"enabled": True, "start_s": 0.1, "period_s": 0.05}},
                       0.6),
}
for _p in sorted(EXAMPLES.glob("*.toml")):
    if _p.stem.startswith(("fullscale_double", "deviation_")):
        continue  # the full-scale 3D double-side runs (issue 14): tests/test_deviation.py builds them
    if _p.stem in ("paper_material", "paper_grid"):  # 1e-5 s steps / a 3D grid: a short slice
        CASES[_p.stem] = (_p.name, {}, 0.02 if _p.stem == "paper_material" else 0.3)
    elif _p.stem == "fullscale_liaoshen":
        CASES[_p.stem] = (_p.name, {"numerics": {"record_interval_s": 0.1}}, 1.0)
    else:
        CASES[_p.stem] = (_p.name, {}, 0.6)

VOLATILE = ("wall_s", "wall_s_per_sim_s")

TOL = 1e-7
"""Largest difference admitted off the reference machine, as a fraction of the largest magnitude of
the same unit in the same case (:func:`scales`): a torque within 1e-7 of the case's largest torque,
a deviation in degrees within 1e-7 of its largest angle (the roof's slope).

What differs between machines:

- the processor's BLAS kernels (OpenBLAS picks them by processor and thread count) in the
  bushings' coupled stability limit (scipy's Lanczos): it differs in its last bits (the default's
  1.036317147904722 ms here on 2 threads, ...7212 on 1, ...731 in the references that an AVX2
  AMD EPYC wrote before). That no longer reaches the run: the automatic step is the limit rounded
  down to 3 digits (``quiltroll.model.options.round_down``); only ``dt_limits_s`` and
  ``bushing_stiffness`` in the summary keep those bits (:data:`LANCZOS`);
- the order of floating-point sums (numpy's SIMD kernels, AVX2 or AVX-512; MuJoCo's): each sum a
  few ulps apart, each step.

How far that moves a run was measured with the cases themselves (rounded step, MuJoCo 4.1.0, numpy
2.4.6, AMD EPYC AVX2, 2 cores, the physics of ad103b3): each case rerun with one input moved by
one ulp, which acts at every step: the time step (up, down), gravity (up, down), every bushing
stiffness, one body's mass (20 bodies in the default, release_small and fullscale_liaoshen, 4 in
double_control, double_mismatch, double_side, felt_contacts and thin_shaft_points); and once with
OpenBLAS on one thread instead of two (every channel bit-identical: the rounding works; without it
the step and every channel differ, 1e-12 on this scale). The largest difference on this scale:
1.3e-10 (short_quilt_fine's torque, gravity one ulp down), 2.2e-11 in every other case; on a
channel's own scale 1.3e-9 at most, but for double_side's deviation, a rounding noise of 4e-7 deg
about its symmetric zero that moved by 1.9e-7 of itself (1e-15 of the case's largest angle). TOL
is about 800 times the worst, for sums that differ in many places at once where one input moved
here. With the physics of 6b73f4c the ``--write`` twins moved the steady cases by 1.5e-12 to
8.3e-10 (short_quilt_fine); the steady part of a case is, by its definition, a hundred times
inside TOL.

A run can also branch on a few ulps: a contact or a wake a step sooner or later, after which the
twins differ by up to a few per cent. fullscale_liaoshen did between 0.6 and 0.7 s at ad103b3 (13
of the 25 perturbations: contacts 17 or 19 at 0.7 s, torques 0.6 % of the largest apart by 1 s);
at 6b73f4c (after issue 24's changes to sleeping and to the roof's contacts; which one it is was
not traced) within 0.02 s, so that none of its 0.1 s records is steady, felt_contacts after 0.19 s and thick_quilt
after 0.12 s (its shaft's speed; its torque after 0.27 s). No tolerance short of the branch's own
size fits a branch, hence the steady records of each case, measured afresh by every ``--write``;
a machine that branches inside them fails the test, and its twins would then be worth a look.
"""

MARGIN = 100
"""A record or summary figure is steady where the one-ulp twins of ``--write`` moved it by at most
``TOL / MARGIN``."""

TWINS = ("gravity+", "gravity-", "mass+")
"""The twins of ``--write``: gravity one ulp up, one down, every body's mass one ulp up."""

UNITS = ("deg_s", "rad_s", "Nm", "Pa", "J", "W", "A", "N", "deg", "m", "s")
"""Units the channels' and summary figures' names end with (longest first)."""

NOT_COMPARED = ("versions",)
"""Summary entries that are no result: the package versions (the comparison reads its own)."""

LANCZOS = ("dt_limits_s.bushings together", "bushing_stiffness.coupled_omega_max_rad_s",
           "bushing_stiffness.coupled_critical_dt_s")
"""Summary figures with the coupled limit's BLAS-dependent last bits (:data:`TOL`): within TOL
even where the versions match (OpenBLAS's thread count changes them on one processor)."""


def _cpu() -> str:
    """The processor and whether it has AVX-512: numpy and OpenBLAS pick their kernels by it (the
    bit-identity check runs only where it is the references' own; :data:`TOL`)."""
    model = ""
    try:
        model = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                      if ln.startswith("model name")), "")
    except OSError:
        pass
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as feats

    return f"{model or 'unknown'}, AVX512F {bool(feats.get('AVX512F'))}"


def versions() -> dict[str, str]:
    return {"mujoco": mujoco.__version__, "numpy": np.__version__, "cpu": _cpu()}


def run_case(name: str, twin: str | None = None):
    """Case ``name``'s run, or its one-ulp ``twin`` (one of :data:`TWINS`)."""
    from quiltroll import engine, scenario_io
    from quiltroll.model import build

    path, overrides, duration = CASES[name]
    sc = scenario_io.load(EXAMPLES / path if path else None, overrides)
    built = None
    if twin:
        built = build(sc, energy=True)
        m = built.model
        if twin == "mass+":
            m.body_mass[1:] = np.nextafter(m.body_mass[1:], np.inf)
        else:
            m.opt.gravity[2] = np.nextafter(m.opt.gravity[2], np.inf if twin == "gravity+" else -np.inf)
    return engine.simulate(sc, duration_s=duration, energy=True, built=built)


def summary_text(summary: dict) -> str:
    """The summary without its wall times (:data:`VOLATILE`, at any depth: ``roll_model.wall_s``)."""
    def keep(v):
        return {k: keep(x) for k, x in v.items() if k not in VOLATILE} if isinstance(v, dict) else v

    return json.dumps(keep(summary), sort_keys=True)


def flat(value, key: str = "") -> dict:
    """A summary's entries by dotted key (``energy.kinetic_J``, ``bushing_stiffness.K11.0``)."""
    if isinstance(value, dict):
        return {k: v for sub, item in value.items() for k, v in flat(item, f"{key}{sub}.").items()}
    if isinstance(value, list) and value and all(isinstance(v, (int, float, list, dict)) for v in value):
        return {k: v for i, item in enumerate(value) for k, v in flat(item, f"{key}{i}.").items()}
    return {key[:-1]: value}


def unit(key: str) -> str:
    """The unit a name ends with (``torque_Nm`` -> ``Nm``, ``dt_limits_s.bushing`` -> ``s``); the
    name itself where none does (a count or a ratio is compared on its own scale)."""
    for part in reversed(key.split(".")):
        for u in UNITS:
            if part.endswith("_" + u):
                return u
    return key


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def scales(channels: dict, summary: dict) -> dict[str, float]:
    """The largest finite magnitude of each unit over a case's channels and summary figures."""
    out: dict[str, float] = {}
    items = [(k, np.asarray(v, dtype=float)) for k, v in channels.items()]
    items += [(k, np.asarray(float(v))) for k, v in flat(summary).items() if _number(v)]
    for key, v in items:
        finite = np.abs(v[np.isfinite(v)])
        top = float(finite.max()) if finite.size else 0.0
        u = unit(key)
        out[u] = max(out.get(u, 0.0), top)
    return out


def differences(channels: dict, summary: dict, ref_channels: dict, ref_summary: dict,
                steady: dict | None = None, unsteady=()) -> dict[str, float]:
    """Each stored channel's and summary figure's largest difference from the reference as a
    fraction of its unit's scale in the reference (:func:`scales`), by channel name and by
    ``summary.`` and the figure's dotted key: 0 where equal, ``inf`` where missing, shorter, NaN
    in other places, or not a number and unequal (a stop reason). ``steady``: the records of each
    channel to compare (all where None or not named); ``unsteady``: summary figures not compared. A
    channel or figure added since the reference was written is not compared."""
    sc = scales(ref_channels, ref_summary)

    def rel(diff: float, key: str) -> float:
        s = sc.get(unit(key), 0.0)
        return 0.0 if diff == 0 else diff / s if s > 0 else math.inf

    out = {}
    for key, ref in ref_channels.items():
        ref = np.asarray(ref, dtype=float)
        n = len(ref) if steady is None or key not in steady else min(int(steady[key]), len(ref))
        got = channels.get(key)
        if got is None or len(got) < n or (n == len(ref) and len(got) != n):
            out[key] = math.inf
            continue
        got, ref = np.asarray(got, dtype=float)[:n], ref[:n]
        if not np.array_equal(np.isnan(got), np.isnan(ref)):
            out[key] = math.inf
            continue
        d = np.abs(got - ref)
        out[key] = rel(float(d[np.isfinite(d)].max()) if np.isfinite(d).any() else 0.0, key)
    got_summary = flat({k: v for k, v in summary.items() if k not in NOT_COMPARED})
    for key, ref in flat({k: v for k, v in ref_summary.items() if k not in NOT_COMPARED}).items():
        if key in unsteady:
            continue
        got = got_summary.get(key, KeyError)
        if _number(ref) and _number(got):
            out[f"summary.{key}"] = 0.0 if got == ref else rel(abs(float(got) - float(ref)), key)
        else:
            out[f"summary.{key}"] = 0.0 if got == ref else math.inf
    return out


def steadiness(res, twins) -> tuple[dict[str, int], list[str], float]:
    """How much of run ``res`` its one-ulp ``twins`` reproduce: for each channel the number of
    records up to the first that a twin moved by more than ``TOL / MARGIN`` (of its unit's
    scale), the summary figures that one moved so, and the most a twin moved the rest."""
    ref_summary = json.loads(summary_text(res.summary.to_dict()))
    sc = scales(res.channels, ref_summary)
    steady = {k: len(v) for k, v in res.channels.items()}
    unsteady = set()
    for twin in twins:
        for key, ref in res.channels.items():
            got = np.asarray(twin.channels.get(key, []), dtype=float)
            n = min(len(got), len(ref))
            s = sc.get(unit(key), 0.0)
            d = np.abs(got[:n] - np.asarray(ref, dtype=float)[:n])
            d = np.where(np.isnan(d), np.where(np.isnan(got[:n]) == np.isnan(ref[:n]), 0.0, np.inf), d)
            bad = np.flatnonzero(d > TOL / MARGIN * s) if s > 0 else np.flatnonzero(d > 0)
            steady[key] = min(steady[key], int(bad[0]) if len(bad) else n)
        diff = differences(twin.channels, json.loads(summary_text(twin.summary.to_dict())), res.channels, ref_summary)
        unsteady |= {k[len("summary."):] for k, v in diff.items() if k.startswith("summary.") and v > TOL / MARGIN}
    worst = max((max(differences(t.channels, json.loads(summary_text(t.summary.to_dict())), res.channels, ref_summary,
                                 steady, unsteady).values(), default=0.0) for t in twins), default=0.0)
    return steady, sorted(unsteady), worst


def bit_differences(channels: dict, summary: dict, ref_channels: dict, ref_summary: dict) -> list[str]:
    """The stored channels and summary entries that are not bit-identical to the reference (but
    :data:`LANCZOS`, :data:`NOT_COMPARED` and channels or figures added since)."""
    out = [k for k, v in ref_channels.items()
           if k not in channels or not np.array_equal(channels[k], v, equal_nan=True)]
    got = flat({k: v for k, v in summary.items() if k not in NOT_COMPARED})
    ref = flat({k: v for k, v in ref_summary.items() if k not in NOT_COMPARED})
    return out + [k for k, v in ref.items() if k not in LANCZOS and got.get(k, KeyError) != v]


COUNTS = {"mean_contacts": ("felt_contacts.points_per_step",)}
"""Summary figures that count the same events as another: where the twins moved the key's count,
the values' are not reproducible either, though a twin may leave an integer count equal by chance.
(double_uneven_quilt: its twins moved ``mean_contacts``, the contact points over the records, and
left the felt's points over every step equal; on an AVX2 processor the latter came out 2 points
higher over 647 steps, the references' being AVX-512's, every channel's steady part within TOL.)"""


def with_counts(unsteady) -> list[str]:
    """``unsteady`` with the figures that count what an unsteady one counts (:data:`COUNTS`)."""
    out = set(unsteady)
    for key, also in COUNTS.items():
        if key in out:
            out |= set(also)
    return sorted(out)


def load(name: str) -> dict:
    """Case ``name``'s reference: ``channels``, ``summary``, ``versions``, ``steady`` (None: all)
    and ``unsteady`` (:func:`steadiness`)."""
    path = HERE / f"{name}.npz"
    if not path.exists():
        raise FileNotFoundError(f"no reference for case {name}: python tests/reference/cases.py --write {name}")
    ref = np.load(path)
    meta = json.loads(str(ref["steadiness"])) if "steadiness" in ref.files else {"steady": None, "unsteady": []}
    meta["unsteady"] = with_counts(meta["unsteady"])
    return {"channels": {k[3:]: ref[k] for k in ref.files if k.startswith("ch_")},
            "summary": json.loads(str(ref["summary"])), "versions": json.loads(str(ref["versions"])), **meta}


def write(names, check: bool = True) -> None:
    """Write the references of ``names``; with ``check``, each case's steady part too (module
    docstring), printed: the channels steady to less than their end, and the unsteady figures."""
    for name in names:
        res = run_case(name)
        meta = {"steady": None, "unsteady": []}
        if check:
            steady, unsteady, worst = steadiness(res, [run_case(name, twin) for twin in TWINS])
            meta = {"steady": steady, "unsteady": with_counts(unsteady)}
        np.savez_compressed(HERE / f"{name}.npz", summary=summary_text(res.summary.to_dict()), versions=json.dumps(versions()),
                            steadiness=json.dumps(meta), **{f"ch_{k}": v for k, v in res.channels.items()})
        print(name, res.summary.stop_reason, f"{res.summary.sim_s:.2f} s", f"{res.summary.wall_s:.1f} s wall",
              flush=True)
        if check:
            t = np.asarray(res.channels["t_s"])
            short = {k: n for k, n in meta["steady"].items() if n < len(res.channels[k])}
            print(f"  {'steady: every record and figure' if not short and not meta['unsteady'] else 'steady part'}: "
                  f"one-ulp twins moved it {worst:.1e} at most (TOL {TOL:g}, TOL / MARGIN {TOL / MARGIN:g})")
            by_time: dict[str, list[str]] = {}
            for k, n in short.items():
                by_time.setdefault(f"to {t[n - 1]:.2f} s" if n else "no record", []).append(k)
            for when, keys in by_time.items():
                print(f"  steady {when} (of {t[-1]:.2f} s): {', '.join(keys)}")
            if meta["unsteady"]:
                print("  unsteady figures:", ", ".join(meta["unsteady"]))


if __name__ == "__main__":
    if "--write" not in sys.argv:
        sys.exit(__doc__)
    write([a for a in sys.argv[1:] if not a.startswith("--")] or list(CASES), check="--no-check" not in sys.argv)
