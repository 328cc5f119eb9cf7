/* img_oiio: the C++17 shim behind image/img.h (OpenImageIO files, OpenColorIO display colour).
 *
 * The rest of the project is C; this is the only file that sees OIIO and OCIO types, and no
 * C++ exception crosses the extern "C" boundary (every entry point catches and turns it into
 * an sp_err, or into a safe output).
 *
 * Files: an image is first encoded in memory (an IOVecOutput proxy behind the format's
 * ImageOutput; every open, write and close is checked), then decoded back from memory
 * (IOMemReader) and compared with what was given: dimensions and channels always, every PNG
 * pixel exactly. Only then are the bytes handed to sp_file_write_atomic, whose write, flush
 * and close are checked. The reason is that OIIO's file writers do not all notice a failed
 * write (2.4's PNG writer reported success on a full disk and left a truncated file); memory
 * cannot fail half way, and the one file write is ours. A writer without ioproxy support (none
 * of png/jpeg/exr/hdr/tif in OIIO 2.4.7) goes through a private temporary file read back, the
 * decode check then catching what its writer missed. In-memory bytes are identical to what
 * the file writers produce. A fresh ImageSpec carries no Software attribute and PNG/JPEG get
 * no time stamp; EXR and TIFF would get the current time, so they are given an empty
 * DateTime: the bytes depend on the pixels alone.
 *
 * Colour: OCIO 2.1 has no built-in config (2.2 added them), so one is built here from
 * BuiltinTransforms, which are compiled into the library (no LUT files). The transforms are
 * composed from the ACES utility matrices: Rec.709 -> AP1 (inverse of
 * "UTILITY - ACES-AP1_to_LINEAR-REC709_BFD") -> CIE XYZ D65 ("UTILITY - ACES-AP1_to_CIE-XYZ-
 * D65_BFD"); the two Bradford adaptations (D65->D60->D65) cancel, so the result is the plain
 * Rec.709-to-XYZ matrix. The CPU processor is optimised losslessly (no fast pow approximations:
 * the quantised sRGB values must be exact) and cached in the col_display; OCIO's CPUProcessor::
 * apply is const and thread-safe. */
#include "img.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include <OpenImageIO/filesystem.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

extern "C" {
#include "sp_file.h"
#include "sp_rng.h"
}

namespace OCIO = OCIO_NAMESPACE;
using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

namespace {

std::string lower_ext(const char *path)
{
    const char *dot = std::strrchr(path, '.');
    const char *slash = std::strrchr(path, '/');
    if (!dot || (slash && dot < slash)) return "";
    std::string e(dot + 1);
    for (char &c : e) c = (char)std::tolower((unsigned char)c);
    return e;
}

std::string upper(const char *type)
{
    std::string u(type);
    for (char &c : u) c = (char)std::toupper((unsigned char)c);
    return u;
}

/* First error text of an OIIO object, or a fallback (some writers fail without a message). */
template <class T> std::string errtext(T &io)
{
    std::string m = io.geterror();
    return m.empty() ? std::string("unknown error") : m;
}

/* Reads a whole plain file (no gzip detection: image bytes are taken as they are). */
int slurp(const char *path, std::vector<unsigned char> &buf, sp_err *err)
{
    FILE *f = std::fopen(path, "rb");
    if (!f) return sp_err_set(err, "%s: cannot open: %s", path, std::strerror(errno));
    unsigned char chunk[65536];
    size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) buf.insert(buf.end(), chunk, chunk + n);
    int bad = std::ferror(f);
    bad |= std::fclose(f) != 0;
    if (bad) return sp_err_set(err, "%s: read error", path);
    return 0;
}

