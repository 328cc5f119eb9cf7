"""OpenEXR reading for sphear-gen's masks and EXR images.

sphear-gen writes scanline EXRs with ZIP compression through OpenEXR's core library. Those are
decoded here with zlib and numpy alone: no thread pool, so it is safe in forked DataLoader
workers (OpenImageIO's and OpenEXR's global pools are not: a worker forked after the parent
read one EXR can hang on the pool's dead threads), and it reads from bytes as easily as from a
file (webdataset members are never written to disk). Files this reader does not handle (tiled,
multi-part, deep, or another compression, e.g. an EXR re-saved by another tool) go to
OpenImageIO when it is installed, with its pools switched off first.
"""

import os
import struct
import tempfile
import zlib

import numpy as np

_MAGIC = b"\x76\x2f\x31\x01"
_DTYPES = {0: np.dtype("<u4"), 1: np.dtype("<f2"), 2: np.dtype("<f4")}
_NO_COMPRESSION, _ZIPS, _ZIP = 0, 2, 3
_LINES = {_NO_COMPRESSION: 1, _ZIPS: 1, _ZIP: 16}
# read_exr's default backend; an environment variable so DataLoader workers inherit it
DEFAULT_BACKEND = os.environ.get("SPHEAR_DATA_EXR", "auto")


class ExrError(ValueError):
    """A file that is not a readable EXR (truncated, corrupt or unsupported)."""


class _Unsupported(Exception):
    pass


def _cstr(buf, pos, what):
    end = buf.find(b"\0", pos)
    if end < 0 or end - pos > 255:
        raise ExrError("header: unterminated %s" % what)
    return buf[pos:end].decode("latin-1"), end + 1


def _header(buf):
    if len(buf) < 8 or buf[:4] != _MAGIC:
        raise ExrError("not an OpenEXR file")
    (version,) = struct.unpack_from("<I", buf, 4)
    if version & 0xFF != 2:
        raise ExrError("OpenEXR version %d" % (version & 0xFF))
    if version & 0x1A00:  # tiled, deep, multi-part
        raise _Unsupported("tiled, deep or multi-part file")
    pos, attrs = 8, {}
    while True:
        if pos >= len(buf):
            raise ExrError("header is truncated")
        if buf[pos] == 0:
            pos += 1
            break
        name, pos = _cstr(buf, pos, "attribute name")
        typ, pos = _cstr(buf, pos, "attribute type")
        if pos + 4 > len(buf):
            raise ExrError("header is truncated")
        (size,) = struct.unpack_from("<i", buf, pos)
        pos += 4
        if size < 0 or pos + size > len(buf):
            raise ExrError("attribute %s is truncated" % name)
        attrs[name] = (typ, buf[pos:pos + size])
        pos += size
    for need in ("channels", "compression", "dataWindow"):
        if need not in attrs:
            raise ExrError("header has no %s" % need)
    chans, cbuf, p = [], attrs["channels"][1], 0
    while p < len(cbuf) and cbuf[p] != 0:
        name, p = _cstr(cbuf, p, "channel name")
        if p + 16 > len(cbuf):
            raise ExrError("channel list is truncated")
        ptype, _, xs, ys = struct.unpack_from("<iIii", cbuf, p)
        p += 16
        if ptype not in _DTYPES:
            raise ExrError("channel %s has pixel type %d" % (name, ptype))
        if xs != 1 or ys != 1:
            raise _Unsupported("subsampled channel %s" % name)
        chans.append((name, _DTYPES[ptype]))
    comp = attrs["compression"][1][0]
    x0, y0, x1, y1 = struct.unpack("<4i", attrs["dataWindow"][1][:16])
    return pos, chans, comp, (x0, y0, x1, y1)


def _unzip(data, size):
    raw = np.frombuffer(zlib.decompress(data), np.uint8)
    if raw.size != size:
        raise ExrError("a block decompresses to %d bytes, not %d" % (raw.size, size))
    # OpenEXR's predictor (byte deltas + 128) and its even/odd byte split
    d = raw.copy()
    d[1:] -= 128
    t = np.cumsum(d, dtype=np.uint8)
    out = np.empty_like(t)
    half = (size + 1) // 2
    out[0::2] = t[:half]
    out[1::2] = t[half:]
    return out


