"""Where the 60 m template's step goes (issue 38 item 2): the constraint solver's iterations under
friction that holds (elliptic cones, impratio 100) against impratio 10, the first 4 s of
``liaoshen_60x8``'s roll-up, back to back in one process.

    python bench/solver_iterations.py
"""
import time, numpy as np, mujoco, sys
from quiltroll import scenario_io
from quiltroll.engine import Run
for label, over in (("elliptic100", {}), ("impratio10", {"contact": {"impratio": 10.0}})):
    sc = scenario_io.load("liaoshen_60x8").replace(**over)
    r = Run(sc, duration_s=4.0)
    st = r.st
    it = []
    t0 = time.perf_counter()
    while st.d.time < 4.0:
        st.step(); it.append(int(st.d.solver_niter[0]))
    w = time.perf_counter() - t0
    it = np.array(it)
    print(label, f"wall {w:.1f} s for 4 s; niter mean {it.mean():.1f} max {it.max()} at cap {(it >= st.m.opt.iterations).mean():.2%} (cap {st.m.opt.iterations}); nv {st.m.nv} nefc {st.d.nefc} solver {st.m.opt.solver} ls {st.m.opt.ls_iterations}")