/* Runs one ImageOutput over the whole image, checking open, write and close. */
int write_all(ImageOutput &out, const std::string &name, const ImageSpec &spec, TypeDesc t,
              const void *data, const char *what, sp_err *err)
{
    if (!out.open(name, spec)) return sp_err_set(err, "%s encoder: cannot open: %s", what, errtext(out).c_str());
    if (!out.write_image(t, data)) {
        std::string m = errtext(out);
        out.close();
        return sp_err_set(err, "%s encoder: write failed: %s", what, m.c_str());
    }
    if (!out.close()) return sp_err_set(err, "%s encoder: close failed: %s", what, errtext(out).c_str());
    /* An error recorded without a failed call is still an error, with one known exception:
     * OIIO 2.4.7's TIFF writer always records this one for an image without Exif metadata
     * and writes a complete file regardless (the decode check below would catch it if not). */
    std::string late = out.geterror();
    if (!late.empty() && late != "failed TIFFWriteCustomDirectory() of the Exif data")
        return sp_err_set(err, "%s encoder: %s", what, late.c_str());
    return 0;
}

/* Encodes into buf through an IOVecOutput; for a writer without ioproxy support, through a
 * private temporary file (mkstemps) that is read back and removed. */
int encode(const char *type, const ImageSpec &spec, TypeDesc t, const void *data,
           std::vector<unsigned char> &buf, sp_err *err)
{
    std::string what = upper(type);
    auto out = ImageOutput::create(type);
    if (!out) return sp_err_set(err, "no %s encoder: %s", what.c_str(), OIIO::geterror().c_str());
    std::string name = std::string("memory.") + type; /* never opened: the proxy is */
    if (out->supports("ioproxy")) {
        OIIO::Filesystem::IOVecOutput vec(buf);
        OIIO::Filesystem::IOProxy *proxy = &vec;
        ImageSpec s = spec;
        s.attribute("oiio:ioproxy", TypeDesc::PTR, &proxy);
        int rc = write_all(*out, name, s, t, data, what.c_str(), err);
        out.reset(); /* its destructor may still touch the proxy: before vec goes */
        return rc;
    }
    const char *tdir = std::getenv("TMPDIR");
    std::string tmpl = std::string(tdir && *tdir ? tdir : "/tmp") + "/sphear-img-XXXXXX." + type;
    std::vector<char> tp(tmpl.begin(), tmpl.end());
    tp.push_back(0);
    int fd = mkstemps(tp.data(), (int)std::strlen(type) + 1);
    if (fd < 0) return sp_err_set(err, "%s encoder: cannot create a temporary file %s: %s", what.c_str(), tp.data(), std::strerror(errno));
    close(fd);
    int rc = write_all(*out, tp.data(), spec, t, data, what.c_str(), err);
    out.reset();
    if (rc == 0) rc = slurp(tp.data(), buf, err);
    if (std::remove(tp.data()) != 0 && rc == 0)
        rc = sp_err_set(err, "%s: cannot remove temporary file: %s", tp.data(), std::strerror(errno));
    return rc;
}

/* Decodes a file image in memory; fmt is the pixel type wanted (UINT8 or FLOAT). */
int decode(const char *type, const void *bytes, size_t len, TypeDesc fmt, int *w, int *h,
           int *channels, std::vector<unsigned char> &pixels, sp_err *err)
{
    std::string what = upper(type);
    OIIO::Filesystem::IOMemReader mem(bytes, len); /* declared first: outlives the reader */
    OIIO::Filesystem::IOProxy *proxy = &mem;
    auto in = ImageInput::create(type);
    if (!in) return sp_err_set(err, "no %s decoder: %s", what.c_str(), OIIO::geterror().c_str());
    if (!in->supports("ioproxy")) return sp_err_set(err, "the %s decoder cannot read from memory", what.c_str());
    ImageSpec config, spec;
    config.attribute("oiio:ioproxy", TypeDesc::PTR, &proxy);
    config.attribute("oiio:UnassociatedAlpha", 1); /* pixels as stored (see img_read_float) */
    std::string name = std::string("memory.") + type;
    if (!in->open(name, spec, config))
        return sp_err_set(err, "%s decoder: cannot open: %s", what.c_str(), errtext(*in).c_str());
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
        (double)spec.width * spec.height * spec.nchannels > 2.0e9)
        return sp_err_set(err, "%s decoder: unreasonable image size %dx%d x %d channels", what.c_str(),
                          spec.width, spec.height, spec.nchannels);
    pixels.resize((size_t)spec.width * (size_t)spec.height * (size_t)spec.nchannels * fmt.size());
    bool ok = in->read_image(0, 0, 0, spec.nchannels, fmt, pixels.data());
    std::string late = in->geterror(); /* some readers report truncation only here */
    in->close();
    if (!ok || !late.empty())
        return sp_err_set(err, "%s decoder: cannot read pixels (truncated or corrupt?): %s", what.c_str(),
                          late.empty() ? "unknown error" : late.c_str());
    *w = spec.width;
    *h = spec.height;
    *channels = spec.nchannels;
    return 0;
}

