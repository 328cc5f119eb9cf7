"""A sphear-gen output folder as a sequence of samples (both layouts).

The sample list is the dataset's commit log: records/NNNNNN.json (one per finished sample, the
last file sphear-gen writes for it), or manifest.jsonl when records/ is absent. Layout "files"
reads images/, annotations/, masks/ (and labels/ when present); layout "webdataset" reads the
members of shards/shard-NNNNNN.tar in place, by offset, without unpacking them. Nothing is
opened until a sample is read, and open files are per process, so a dataset object can be
handed to forked DataLoader workers.
"""

import io
import json
import os
import tarfile
import zlib

import numpy as np
from PIL import Image

from .exr import exr_channel_names, read_exr
from .labels import load_labels

ANNOTATION_FIELDS = ("landmarks_2d", "landmarks_3d", "visibility", "landmarks_68",
                     "visibility_68", "face_box", "camera", "head_pose", "gaze", "params",
                     "lighting", "missing_teeth", "seed", "width", "height", "format", "jaw_68",
                     "face_mask", "face_mask_area")
# mask fields: the EXR channels each is made of (first match wins: newer names, then older)
MASK_FIELDS = {
    "label": (("label",),),
    "tmpl": (("tmpl.X", "tmpl.Y", "tmpl.Z"),),
    "depth": (("Z",), ("depth.Z",), ("depth",)),
    "normals": (("N.X", "N.Y", "N.Z"),),
    "alpha": (("A",),),
    "albedo": (("albedo.R", "albedo.G", "albedo.B"),),
    "behind_hair_label": (("behind_hair.label",),),
    "behind_hair_tmpl": (("behind_hair.tmpl.X", "behind_hair.tmpl.Y", "behind_hair.tmpl.Z"),),
}
ALL_FIELDS = ("image", "id", "index") + ANNOTATION_FIELDS + tuple(MASK_FIELDS)
_ARRAYS = {"landmarks_2d": np.float32, "landmarks_3d": np.float32, "visibility": np.uint8,
           "landmarks_68": np.float32, "visibility_68": np.uint8, "face_box": np.float32}
_ROLE_BY_FOLDER = {"images": "image", "annotations": "annotation", "masks": "masks",
                   "labels": "label"}
_ROLE_BY_SUFFIX = {"png": "image", "jpg": "image", "jpeg": "image", "image.exr": "image",
                   "json": "annotation", "label.png": "label", "labels.png": "label"}


class CorruptSample(ValueError):
    """A sample whose file does not match its record's CRC, or cannot be decoded."""


def _arrays(obj):
    """Nested JSON with every list of numbers turned into a float64 array."""
    if isinstance(obj, dict):
        return {k: _arrays(v) for k, v in obj.items()}
    if isinstance(obj, list) and obj and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) or
            isinstance(x, list) and x and all(isinstance(y, (int, float)) for y in x)
            for x in obj):
        try:
            return np.asarray(obj, np.float64)
        except ValueError:  # ragged
            return obj
    return obj


def decode_annotation(data, fields=None):
    """Annotation JSON (bytes, str or parsed dict) -> the sample's annotation fields."""
    a = data if isinstance(data, dict) else json.loads(data)
    out = {}
    for k in ANNOTATION_FIELDS + ("id", "index"):
        if k not in a or (fields is not None and k not in fields):
            continue
        v = a[k]
        if k in _ARRAYS:
            out[k] = np.asarray(v, _ARRAYS[k])
        elif k in ("camera", "head_pose", "gaze"):
            out[k] = _arrays(v)
        elif k == "face_mask" and isinstance(v, dict):
            out[k] = decode_rle(v)
        else:
            out[k] = v
    return out


def decode_rle(rle):
    """COCO uncompressed RLE ({"size": [h, w], "counts": [...]}, column-major runs starting
    with background) -> (h, w) bool array."""
    h, w = rle["size"]
    counts = np.asarray(rle["counts"], np.int64)
    if counts.sum() != h * w:
        raise ValueError("RLE counts sum to %d, not %d x %d" % (counts.sum(), h, w))
    flat = np.repeat(np.arange(len(counts)) % 2 == 1, counts)
    return flat.reshape(w, h).T.copy()


