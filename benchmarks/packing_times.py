"""How long a 3D column takes to pack, and how dense it is (not CI).

    python benchmarks/packing_times.py                  # every case at radii x2, case 1 full
    python benchmarks/packing_times.py --method pour --cases 1 --scales 2

Each column is packed afresh (no cache) with :func:`granular.scenes.collapse.pack_column`;
printed: spheres, Table 2's count at full size, porosity of the column region, seconds
(the first line includes compiling the kernels unless the numba cache is warm).
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granular.scenes.collapse import (CASES, TABLE1, case_geometry,  # noqa: E402
                                      column_porosity, pack_column)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--method", default="distribute", choices=("distribute", "pour"))
    p.add_argument("--cases", default="1,2,3,4,5,6")
    p.add_argument("--scales", default="2")
    p.add_argument("--full-case", type=int, default=1, help="also this case at full size "
                   "(0: none)")
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    runs = [(int(c), float(s)) for s in a.scales.split(",") for c in a.cases.split(",")]
    if a.full_case:
        runs.append((a.full_case, 1.0))
    print(f"packing_times: 3D columns by {a.method!r}, seed {a.seed}")
    print(f"  {'case':>4s} {'radii':>6s} {'spheres':>8s} {'Table 2':>8s} {'porosity':>9s} "
          f"{'seconds':>8s}")
    for case, scale in runs:
        L, H, _ = case_geometry(case)
        t = time.perf_counter()
        pos, radius = pack_column(3, L, H, r_min=TABLE1["r_min"] * scale, seed=a.seed,
                                  cache=False, method=a.method)
        seconds = time.perf_counter() - t
        table = f"{CASES[case][0]:8d}" if scale == 1.0 else f"{'':8s}"
        print(f"  {case:4d} {'x' + format(scale, 'g'):>6s} {len(radius):8d} {table} "
              f"{column_porosity(pos, radius, 3, L, H):9.4f} {seconds:8.1f}", flush=True)


if __name__ == "__main__":
    main()
