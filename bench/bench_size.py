"""`quiltroll size` on the 60 m Liaoshen template with 2 workers (issue 13): wall time, the peak
resident memory of the command and of its workers, and the ratio to the target.

    python bench/bench_size.py [--jobs 2] [--target-s 600]

The target (10 min on 2 cores for the four built-in conditions) is this bench's own, not the
issue's: the issue asks for the time to be measured. Compare only runs made back to back.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--target-s", type=float, default=600.0)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "quiltroll", "size", "liaoshen_60x8", "--jobs", str(args.jobs),
                        "--out", tmp], check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        info = json.loads((Path(tmp) / "sizing.json").read_text())
    rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"quiltroll size liaoshen_60x8 --jobs {args.jobs}: {wall:.0f} s wall, target {args.target_s:.0f} s, "
          f"ratio {wall / args.target_s:.2f}; largest process {rss_mb:.0f} MB")
    print(info["answer"])


if __name__ == "__main__":
    main()