/* Hands a vector's bytes to C as one malloc'd block. */
int to_malloc(const std::vector<unsigned char> &buf, void **bytes, size_t *len, const char *what, sp_err *err)
{
    void *p = std::malloc(buf.empty() ? 1 : buf.size());
    if (!p) return sp_err_set(err, "%s encoder: out of memory", what);
    if (!buf.empty()) std::memcpy(p, buf.data(), buf.size());
    *bytes = p;
    *len = buf.size();
    return 0;
}

/* Writes an encoded image; errors name path (sp_file's already do). */
int commit(const char *path, const void *bytes, size_t len, sp_err *err)
{
    if (sp_file_write_atomic(path, bytes, len, err) == 0) return 0;
    if (err && !std::strstr(err->msg, path)) sp_err_prefix(err, "%s", path);
    return -1;
}

} // namespace

extern "C" int img_read_float(const char *path, int *w, int *h, int *channels, float **data,
                              sp_err *err)
{
    *data = nullptr;
    try {
        /* Pixels as stored: PNG alpha stays straight (OIIO would premultiply by default). */
        ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = ImageInput::open(path, &config);
        if (!in) {
            std::string m = OIIO::geterror();
            return sp_err_set(err, "%s: cannot open image: %s", path, m.empty() ? "unknown error" : m.c_str());
        }
        const ImageSpec &spec = in->spec();
        if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
            (double)spec.width * spec.height * spec.nchannels > 2.0e9)
            return sp_err_set(err, "%s: unreasonable image size %dx%d x %d channels", path,
                              spec.width, spec.height, spec.nchannels);
        size_t n = (size_t)spec.width * (size_t)spec.height * (size_t)spec.nchannels;
        float *buf = (float *)std::malloc(n * sizeof(float));
        if (!buf) return sp_err_set(err, "%s: out of memory", path);
        if (!in->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, buf)) {
            std::string m = in->geterror();
            std::free(buf);
            return sp_err_set(err, "%s: cannot read pixels (truncated or corrupt?): %s", path,
                              m.empty() ? "unknown error" : m.c_str());
        }
        /* Some readers report a truncated file only through geterror. */
        std::string late = in->geterror();
        in->close();
        if (!late.empty()) {
            std::free(buf);
            return sp_err_set(err, "%s: cannot read pixels (truncated or corrupt?): %s", path, late.c_str());
        }
        *w = spec.width;
        *h = spec.height;
        *channels = spec.nchannels;
        *data = buf;
        return 0;
    } catch (const std::exception &e) {
        return sp_err_set(err, "%s: cannot read image: %s", path, e.what());
    }
}

extern "C" int img_decode_float(const char *type, const void *bytes, size_t len, int *w, int *h,
                                int *channels, float **data, sp_err *err)
{
    *data = nullptr;
    try {
        std::vector<unsigned char> px;
        if (decode(type, bytes, len, TypeDesc::FLOAT, w, h, channels, px, err)) return -1;
        float *f = (float *)std::malloc(px.size());
        if (!f) return sp_err_set(err, "%s decoder: out of memory", upper(type).c_str());
        std::memcpy(f, px.data(), px.size());
        *data = f;
        return 0;
    } catch (const std::exception &e) {
        return sp_err_set(err, "%s decoder: %s", type, e.what());
    }
}

