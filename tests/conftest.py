import os

# the tests render headless, as the quiltroll command does (cli.main): before mujoco is imported
os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from quiltroll import scenario_io  # noqa: E402


@pytest.fixture
def default_scenario():
    return scenario_io.default()
