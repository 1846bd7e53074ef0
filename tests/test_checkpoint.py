"""Checkpoint and resume: a run of T seconds and one of T/2 resumed to T are bit-identical."""

import json

import numpy as np
import pytest

from quiltroll import cli


def _scenario(tmp_path, name, text):
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return str(p)


CASES = {
    # the single layout with the laid quilt asleep (sleepers' model fields, the servo programme)
    "single": '[quilt]\nlength_m = 2.0\nrows = 20\ncolumns = 3\ngrid = "full"\n[greenhouse]\napron_m = 0.0\n',
    # the double layout with the synchronisation controller (its integral) and a speed mismatch
    "double": ('[machine]\nlayout = "double"\n[quilt]\nlength_m = 2.0\ncolumns = 3\nrows = 35\nrow_grading = "uniform"\n'
               '[greenhouse]\napron_m = 0.0\n[drive]\nspeed_mismatch = 0.02\n'
               '[control]\nenabled = true\nstart_s = 0.2\nperiod_s = 0.05\n'),
}


@pytest.mark.parametrize("case", list(CASES))
def test_half_run_resumed_is_bit_identical(tmp_path, case):
    sc = _scenario(tmp_path, case, CASES[case])
    # T/2 = 1.03 s is off the record grid (records every 0.05 s): the checkpoint is taken before
    # the half run's last record, so the resumed run records where the long one does
    assert cli.main(["run", sc, "--out", str(tmp_path / "full"), "--duration", "2.06", "--quiet"]) == 0
    half = tmp_path / "half"
    assert cli.main(["run", sc, "--out", str(half), "--duration", "1.03", "--quiet",
                     "--checkpoint-every", "0.5"]) == 0
    assert (half / "checkpoint.pkl").is_file()
    assert cli.main(["run", "--resume", str(half), "--duration", "2.06", "--quiet"]) == 0
    full_csv = (tmp_path / "full" / "timeseries.csv").read_bytes()
    assert (half / "timeseries.csv").read_bytes() == full_csv
    a = np.load(tmp_path / "full" / "states.npz")
    b = np.load(half / "states.npz")
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    sa = json.loads((tmp_path / "full" / "summary.json").read_text())
    sb = json.loads((half / "summary.json").read_text())
    for key in ("max_torque_Nm", "t_at_max_s", "mean_torque_Nm", "sim_s", "steps", "motor_work_J", "stop_reason"):
        assert sa[key] == sb[key], key


def test_resume_errors_are_one_line(tmp_path, capsys):
    assert cli.main(["run", "--resume", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("quiltroll: error: --resume: no checkpoint.pkl") and "\n" not in err
    (tmp_path / "checkpoint.pkl").write_bytes(b"not a pickle")
    assert cli.main(["run", "--resume", str(tmp_path)]) == 2
    assert "not a readable checkpoint" in capsys.readouterr().err
