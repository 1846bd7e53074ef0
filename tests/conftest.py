import pytest

from quiltroll import presets


@pytest.fixture
def default_scenario():
    return presets.default()
