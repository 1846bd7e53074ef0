"""quiltroll: virtual prototype of solar-greenhouse insulation-quilt rolling machines on MuJoCo."""

import os

# Headless rendering (quiltroll.render) needs the GL backend chosen before MuJoCo is imported:
# EGL by default (Mesa's software renderer where there is no GPU); set MUJOCO_GL to override.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