extern "C" int img_encode_u8(const char *type, int w, int h, int channels, const uint8_t *data,
                             int jpeg_quality, void **bytes, size_t *len, sp_err *err)
{
    *bytes = nullptr;
    *len = 0;
    bool jpeg = !std::strcmp(type, "jpg") || !std::strcmp(type, "jpeg");
    if (!jpeg && std::strcmp(type, "png"))
        return sp_err_set(err, "8-bit images are encoded as png, jpg or jpeg, not '%s'", type);
    if (w <= 0 || h <= 0) return sp_err_set(err, "image size %dx%d must be positive", w, h);
    if (channels < 1 || channels > 4) return sp_err_set(err, "%d channels, expected 1..4", channels);
    if (jpeg && (channels == 2 || channels == 4))
        return sp_err_set(err, "JPEG has no alpha channel (got %d channels)", channels);
    if (jpeg_quality < 0 || jpeg_quality > 100)
        return sp_err_set(err, "JPEG quality %d, expected 1..100 (0 = default)", jpeg_quality);
    try {
        ImageSpec spec(w, h, channels, TypeDesc::UINT8);
        /* Our RGBA is straight alpha already: stop OIIO un-premultiplying it for PNG. */
        spec.attribute("oiio:UnassociatedAlpha", 1);
        if (jpeg) {
            int q = jpeg_quality ? jpeg_quality : 95;
            spec.attribute("Compression", "jpeg:" + std::to_string(q));
            spec.attribute("CompressionQuality", q);
        }
        const char *fmt = jpeg ? "jpeg" : "png";
        std::vector<unsigned char> buf;
        if (encode(fmt, spec, TypeDesc::UINT8, data, buf, err)) return -1;
        /* Decoded back: a file image that does not read as what was given is never returned. */
        int dw, dh, dc;
        std::vector<unsigned char> px;
        if (decode(fmt, buf.data(), buf.size(), TypeDesc::UINT8, &dw, &dh, &dc, px, err))
            return sp_err_prefix(err, "check of the encoded bytes");
        if (dw != w || dh != h || dc != channels)
            return sp_err_set(err, "%s encoder: the encoded image decodes as %dx%d x %d, not %dx%d x %d",
                              upper(fmt).c_str(), dw, dh, dc, w, h, channels);
        if (!jpeg && std::memcmp(px.data(), data, px.size()))
            return sp_err_set(err, "PNG encoder: the encoded image does not decode to the same pixels");
        return to_malloc(buf, bytes, len, upper(fmt).c_str(), err);
    } catch (const std::exception &e) {
        return sp_err_set(err, "cannot encode %s: %s", type, e.what());
    }
}

extern "C" int img_encode_float(const char *type, int w, int h, int channels, const float *data,
                                int half_exr, void **bytes, size_t *len, sp_err *err)
{
    *bytes = nullptr;
    *len = 0;
    bool exr = !std::strcmp(type, "exr"), hdr = !std::strcmp(type, "hdr");
    bool tif = !std::strcmp(type, "tif") || !std::strcmp(type, "tiff");
    if (!exr && !hdr && !tif)
        return sp_err_set(err, "float images are encoded as exr, hdr or tif, not '%s'", type);
    if (w <= 0 || h <= 0) return sp_err_set(err, "image size %dx%d must be positive", w, h);
    if (channels < 1 || channels > 4) return sp_err_set(err, "%d channels, expected 1..4", channels);
    if (hdr && channels != 3)
        return sp_err_set(err, "Radiance HDR holds RGB only (got %d channels)", channels);
    try {
        TypeDesc t = (exr && half_exr) ? TypeDesc::HALF : TypeDesc::FLOAT;
        ImageSpec spec(w, h, channels, t);
        if (exr) spec.attribute("compression", "zip");
        /* OIIO 2.4 stamps EXR (capDate) and TIFF (DateTime) with the current time unless the
         * spec has one: an empty one keeps the bytes a function of the pixels. */
        if (exr || tif) spec.attribute("DateTime", "");
        const char *fmt = exr ? "exr" : hdr ? "hdr" : "tif";
        std::vector<unsigned char> buf;
        if (encode(fmt, spec, TypeDesc::FLOAT, data, buf, err)) return -1;
        int dw, dh, dc;
        std::vector<unsigned char> px;
        if (decode(fmt, buf.data(), buf.size(), TypeDesc::FLOAT, &dw, &dh, &dc, px, err))
            return sp_err_prefix(err, "check of the encoded bytes");
        if (dw != w || dh != h || dc != channels)
            return sp_err_set(err, "%s encoder: the encoded image decodes as %dx%d x %d, not %dx%d x %d",
                              upper(fmt).c_str(), dw, dh, dc, w, h, channels);
        return to_malloc(buf, bytes, len, upper(fmt).c_str(), err);
    } catch (const std::exception &e) {
        return sp_err_set(err, "cannot encode %s: %s", type, e.what());
    }
}