def _read_native(buf, want):
    pos, chans, comp, (x0, y0, x1, y1) = _header(buf)
    if comp not in _LINES:
        raise _Unsupported("compression %d" % comp)
    w, h = x1 - x0 + 1, y1 - y0 + 1
    if w <= 0 or h <= 0 or w * h > 1 << 31:
        raise ExrError("data window %dx%d" % (w, h))
    chans.sort(key=lambda c: c[0].encode())  # stored in byte order of their names
    rowbytes = sum(w * dt.itemsize for _, dt in chans)
    lines = _LINES[comp]
    nblocks = (h + lines - 1) // lines
    if pos + 8 * nblocks > len(buf):
        raise ExrError("offset table is truncated")
    offsets = struct.unpack_from("<%dQ" % nblocks, buf, pos)
    img = np.empty((h, rowbytes), np.uint8)
    seen = np.zeros(nblocks, bool)
    for off in offsets:
        if off + 8 > len(buf):
            raise ExrError("block offset %d is past the end (truncated file?)" % off)
        y, size = struct.unpack_from("<ii", buf, off)
        b = (y - y0) // lines
        if (y - y0) % lines or not 0 <= b < nblocks or size < 0 or off + 8 + size > len(buf):
            raise ExrError("block at offset %d is damaged or truncated" % off)
        n = min(lines, h - b * lines)
        data = buf[off + 8:off + 8 + size]
        if size == n * rowbytes:  # stored raw: compression did not make it smaller
            block = np.frombuffer(data, np.uint8)
        elif comp == _NO_COMPRESSION:
            raise ExrError("block at offset %d has %d bytes, not %d" % (off, size, n * rowbytes))
        else:
            try:
                block = _unzip(data, n * rowbytes)
            except zlib.error as e:
                raise ExrError("block at offset %d: %s" % (off, e)) from None
        img[b * lines:b * lines + n] = block.reshape(n, rowbytes)
        seen[b] = True
    if not seen.all():
        raise ExrError("blocks missing from the offset table")
    out, col = {}, 0
    for name, dt in chans:
        nb = w * dt.itemsize
        if want is None or name in want:
            out[name] = np.ascontiguousarray(img[:, col:col + nb]).view(dt).reshape(h, w)
        col += nb
    return out


def exr_channel_names(buf):
    """The channel names of an EXR held in bytes (header only)."""
    try:
        return {n for n, _ in _header(bytes(buf[:65536]))[1]}
    except (_Unsupported, struct.error, IndexError) as e:
        raise ExrError("EXR header: %s" % e) from None


_oiio_ready = False


def _oiio():
    global _oiio_ready
    import OpenImageIO as oiio  # Debian: python3-openimageio (no pip metadata, not a dependency)
    if not _oiio_ready:
        # No pools: OIIO's own ("threads" = 1: the calling thread only) and OpenEXR's
        # ("exr_threads" = -1: none at all, 0 would mean one per core).
        oiio.attribute("threads", 1)
        oiio.attribute("exr_threads", -1)
        _oiio_ready = True
    return oiio


def _read_oiio_path(path, want):
    oiio = _oiio()
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise ExrError(oiio.geterror() or "OpenImageIO cannot open it")
    try:
        spec = inp.spec()
        fmts = spec.channelformats or [spec.format] * spec.nchannels
        # every channel as float in one read (one decompression); uint channels again as uint,
        # since OIIO's conversion to float normalises integers to [0, 1]
        a = inp.read_image(0, 0, 0, spec.nchannels, "float")
        if a is None:
            raise ExrError(inp.geterror() or "read failed")
        a = np.asarray(a).reshape(spec.height, spec.width, spec.nchannels)
        out = {}
        for c, name in enumerate(spec.channelnames):
            if want is not None and name not in want:
                continue
            if str(fmts[c]) == "uint":
                u = inp.read_image(0, 0, c, c + 1, "uint")
                if u is None:
                    raise ExrError(inp.geterror() or "read failed")
                out[name] = np.asarray(u).reshape(spec.height, spec.width).astype(np.uint32)
            else:
                out[name] = np.ascontiguousarray(a[..., c])
        return out
    finally:
        inp.close()


def read_exr(src, channels=None, backend=None):
    """Channels of an EXR as a dict name -> (H, W) array (uint32, float16 or float32 as stored).

    src: a path or the file's bytes. channels: names to keep (None: all). backend: "auto" (the
    built-in reader, OpenImageIO for files it does not handle), "native" or "oiio"; None:
    DEFAULT_BACKEND ($SPHEAR_DATA_EXR, else "auto").
    Raises ExrError naming what is wrong; a path is named in the message.
    """
    want = None if channels is None else set(channels)
    backend = backend or DEFAULT_BACKEND
    if backend not in ("auto", "native", "oiio"):
        raise ValueError("EXR backend %r: use auto, native or oiio" % backend)
    name = src if isinstance(src, (str, os.PathLike)) else "<EXR bytes>"
    try:
        if backend == "oiio":
            return _oiio_any(src, want)
        if isinstance(src, (str, os.PathLike)):
            with open(src, "rb") as f:
                buf = f.read()
        else:
            buf = bytes(src)
        try:
            return _read_native(buf, want)
        except _Unsupported as e:
            if backend == "native":
                raise ExrError("unsupported by the built-in reader: %s" % e) from None
            return _oiio_any(src, want)
        except (struct.error, IndexError) as e:
            raise ExrError("damaged header or block (%s)" % e) from None
    except ExrError as e:
        raise ExrError("%s: %s" % (os.fspath(name) if not isinstance(name, str) else name, e)) from None


def _oiio_any(src, want):
    if isinstance(src, (str, os.PathLike)):
        return _read_oiio_path(os.fspath(src), want)
    # OIIO 2.4's Python binding has no IOProxy: go through a private temporary file.
    fd, tmp = tempfile.mkstemp(suffix=".exr")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(src)
        return _read_oiio_path(tmp, want)
    finally:
        os.unlink(tmp)
