"""Fuzzing (hypothesis): no input makes quiltroll raise an unhandled exception.

Generated scenario TOMLs (random sections and keys, known and unknown; values of every type and
magnitude, NaN and inf, nested tables; malformed text), current-log CSVs and command lines must
each either load / run, or be refused with ``ScenarioError`` -- on the command line the one-line
``quiltroll: error: FIELD: ALLOWED`` and exit code 2, with no traceback.

What a fuzzed run costs is bounded here, not what it does: the command-line fuzz steps at most a
few steps of each run (``Run.advance`` is cut short, so the whole path after it -- results with
one record or none, figures, report -- runs too), and scenarios that load are built and stepped
on grids of at most 6 x 3 fragments.
"""

import json
import math
import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
import tomli_w  # noqa: E402
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from quiltroll import cli, engine, presets, scenario_io  # noqa: E402
from quiltroll.errors import ScenarioError  # noqa: E402

DEFAULT = presets.default_dict()
SECTIONS = list(DEFAULT)
KEYS = {sec: list(vals) for sec, vals in DEFAULT.items()}

floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10, max_value=10),
    st.sampled_from([0.0, -0.0, 1e-300, 1e-12, 1e-6, 1e6, 1e12, 1e300, -1.0, float("nan"), float("inf")]),
)
scalars = st.one_of(floats, st.integers(min_value=-10**20, max_value=10**20), st.booleans(),
                    st.text(max_size=12), st.just("auto"), st.sampled_from(["arc", "points", "double", "roll"]))
values = st.one_of(scalars, st.lists(scalars, max_size=3), st.dictionaries(st.text(max_size=5), scalars, max_size=2))


@st.composite
def overlays(draw):
    """A TOML overlay: mostly known sections and keys with random values, some unknown ones."""
    out = {}
    for _ in range(draw(st.integers(1, 4))):
        sec = draw(st.one_of(st.sampled_from(SECTIONS), st.text(min_size=1, max_size=8)))
        table = out.setdefault(sec, {})
        if not isinstance(table, dict):
            continue
        for _ in range(draw(st.integers(0, 3))):
            key = draw(st.one_of(st.sampled_from(KEYS.get(sec, ["x"])), st.text(min_size=1, max_size=8)))
            table[key] = draw(values)
    if draw(st.booleans()):
        out[draw(st.text(min_size=1, max_size=6))] = draw(scalars)  # a top-level scalar
    return out


def _dump(overlay: dict) -> str:
    try:
        return tomli_w.dumps(overlay)
    except (TypeError, ValueError):  # not representable in TOML (e.g. a dict key collision)
        return "[quilt]\nrows = = 3\n"


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(overlays())
@example({"greenhouse": {"profile_csv": "auto"}})  # loaded, and saved as an absolute path it never was
def test_fuzzed_scenarios_load_or_are_refused(tmp_path_factory, overlay):
    """A scenario that loads holds every value the file gave (an int where a float is asked, as a
    float) and survives a save and reload unchanged; one refused says why in one line."""
    path = tmp_path_factory.mktemp("sc") / "s.toml"
    path.write_text(_dump(overlay))
    try:
        sc = scenario_io.load(path)
    except ScenarioError as exc:
        assert "\n" not in str(exc) and str(exc)
        return
    got = sc.to_dict()
    for sec, table in overlay.items():
        for key, value in table.items():
            assert got[sec][key] == value and type(got[sec][key]) in (type(value), float), (sec, key)
    again = path.with_name("again.toml")
    again.write_text(sc.dumps())
    assert scenario_io.load(again).to_dict() == got


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=200))
def test_fuzzed_toml_text_loads_or_is_refused(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("sc") / "s.toml"
    path.write_text(text)
    try:
        scenario_io.load(path)
    except ScenarioError as exc:
        assert "\n" not in str(exc)


# numeric keys of the default, perturbed across magnitudes within and beyond their ranges
NUMERIC = [(s, k) for s, vals in DEFAULT.items() for k, v in vals.items()
           if isinstance(v, (int, float)) and not isinstance(v, bool)]


@st.composite
def perturbed(draw):
    changes: dict = {"quilt": {"rows": draw(st.integers(2, 6)), "columns": draw(st.integers(1, 3))}}
    for _ in range(draw(st.integers(1, 3))):
        sec, key = draw(st.sampled_from(NUMERIC))
        if (sec, key) in (("quilt", "rows"), ("quilt", "columns")):
            continue
        base = DEFAULT[sec][key]
        factor = draw(st.sampled_from([0.0, 1e-6, 1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, 1e6, -1.0]))
        changes.setdefault(sec, {})[key] = type(base)(base * factor) if isinstance(base, float) else int(base * factor)
    return changes


# a step ten times too long for the bushings: the first record is 31 mm deep in the roof
BLOWS_UP = {"quilt": {"rows": 4, "columns": 2, "grid": "full"}, "numerics": {"timestep_s": 0.05}}


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(perturbed())
@example(BLOWS_UP)
def test_scenarios_that_load_also_build_and_step(changes):
    """Legal but odd values: either refused, or built and stepped 20 steps to a stop reason. A
    run that does not say it diverged has only finite records, none deeper in a contact than the
    scenario's limit: the divergence check misses nothing it should see. One that says so kept
    its records up to then."""
    try:
        sc = scenario_io.load(None, changes)
    except ScenarioError:
        return
    run = engine.Run(sc, duration_s=20 * min(0.002, 1.0))
    run.n_steps = min(run.n_steps, 20)
    run.advance()
    res = run.result()
    reason = res.summary.stop_reason
    assert reason in ("duration", "wound", "released") or reason.startswith("diverged: ")
    ch = res.channels
    if reason.startswith("diverged: "):
        assert len(ch["t_s"]) >= 1
        return
    assert all(np.all(np.isfinite(v)) for v in ch.values())
    assert np.all(ch["max_penetration_m"] <= sc.max_penetration_m)


csv_cells = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-5, 5).map(str),
                      st.text(alphabet="0123456789.-eE ,#\"x", max_size=6), st.just(""))