extern "C" int img_write_u8(const char *path, int w, int h, int channels, const uint8_t *data,
                            int jpeg_quality, sp_err *err)
{
    std::string ext = lower_ext(path);
    if (ext != "jpg" && ext != "jpeg" && ext != "png")
        return sp_err_set(err, "%s: 8-bit images are written as .png, .jpg or .jpeg, not '.%s'", path, ext.c_str());
    void *bytes;
    size_t len;
    if (img_encode_u8(ext.c_str(), w, h, channels, data, jpeg_quality, &bytes, &len, err))
        return sp_err_prefix(err, "%s", path);
    int rc = commit(path, bytes, len, err);
    std::free(bytes);
    return rc;
}

extern "C" int img_write_float(const char *path, int w, int h, int channels, const float *data,
                               int half_exr, sp_err *err)
{
    std::string ext = lower_ext(path);
    if (ext != "exr" && ext != "hdr" && ext != "tif" && ext != "tiff")
        return sp_err_set(err, "%s: float images are written as .exr, .hdr or .tif, not '.%s'", path, ext.c_str());
    void *bytes;
    size_t len;
    if (img_encode_float(ext.c_str(), w, h, channels, data, half_exr, &bytes, &len, err))
        return sp_err_prefix(err, "%s", path);
    int rc = commit(path, bytes, len, err);
    std::free(bytes);
    return rc;
}

/* ---- colour ---------------------------------------------------------------------------- */

struct col_display {
    std::string view;
    bool raw = false;
    OCIO::ConstCPUProcessorRcPtr cpu;
    OCIO::ConstCPUProcessorRcPtr inv; /* display -> linear (col_display_unapply); null if none */
};

