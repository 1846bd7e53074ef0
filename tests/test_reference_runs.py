"""The default and every example, run briefly, are bit-identical to ``tests/reference/`` (written
before the engine, model builder and CLI were split; ``tests/reference/cases.py --write`` rewrites
them where a change is meant to change results). Bit identity holds on the MuJoCo and numpy the
references were made with; on others the comparison is skipped, with the reason."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "reference"))
import cases  # noqa: E402


@pytest.mark.parametrize("name", list(cases.CASES))
def test_reference_run_is_bit_identical(name):
    ref = np.load(Path(cases.HERE, f"{name}.npz"))
    made_with = json.loads(str(ref["versions"]))
    if made_with != cases.versions():
        pytest.skip(f"references made with {made_with}, running {cases.versions()}")
    res = cases.run_case(name)
    stored = {k[3:]: ref[k] for k in ref.files if k.startswith("ch_")}
    assert sorted(stored) == sorted(res.channels)
    for key, values in stored.items():
        np.testing.assert_array_equal(res.channels[key], values, err_msg=f"{name}: {key}")
    assert cases.summary_text(res.summary) == str(ref["summary"])
