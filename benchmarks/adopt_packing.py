"""Put a saved packing where `granular collapse` looks for it (not part of CI).

    python benchmarks/adopt_packing.py CASE DIM SCALE SEED PACKING.npz

A packing is cached under a name made of its arguments and of the source of the code
that makes it (granular.scenes.collapse.pack_column), so any change to that code makes
`granular collapse` pack the column anew. The full-size 3D packing of cases 3 and 6
(78,922 spheres) took 115 minutes on 2 cores by pouring; this copies one made by an earlier commit
(benchmarks/packings/) into the current code's cache slot, so that the runs of
docs/results.md can be repeated without packing again. The results then come from that
commit's packing and the current code's collapse.
"""
import argparse
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granular.scenes.collapse import (BOX_M, DEFAULT_PACKING, PACKING_METHODS,  # noqa: E402
                                      TABLE1, _packing_file, case_geometry)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("case", type=int)
    p.add_argument("dim", type=int, choices=(2, 3))
    p.add_argument("scale", type=float)
    p.add_argument("seed", type=int)
    p.add_argument("packing", help=".npz file with arrays pos [m] and radius [m]")
    p.add_argument("--method", choices=PACKING_METHODS,
                   help="the packing method whose slot it fills (default: the dimension's)")
    a = p.parse_args(argv)
    with np.load(a.packing) as f:
        pos, radius = f["pos"], f["radius"]
    if pos.shape != (len(radius), a.dim):
        sys.exit(f"{a.packing}: pos has shape {pos.shape}, expected ({len(radius)}, {a.dim}) "
                 f"for a {a.dim}D packing of {len(radius)} balls.")
    L, H, _ = case_geometry(a.case)
    dst = _packing_file(a.dim, L, H, TABLE1["r_min"] * a.scale, TABLE1["ratio"],
                        TABLE1["density"], a.seed, BOX_M[1],
                        a.method or DEFAULT_PACKING[a.dim])
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    shutil.copyfile(a.packing, dst)
    print(f"{len(radius)} balls -> {dst}")


if __name__ == "__main__":
    main()
