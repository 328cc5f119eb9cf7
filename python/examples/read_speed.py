#!/usr/bin/env python3
"""Read speed of sphear_data on a dataset: samples/s for a few field sets, one process.

    python3 python/examples/read_speed.py out/quickstart [--repeat 3]
"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import sphear_data  # noqa: E402

SETS = {
    "annotation only": ("landmarks_2d", "visibility", "camera"),
    "image + landmarks (no EXR)": ("image", "landmarks_2d", "visibility"),
    "image + label": ("image", "label"),
    "everything (EXR masks)": None,
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("data")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    ds0 = sphear_data.open(a.data)
    s = ds0[0]
    print("%s: %d samples, layout %s, %dx%d" % (a.data, len(ds0), ds0.layout, s["image"].shape[1],
                                              s["image"].shape[0]))
    for name, fields in SETS.items():
        ds = sphear_data.open(a.data, fields=fields)
        best = 0.0
        for _ in range(a.repeat):  # best of: the page cache is warm after the first pass
            t = time.perf_counter()
            for _s in ds:
                pass
            best = max(best, len(ds) / (time.perf_counter() - t))
        print("  %-28s %8.0f samples/s" % (name, best))


if __name__ == "__main__":
    main()
