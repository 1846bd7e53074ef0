"""Importing quiltroll changes nothing in the importing program (issue 12)."""

import json
import os
import subprocess
import sys


def test_import_has_no_side_effects():
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "MPLBACKEND")}
    # the raw rcParams entry (get_backend() would itself resolve a backend and import pyplot)
    code = ("import json, os, sys, matplotlib; raw = lambda: dict.__getitem__(matplotlib.rcParams, 'backend'); "
            "before = raw(); "
            "import quiltroll, quiltroll.plots, quiltroll.render, quiltroll.engine, quiltroll.studies; "
            "print(json.dumps({'gl': os.environ.get('MUJOCO_GL'), 'backend_kept': raw() == before, "
            "'pyplot': 'matplotlib.pyplot' in sys.modules}))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got == {"gl": None, "backend_kept": True, "pyplot": False}
