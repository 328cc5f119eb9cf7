#!/usr/bin/env python3
"""Writes the fuzz_hair seed corpus: small Cem Yuksel .hair files (model/hair/hr_io.h describes the
format) with and without a segments array, with thickness, transparency and colour arrays.
Usage: make_fuzz_seed.py OUTDIR"""
import struct
import sys


def hair(counts, flags, defseg=0, arrays=True):
    ns, np_ = len(counts), sum(counts)
    h = b"HAIR" + struct.pack("<IIII", ns, np_, flags, defseg) + struct.pack("<fff", 0.01, 0.0, 0.2)
    h += struct.pack("<ff", 0.2, 0.2) + b"fuzz seed".ljust(88, b"\0")
    assert len(h) == 128
    b = h
    if flags & 1:
        b += struct.pack("<%dH" % ns, *[c - 1 for c in counts])
    pts = []
    for s, c in enumerate(counts):
        for j in range(c):
            pts += [0.01 * s, 10.0 + 0.5 * j, 0.1 * j * j]
    b += struct.pack("<%df" % len(pts), *pts)
    if flags & 4:
        b += struct.pack("<%df" % np_, *[0.01] * np_)
    if flags & 8:
        b += struct.pack("<%df" % np_, *[0.0] * np_)
    if flags & 16:
        b += struct.pack("<%df" % (3 * np_), *[0.3] * (3 * np_))
    return b


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    seeds = {"segments_thickness.hair": hair([4, 2, 6], 1 | 2 | 4),
             "default_segments.hair": hair([5, 5, 5, 5], 2, defseg=4),
             "all_arrays.hair": hair([3, 1, 8], 1 | 2 | 4 | 8 | 16),
             "one_point.hair": hair([1], 1 | 2)}
    for n, d in seeds.items():
        with open("%s/%s" % (out, n), "wb") as fh:
            fh.write(d)


if __name__ == "__main__":
    main()
