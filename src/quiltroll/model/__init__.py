"""Scenario -> MuJoCo model (the only MjSpec code). See :func:`build`."""

from quiltroll.model.build import Built, build

__all__ = ["Built", "build"]