def decode_image(data):
    """Image bytes (PNG, JPEG: HxWx3 uint8; EXR: HxWx3 float32, linear) -> array."""
    if data[:4] == b"\x76\x2f\x31\x01":
        ch = read_exr(data)
        return np.stack([ch[c].astype(np.float32) for c in ("R", "G", "B")], -1)
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGB"))


def _pick(ch, alternatives):
    for names in alternatives:
        if all(n in ch for n in names):
            return names
    return None


def decode_masks(src, fields=None):
    """Masks EXR (path or bytes) -> dict of the mask fields it holds (label HxW int64, tmpl
    HxWx3 float32, depth HxW float32, normals HxWx3 float32, alpha HxW float32, ...)."""
    want = [f for f in MASK_FIELDS if fields is None or f in fields]
    names = set()
    for f in want:
        for alt in MASK_FIELDS[f]:
            names.update(alt)
    ch = read_exr(src, channels=names)
    out = {}
    for f in want:
        got = _pick(ch, MASK_FIELDS[f])
        if got is None:
            continue
        if len(got) == 1:
            a = ch[got[0]]
            out[f] = a.astype(np.int64) if a.dtype == np.uint32 else a.astype(np.float32)
        else:
            out[f] = np.stack([ch[n].astype(np.float32) for n in got], -1)
    return out


def decode_label_png(data):
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im).astype(np.int64)


class _Tar:
    """Offsets of a shard's members, read from its headers once; data read by seek."""

    def __init__(self, path):
        self.path = path
        self.members = {}  # name -> [(offset, size), ...] in tar order (a name may repeat)
        self.order = []
        with tarfile.open(path, "r:") as t:
            for m in t:
                if m.isfile():
                    self.order.append((m.name, len(self.members.get(m.name, ()))))
                    self.members.setdefault(m.name, []).append((m.offset_data, m.size))
        self._f, self._pid = None, None

    def read(self, name, k=0):
        if len(self.members.get(name, ())) <= k:
            raise CorruptSample("%s: no member %s" % (self.path, name))
        if self._f is None or self._pid != os.getpid():  # a forked worker opens its own
            self._f, self._pid = open(self.path, "rb"), os.getpid()
        off, size = self.members[name][k]
        self._f.seek(off)
        data = self._f.read(size)
        if len(data) != size:
            raise CorruptSample("%s: member %s is truncated" % (self.path, name))
        return data

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_f"] = d["_pid"] = None
        return d


