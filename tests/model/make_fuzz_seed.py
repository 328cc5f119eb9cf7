#!/usr/bin/env python3
"""Writes the fuzz_model seed corpus: tiny but valid model files (3 vertices, 1 triangle) in
the format hm_model_load reads (format version 2: safetensors layout, CRC-32 of every tensor
in __metadata__ "crc32.<name>", and "header_crc32" over prefix + header + padding with its
own 8 digits as '0'), with float32 and float16 deltas, plus a few broken variants.
An independent writer of the format: if the C loader accepts these, the spec in
model/head/hm_internal.h and model/head/hm_st.c says what the code does. Usage: make_fuzz_seed.py OUTDIR"""
import json
import struct
import sys
import zlib

EXPR = ("browDown_L browDown_R browInnerUp_L browInnerUp_R browOuterUp_L browOuterUp_R cheekPuff_L "
        "cheekPuff_R cheekSquint_L cheekSquint_R eyeBlink_L eyeBlink_R eyeLookDown_L eyeLookDown_R "
        "eyeLookIn_L eyeLookIn_R eyeLookOut_L eyeLookOut_R eyeLookUp_L eyeLookUp_R eyeSquint_L "
        "eyeSquint_R eyeWide_L eyeWide_R jawForward jawLeft jawOpen jawRight mouthClose mouthDimple_L "
        "mouthDimple_R mouthFrown_L mouthFrown_R mouthFunnel mouthLeft mouthLowerDown_L "
        "mouthLowerDown_R mouthPress_L mouthPress_R mouthPucker mouthRight mouthRollLower "
        "mouthRollUpper mouthShrugLower mouthShrugUpper mouthSmile_L mouthSmile_R mouthStretch_L "
        "mouthStretch_R mouthUpperUp_L mouthUpperUp_R noseSneer_L noseSneer_R").split()
NPART = 46


def tiny(f16):
    nv0 = nv = 3
    f = lambda v: struct.pack("<%df" % len(v), *v)
    i32 = lambda v: struct.pack("<%di" % len(v), *v)
    h = lambda v: struct.pack("<%de" % len(v), *v)
    dl = h if f16 else f
    dt = "F16" if f16 else "F32"
    lmv, lmw = [], []
    for l in range(478):
        lmv += [-1, -1, -1] if l in (468, 473) else [0, 1, 2]
        lmw += [0, 0, 0] if l in (468, 473) else [0.2, 0.3, 0.5]
    parts = [0, 1] + [1, 0] * (NPART - 1)
    t = [  # name, dtype, shape, bytes
        ("template", "F32", [nv0, 3], f([0, 0, 0, 0.1, 0, 0, 0, 0.1, 0.05])),
        ("vertex_source", "I32", [nv], i32([0, 1, 2])),
        ("uv", "F32", [nv, 2], f([0, 0, 1, 0, 0, 1])),
        ("triangles", "I32", [1, 3], i32([0, 1, 2])),
        ("triangle_part", "U8", [1], bytes([0])),
        ("triangle_label", "U8", [1], bytes([1])),
        ("triangle_region", "U8", [1], bytes([1])),
        ("part_ranges", "I32", [NPART, 2], i32(parts)),
        ("identity_deltas", dt, [100, nv0, 3], dl([0.001 * ((k % 7) - 3) for k in range(100 * nv0 * 3)])),
        ("expression_deltas", dt, [53, nv0, 3], dl([0.002 * ((k % 5) - 2) for k in range(53 * nv0 * 3)])),
        ("pupil_deltas", dt, [2, nv0, 3], dl([0.0] * (2 * nv0 * 3))),
        ("landmark_vertices", "I32", [478, 3], i32(lmv)),
        ("landmark_weights", "F32", [478, 3], f(lmw)),
        ("eye_rotated_range", "I32", [2, 2], i32([0, 3, 0, 3])),
        ("eye_centre_offset", "F32", [2, 3], f([0, 0, -0.01, 0, 0, -0.01])),
        ("eye_axis", "F32", [2, 3], f([0, 0, 1, 0, 0, 1])),
        ("eye_look_deg", "F32", [2, 4], f([30] * 8)),
        ("neck_pivot_blend", "F32", [5], f([0, 0.01, 0.01, -0.1, 0.0])),
        ("ict68_vertices", "I32", [68], i32(list(range(68)))),
        ("lid_margin_right_upper", "I32", [2], i32([0, 1])),
        ("lid_margin_right_lower", "I32", [2], i32([1, 2])),
        ("lid_margin_left_upper", "I32", [2], i32([0, 2])),
        ("lid_margin_left_lower", "I32", [1], i32([2])),
    ]
    meta = {"name": "fuzz seed", "expression_names": json.dumps(EXPR, separators=(",", ":")),
            "format_version": "2", "deltas_dtype": dt}
    for name, _, _, b in t:
        meta["crc32." + name] = "%08x" % (zlib.crc32(b) & 0xffffffff)
    meta["header_crc32"] = "00000000"
    hdr, off, data = {"__metadata__": meta}, 0, b""
    for name, d, shape, b in t:
        pad = (-off) % 64
        data += b"\0" * pad
        off += pad
        hdr[name] = {"dtype": d, "shape": shape, "data_offsets": [off, off + len(b)]}
        data += b
        off += len(b)
    js = json.dumps(hdr, separators=(",", ":")).encode()
    js += b" " * ((-len(js)) % 8)
    buf = bytearray(struct.pack("<Q", len(js)) + js + data)
    key = b'"header_crc32":"'
    pos = buf.index(key) + len(key)
    buf[pos:pos + 8] = b"%08x" % (zlib.crc32(bytes(buf[:8 + len(js)])) & 0xffffffff)
    return bytes(buf)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    a, b = tiny(False), tiny(True)
    seeds = {"tiny_f32.safetensors": a, "tiny_f16.safetensors": b,
             "truncated.safetensors": a[:len(a) // 2], "header_only.safetensors": a[:8 + struct.unpack("<Q", a[:8])[0]],
             "empty_header.safetensors": struct.pack("<Q", 8) + b"{}      "}
    for n, d in seeds.items():
        with open("%s/%s" % (out, n), "wb") as fh:
            fh.write(d)


if __name__ == "__main__":
    main()
