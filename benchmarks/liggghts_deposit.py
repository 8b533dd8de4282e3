"""The same collapse in LIGGGHTS as a granular run recorded in docs/results (not CI).

    python benchmarks/liggghts_deposit.py docs/results/case1_3d_s1.json --ranks 2

Reads a `granular collapse --dim 3 --json` record, writes the same case (same packing
seed, scale and model defaults) as a LIGGGHTS deck with `granular.liggghts.collapse_deck`,
runs it for the record's simulated time, reads the final dump back and measures the
deposit with granular's tools. Writes docs/results/liggghts_<record name>.json.
"""
import argparse
import json
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from granular.bench_liggghts import find_liggghts, liggghts_deposit  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("record")
    p.add_argument("--ranks", type=int, default=2)
    args = p.parse_args()
    with open(args.record) as f:
        ours = json.load(f)
    exe = find_liggghts()
    if exe is None:
        sys.exit("LIGGGHTS not found (apt-get install liggghts openmpi-bin)")
    work = tempfile.mkdtemp(prefix="liggghts-deposit-")
    dep, n, loop, wall = liggghts_deposit(exe, work, ours["case"], ours["scale"],
                                          ours.get("seed", 0), ours["sim_time_s"], args.ranks)
    out = dict(case=ours["case"], scale=ours["scale"], seed=ours.get("seed", 0),
               particles=n, sim_time_s=ours["sim_time_s"], ranks=args.ranks,
               loop_s=loop, wall_s=wall, height_mm=dep["height_mm"],
               length_mm=dep["length_mm"], angle_deg=dep["angle_deg"],
               granular=dict(height_mm=ours["height_mm"], length_mm=ours["length_mm"],
                             angle_deg=ours["angle_deg"], wall_s=ours["wall_s"]))
    name = os.path.basename(args.record)
    path = os.path.join(os.path.dirname(args.record), "liggghts_" + name)
    with open(path, "w") as f:
        json.dump(out, f, indent=2)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