@st.composite
def current_logs(draw):
    header = draw(st.lists(st.sampled_from(["t_s", "t_ms", "test", "left_A", "right_mA", "I", "x_A", ""]),
                           min_size=0, max_size=4))
    rows = draw(st.lists(st.lists(csv_cells, min_size=0, max_size=5), max_size=6))
    return "\n".join([",".join(header)] + [",".join(r) for r in rows]) + draw(st.sampled_from(["", "\n"]))


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert cli.main(["run", "--out", str(out), "--duration", "1.0", "--quiet"]) == 0
    return out


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(current_logs())
@example("t_s,left_A\n0,1.0\n0.5,1.2\n1.0,1.1\n")
def test_fuzzed_current_logs_validate_or_are_refused(tmp_path_factory, short_run, capsys, text):
    d = tmp_path_factory.mktemp("val")
    (d / "log.csv").write_text(text)
    try:
        code = cli.main(["validate", str(d / "log.csv"), "--run", str(short_run), "--torque-constant", "2.0",
                         "--out", str(d / "out")])
    except SystemExit as exc:  # argparse
        code = exc.code
    assert code in (0, 2)
    err = capsys.readouterr().err
    if code == 2:  # refused: one line, naming the log
        assert len(err.strip().splitlines()) == 1 and str(d / "log.csv") in err
        assert not (d / "out").exists()
        return
    # validated: every measure a finite number, of a log with at least two finite points
    metrics = json.loads((d / "out" / "validation.json").read_text())["mean"]
    assert metrics and all(math.isfinite(v) for v in metrics.values())


OPTION_VALUES = st.one_of(st.sampled_from(["0", "-1", "nan", "inf", "1e9", "0.02", "1", "3", "auto", "x", "", "dry,wet",
                                           "35,70", "uniform,roll", "0,5", "a,b", "--quiet"]),
                          st.text(max_size=6))


@st.composite
def argvs(draw, tmp):
    cmd = draw(st.sampled_from(["run", "theory", "study", "size", "render", "validate", "bogus"]))
    opts = {
        "run": ["--out", "--duration", "--checkpoint-every", "--resume", "--quiet"],
        "theory": ["--out"],
        "study": ["--scenario", "--out", "--jobs", "--duration", "--grid", "--rows", "--dt", "--grading", "--columns"],
        "size": ["--out", "--jobs", "--conditions", "--duration", "--service-factor"],
        "render": ["--times", "--out", "--fps", "--duration"],
        "validate": ["--scenario", "--run", "--torque-constant", "--calibrate", "--no-load-current", "--out"],
        "bogus": ["--x"],
    }[cmd]
    argv = [cmd]
    if cmd == "study":
        argv.append(draw(st.sampled_from(["table2", "convergence", "nope"])))
    if cmd in ("render", "validate") or (cmd in ("run", "theory", "size") and draw(st.booleans())):
        argv.append(draw(st.sampled_from([str(tmp / "missing.toml"), str(tmp / "bad.toml"), str(tmp), "x.csv"])))
    for _ in range(draw(st.integers(0, 4))):
        opt = draw(st.sampled_from(opts))
        argv += [opt] if opt == "--quiet" else [opt, draw(OPTION_VALUES)]
    outdir = str(tmp / "out")
    for i, a in enumerate(argv):  # every output folder under tmp
        if a == "--out" and i + 1 < len(argv):
            argv[i + 1] = outdir
    return argv


def test_fuzzed_command_lines_run_or_are_refused(tmp_path, monkeypatch, capsys):
    (tmp_path / "bad.toml").write_text("[quilt]\nthickness_m = -1\n")
    # at most 3 steps of any run (and a study's cases run in this process)
    original = engine.Run.advance

    def advance(self, *args, **kwargs):
        self.n_steps = min(self.n_steps, self.st.steps + 3)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(engine.Run, "advance", advance)
    monkeypatch.setattr("os.cpu_count", lambda: 1)
    monkeypatch.chdir(tmp_path)

    @settings(max_examples=int(os.environ.get("QUILTROLL_FUZZ_CLI", "60")), deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(argvs(tmp_path))
    def check(argv):
        if argv[0] in ("study", "size"):
            argv += ["--jobs", "1"]
        try:
            code = cli.main(argv)
        except SystemExit as exc:
            code = exc.code
        err = capsys.readouterr().err
        assert code in (0, 1, 2, 130, 143), (argv, code)
        assert "Traceback" not in err, argv
        if code == 2:
            lines = [x for x in err.strip().splitlines() if x.strip()]
            assert len(lines) == 1 and lines[0].startswith("quiltroll"), (argv, err)

    check()