namespace {

const char *const k_views[] = {"srgb", "aces", "raw", nullptr};

OCIO::TransformRcPtr builtin(const char *style, OCIO::TransformDirection dir = OCIO::TRANSFORM_DIR_FORWARD)
{
    OCIO::BuiltinTransformRcPtr b = OCIO::BuiltinTransform::Create();
    b->setStyle(style);
    b->setDirection(dir);
    return b;
}

/* Scene-linear Rec.709 -> CIE XYZ D65 (see the file comment). */
void append_rec709_to_xyz(OCIO::GroupTransformRcPtr &g)
{
    g->appendTransform(builtin("UTILITY - ACES-AP1_to_LINEAR-REC709_BFD", OCIO::TRANSFORM_DIR_INVERSE));
    g->appendTransform(builtin("UTILITY - ACES-AP1_to_CIE-XYZ-D65_BFD"));
}

/* The project's OCIO config, built once (function-local static: thread-safe initialisation). */
OCIO::ConstConfigRcPtr project_config()
{
    static OCIO::ConstConfigRcPtr cfg = [] {
        OCIO::ConfigRcPtr c = OCIO::Config::Create();
        c->setMajorVersion(2);
        c->setMinorVersion(1);
        c->setName("sphear-gen");

        OCIO::ColorSpaceRcPtr lin = OCIO::ColorSpace::Create();
        lin->setName("lin_rec709");
        lin->setFamily("scene");
        lin->setDescription("scene-linear Rec.709 primaries, D65 white (the renderer's space)");
        c->addColorSpace(lin);

        OCIO::ColorSpaceRcPtr raw = OCIO::ColorSpace::Create();
        raw->setName("raw");
        raw->setIsData(true);
        c->addColorSpace(raw);

        OCIO::GroupTransformRcPtr srgb = OCIO::GroupTransform::Create();
        append_rec709_to_xyz(srgb);
        srgb->appendTransform(builtin("DISPLAY - CIE-XYZ-D65_to_sRGB"));
        OCIO::ColorSpaceRcPtr cs_srgb = OCIO::ColorSpace::Create();
        cs_srgb->setName("srgb_display");
        cs_srgb->setFamily("display");
        cs_srgb->setTransform(srgb, OCIO::COLORSPACE_DIR_FROM_REFERENCE);
        c->addColorSpace(cs_srgb);

        OCIO::GroupTransformRcPtr aces = OCIO::GroupTransform::Create();
        append_rec709_to_xyz(aces);
        aces->appendTransform(builtin("UTILITY - ACES-AP0_to_CIE-XYZ-D65_BFD", OCIO::TRANSFORM_DIR_INVERSE));
        aces->appendTransform(builtin("ACES-OUTPUT - ACES2065-1_to_CIE-XYZ-D65 - SDR-VIDEO_1.0"));
        aces->appendTransform(builtin("DISPLAY - CIE-XYZ-D65_to_sRGB"));
        OCIO::ColorSpaceRcPtr cs_aces = OCIO::ColorSpace::Create();
        cs_aces->setName("aces_sdr_video_srgb");
        cs_aces->setFamily("display");
        cs_aces->setTransform(aces, OCIO::COLORSPACE_DIR_FROM_REFERENCE);
        c->addColorSpace(cs_aces);

        c->setRole(OCIO::ROLE_SCENE_LINEAR, "lin_rec709");
        c->setRole(OCIO::ROLE_DEFAULT, "lin_rec709");
        c->setRole(OCIO::ROLE_REFERENCE, "lin_rec709");
        c->setRole(OCIO::ROLE_DATA, "raw");
        c->addDisplayView("sRGB", "srgb", "srgb_display", "");
        c->addDisplayView("sRGB", "aces", "aces_sdr_video_srgb", "");
        c->addDisplayView("sRGB", "raw", "raw", "");
        c->setActiveDisplays("sRGB");
        c->validate();
        return OCIO::ConstConfigRcPtr(c);
    }();
    return cfg;
}

inline float sanitize(float v)
{
    if (!(v > 0.0f)) return 0.0f;      /* NaN and negatives */
    return v < 65504.0f ? v : 65504.0f; /* inf */
}

inline uint8_t quant(float v) /* v in display [0,1] after clamping */
{
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return 255;
    return (uint8_t)(int)(v * 255.0f + 0.5f);
}

inline uint8_t quant_dither(float v, uint64_t h)
{
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return 255;
    float u1 = (float)(uint32_t)(h >> 40) * 0x1p-24f, u2 = (float)(uint32_t)((h >> 8) & 0xffffffu) * 0x1p-24f;
    float q = std::floor(v * 255.0f + 0.5f + (u1 + u2 - 1.0f));
    return (uint8_t)std::min(255.0f, std::max(0.0f, q));
}

void apply_impl(const col_display *d, const float *rgb, const float *alpha, int npix,
                uint64_t seed, uint64_t first, uint8_t *out)
{
    const int CH = 1024;
    float buf[CH * 3];
    int oc = alpha ? 4 : 3;
    for (int p0 = 0; p0 < npix; p0 += CH) {
        int n = std::min(CH, npix - p0);
        for (int i = 0; i < n; i++) {
            float a = alpha ? alpha[p0 + i] : 1.0f;
            float inv = (alpha && a > 0.0f && a < 1.0f) ? 1.0f / a : 1.0f;
            for (int c = 0; c < 3; c++) buf[3 * i + c] = sanitize(rgb[3 * (size_t)(p0 + i) + c] * inv);
        }
        if (!d->raw) {
            try {
                OCIO::PackedImageDesc desc(buf, n, 1, 3);
                d->cpu->apply(desc);
            } catch (const std::exception &) {
                std::memset(buf, 0, sizeof buf); /* cannot happen for the builtin transforms */
            }
        }
        for (int i = 0; i < n; i++) {
            uint8_t *o = out + (size_t)(p0 + i) * oc;
            uint64_t idx = first + (uint64_t)(p0 + i);
            for (int c = 0; c < 3; c++)
                o[c] = seed ? quant_dither(buf[3 * i + c], sp_hash3(seed, idx, (uint64_t)c)) : quant(buf[3 * i + c]);
            if (alpha) o[3] = quant(alpha[p0 + i]); /* alpha is never dithered */
        }
    }
}

} // namespace

