"""Where the 60 m template's step goes (issue 38 item 2): the constraint solver's Newton iterations
under friction that holds (elliptic cones, impratio 100) against impratio 10 and the pyramidal
cones of before issue 37, over the first 4 s of ``liaoshen_60x8``'s roll-up, back to back in one
process. Prints each one's wall time and iterations a step (mean, max, share at the solver's cap).

    python bench/solver_iterations.py
"""

from __future__ import annotations

import time

import numpy as np

from quiltroll import scenario_io
from quiltroll.engine import Run

FRICTIONS = {"elliptic, impratio 100 (default)": {},
             "elliptic, impratio 10": {"contact": {"impratio": 10.0}},
             "pyramidal, impratio 1": {"contact": {"cone": "pyramidal", "impratio": 1.0}}}
SIM_S = 4.0


def main() -> None:
    for label, overlay in FRICTIONS.items():
        st = Run(scenario_io.load("liaoshen_60x8").replace(**overlay), duration_s=SIM_S).st
        iterations = []
        t0 = time.perf_counter()
        while st.d.time < SIM_S:
            st.step()
            iterations.append(int(st.d.solver_niter[0]))
        wall = time.perf_counter() - t0
        it, cap = np.array(iterations), st.m.opt.iterations
        print(f"{label}: wall {wall:.1f} s for {SIM_S:.0f} s simulated; Newton iterations a step mean "
              f"{it.mean():.1f}, max {it.max()}, at the cap of {cap} {np.mean(it >= cap):.1%}")


if __name__ == "__main__":
    main()