class SphearDataset:
    """Samples of one dataset folder. Use sphear_data.open(DIR, ...)."""

    def __init__(self, root, fields=None, split=None, verify=False):
        self.root = os.fspath(root)
        if not os.path.isdir(self.root):
            raise FileNotFoundError("%s: no such dataset folder" % self.root)
        if fields is not None:
            fields = tuple(fields)
            bad = [f for f in fields if f not in ALL_FIELDS]
            if bad:
                raise ValueError("unknown field(s) %s; fields are %s" % (bad, ", ".join(ALL_FIELDS)))
        self.fields = fields
        self.verify = verify
        self.records = self._records()
        if split is not None:
            self.records = self._split(split)
        self.split = split
        self.layout = self._layout()
        self._labels = None
        self._tars = {}

    # -- sample list --------------------------------------------------------------------
    def _records(self):
        rdir = os.path.join(self.root, "records")
        recs = []
        if os.path.isdir(rdir):
            for n in sorted(os.listdir(rdir)):
                if not n.endswith(".json") or ".tmp." in n:
                    continue
                p = os.path.join(rdir, n)
                with open(p, "r", encoding="utf-8") as f:
                    try:
                        recs.append(json.load(f, object_pairs_hook=_keep_dups))
                    except json.JSONDecodeError as e:
                        raise CorruptSample("%s: %s" % (p, e)) from None
        else:
            p = os.path.join(self.root, "manifest.jsonl")
            if not os.path.exists(p):
                raise FileNotFoundError("%s: neither records/ nor manifest.jsonl: not a sphear-gen "
                                        "dataset (or no sample finished yet)" % self.root)
            with open(p, "r", encoding="utf-8") as f:
                for line_no, line in enumerate(f, 1):
                    if line.strip():
                        try:
                            recs.append(json.loads(line, object_pairs_hook=_keep_dups))
                        except json.JSONDecodeError as e:
                            raise CorruptSample("%s:%d: %s" % (p, line_no, e)) from None
        recs.sort(key=lambda r: r["index"])
        return recs

    def _split(self, split):
        p = os.path.join(self.root, "splits", "%s.txt" % split)
        if not os.path.exists(p):
            have = sorted(n[:-4] for n in os.listdir(os.path.join(self.root, "splits"))
                          if n.endswith(".txt")) if os.path.isdir(os.path.join(self.root, "splits")) else []
            raise FileNotFoundError("%s: no such split (splits here: %s)" % (p, ", ".join(have) or "none"))
        with open(p, "r", encoding="utf-8") as f:
            ids = [ln.strip() for ln in f if ln.strip() and not ln.startswith("#")]
        by_id = {r["id"]: r for r in self.records}
        missing = [i for i in ids if i not in by_id]
        if missing:
            raise CorruptSample("%s lists %d sample(s) with no record, e.g. %s"
                                % (p, len(missing), missing[0]))
        return [by_id[i] for i in ids]

    def _layout(self):
        if not self.records:
            return "webdataset" if os.path.isdir(os.path.join(self.root, "shards")) else "files"
        return "webdataset" if "members" in self.records[0] else "files"

    # -- sequence -----------------------------------------------------------------------
    def __len__(self):
        return len(self.records)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError("sample %d of %d" % (i, len(self)))
        return self.read(self.records[i])

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    @property
    def ids(self):
        return [r["id"] for r in self.records]

    @property
    def labels(self):
        if self._labels is None:
            self._labels = load_labels(self.root)
        return self._labels

    def __repr__(self):
        return "SphearDataset(%r, %d samples, layout %s%s)" % (
            self.root, len(self), self.layout, ", split %s" % self.split if self.split else "")

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_tars"] = {}
        return d

    # -- reading ------------------------------------------------------------------------
    def _want(self, *names):
        return self.fields is None or any(n in self.fields for n in names)

    def _check(self, name, data, crc, where):
        if self.verify and crc is not None and "%08x" % zlib.crc32(data) != crc:
            raise CorruptSample("%s: CRC-32 %08x, its record says %s"
                                % (where, zlib.crc32(data), crc))

    def _tar(self, rel):
        t = self._tars.get(rel)
        if t is None:
            t = self._tars[rel] = _Tar(os.path.join(self.root, rel))
            if self.verify:
                self._verify_shard(rel)
        return t

    def _verify_shard(self, rel):
        crc = 0
        with open(os.path.join(self.root, rel), "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                crc = zlib.crc32(block, crc)
        for r in self.records:
            want = r.get("crc32", {}).get(rel)
            if want is not None:
                if "%08x" % crc != want:
                    raise CorruptSample("%s/%s: CRC-32 %08x, record %s says %s"
                                        % (self.root, rel, crc, r["id"], want))
                break

    def _members(self, rec):
        """role ("annotation", "image", "masks", "label") -> (reader, crc, where)."""
        out = {}
        sid = rec["id"]
        if "members" in rec:
            shard = rec["files"][0]
            tar = self._tar(shard)
            crcs = {n: (c if isinstance(c, list) else [c]) for n, c in rec["members"].items()}
            exrs = []
            for name, k in tar.order:
                if not name.startswith(sid + "."):
                    continue
                suffix = name[len(sid) + 1:].lower()
                c = crcs.get(name, [])
                ent = (lambda n=name, k=k: tar.read(n, k), c[k] if k < len(c) else None,
                       "%s/%s:%s" % (self.root, shard, name))
                if suffix in ("exr", "masks.exr"):
                    exrs.append(ent)
                else:
                    role = _ROLE_BY_SUFFIX.get(suffix)
                    if role:
                        out[role] = ent
            # image.format = "exr" with masks: sphear-gen writes two members NNNNNN.exr, the
            # image first; a lone .exr is the image only when it has R, G, B (read() checks)
            if len(exrs) == 2 and "image" not in out:
                out["image"], out["masks"] = exrs
            elif exrs:
                out["masks"] = exrs[-1]
        else:
            crcs = rec.get("crc32", {})
            for rel in rec.get("files", list(crcs)):
                top = rel.split("/", 1)[0] if "/" in rel else ""
                role = _ROLE_BY_FOLDER.get(top)
                if role:
                    path = os.path.join(self.root, rel)
                    out[role] = (lambda p=path: _read_file(p), crcs.get(rel), path)
            lp = os.path.join(self.root, "labels", sid + ".png")
            if "label" not in out and os.path.exists(lp):
                out["label"] = (lambda p=lp: _read_file(p), None, lp)
        return out

    def read(self, rec):
        """The sample of one record (a dict of numpy arrays and plain values)."""
        m = self._members(rec)
        s = {"id": rec["id"], "index": rec["index"]}

        def get(key):
            reader, crc, where = m[key]
            try:
                data = reader()
            except OSError as e:
                raise CorruptSample("%s: %s" % (where, e.strerror or e)) from None
            self._check(key, data, crc, where)
            return data, where

        if "annotation" not in m:
            raise CorruptSample("record %s lists no annotation" % rec["id"])
        if self._want(*ANNOTATION_FIELDS):  # id and index come from the record
            data, where = get("annotation")
            try:
                s.update(decode_annotation(data, self.fields))
            except (ValueError, KeyError) as e:
                raise CorruptSample("%s: %s" % (where, e)) from None
        if ("members" in rec and "image" not in m and "masks" in m
                and _is_rgb_exr(m["masks"][0]())):
            m["image"] = m.pop("masks")  # webdataset, image.format = "exr", no masks
        if self._want("image"):
            if "image" not in m:
                raise CorruptSample("record %s lists no image" % rec["id"])
            data, where = get("image")
            try:
                s["image"] = decode_image(data)
            except Exception as e:  # PIL raises many kinds
                raise CorruptSample("%s: %s" % (where, e)) from None
        mask_fields = [f for f in MASK_FIELDS if self._want(f)]
        if "label" in m and "label" in mask_fields:
            data, where = get("label")
            s["label"] = decode_label_png(data)
            mask_fields.remove("label")
        if mask_fields and "masks" in m:
            data, where = get("masks")
            try:
                s.update(decode_masks(data, mask_fields))
            except ValueError as e:
                raise CorruptSample("%s: %s" % (where, e)) from None
        if self.fields is not None:
            s = {k: v for k, v in s.items() if k in self.fields or k in ("id", "index")}
        return s

    def verify_all(self):
        """Check every file of every sample against its record's CRC. Returns the list of
        problems (empty when all is well); reading stops at nothing."""
        bad = []
        old, self.verify = self.verify, True
        try:
            for r in self.records:
                try:
                    for key, (reader, crc, where) in self._members(r).items():
                        self._check(key, reader(), crc, where)
                except (CorruptSample, OSError) as e:
                    bad.append(str(e))
        finally:
            self.verify = old
        return bad


def _keep_dups(pairs):
    """JSON object hook: a repeated key keeps all its values, as a list in order."""
    d, rep = {}, set()
    for k, v in pairs:
        if k in d:
            if k not in rep:
                d[k] = [d[k]]
                rep.add(k)
            d[k].append(v)
        else:
            d[k] = v
    return d


def _is_rgb_exr(data):
    try:
        names = exr_channel_names(data)
    except ValueError:
        return False
    return {"R", "G", "B"} <= names and "label" not in names


def _read_file(path):
    with open(path, "rb") as f:
        return f.read()