extern "C" const char *const *col_display_views(void) { return k_views; }

extern "C" col_display *col_display_new(const char *view, sp_err *err)
{
    if (!view) view = "srgb";
    bool known = false;
    for (int i = 0; k_views[i]; i++) known |= !std::strcmp(view, k_views[i]);
    if (!known) {
        sp_err_set(err, "unknown display view '%s' (known: srgb, aces, raw)", view);
        return nullptr;
    }
    try {
        auto *d = new col_display;
        d->view = view;
        d->raw = !std::strcmp(view, "raw");
        if (!d->raw) {
            OCIO::ConstConfigRcPtr cfg = project_config();
            OCIO::ConstProcessorRcPtr proc =
                cfg->getProcessor("lin_rec709", "sRGB", view, OCIO::TRANSFORM_DIR_FORWARD);
            d->cpu = proc->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32,
                                                    OCIO::OPTIMIZATION_LOSSLESS);
            try {
                OCIO::ConstProcessorRcPtr ip =
                    cfg->getProcessor("lin_rec709", "sRGB", view, OCIO::TRANSFORM_DIR_INVERSE);
                d->inv = ip->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32,
                                                      OCIO::OPTIMIZATION_LOSSLESS);
            } catch (const std::exception &) {
                d->inv = nullptr; /* col_display_unapply reports it */
            }
        }
        return d;
    } catch (const std::exception &e) {
        sp_err_set(err, "display view '%s': OpenColorIO: %s", view, e.what());
        return nullptr;
    }
}

extern "C" void col_display_free(col_display *d) { delete d; }

extern "C" void col_display_apply(const col_display *d, const float *rgb_linear,
                                  const float *alpha_or_null, int npix, uint8_t *out)
{
    apply_impl(d, rgb_linear, alpha_or_null, npix, 0, 0, out);
}

extern "C" void col_display_apply_dither(const col_display *d, const float *rgb_linear,
                                         const float *alpha_or_null, int npix, uint64_t dither_seed,
                                         uint64_t first_index, uint8_t *out)
{
    apply_impl(d, rgb_linear, alpha_or_null, npix, dither_seed, first_index, out);
}

extern "C" void col_display_apply1(const col_display *d, const float rgb_linear[3], float out[3])
{
    float b[3] = {sanitize(rgb_linear[0]), sanitize(rgb_linear[1]), sanitize(rgb_linear[2])};
    if (!d->raw) {
        try {
            d->cpu->applyRGB(b);
        } catch (const std::exception &) {
            b[0] = b[1] = b[2] = 0.0f;
        }
    }
    for (int c = 0; c < 3; c++) out[c] = std::min(1.0f, std::max(0.0f, b[c]));
}

extern "C" int col_display_unapply(const col_display *d, const float *display, int npix, float *rgb_linear,
                                   sp_err *err)
{
    if (d->raw) {
        std::memmove(rgb_linear, display, sizeof(float) * 3 * (size_t)npix);
        return 0;
    }
    if (!d->inv) return sp_err_set(err, "display view '%s' has no inverse in OpenColorIO", d->view.c_str());
    if (rgb_linear != display) std::memmove(rgb_linear, display, sizeof(float) * 3 * (size_t)npix);
    try {
        const int CH = 4096;
        for (int p0 = 0; p0 < npix; p0 += CH) {
            int n = std::min(CH, npix - p0);
            OCIO::PackedImageDesc desc(rgb_linear + 3 * (size_t)p0, n, 1, 3);
            d->inv->apply(desc);
        }
    } catch (const std::exception &e) {
        return sp_err_set(err, "display view '%s': inverse: OpenColorIO: %s", d->view.c_str(), e.what());
    }
    return 0;
}
