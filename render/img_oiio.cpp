/* img_oiio: the C++17 shim behind render/img.h (OpenImageIO files, OpenColorIO display colour).
 *
 * The rest of the project is C; this is the only file that sees OIIO and OCIO types, and no
 * C++ exception crosses the extern "C" boundary (every entry point catches and turns it into
 * an sp_err, or into a safe output).
 *
 * Files: images are written through ImageOutput::create(<real path>) so the format follows the
 * real extension, then opened on the temporary sibling name from base/sp_file.h and renamed
 * when complete. A fresh ImageSpec carries no DateTime or Software attribute, so PNG bytes
 * depend on the pixels alone.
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

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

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

/* Opens path for writing in the format of its extension, on a temporary sibling name. */
int open_output(const char *path, const ImageSpec &spec, std::unique_ptr<ImageOutput> &out,
                char *tmp, size_t tmpsize, sp_err *err)
{
    out = ImageOutput::create(path);
    if (!out) {
        std::string m = OIIO::geterror();
        return sp_err_set(err, "%s: no image writer for this file type: %s", path, m.c_str());
    }
    if (sp_file_tmp_name(path, tmp, tmpsize, err)) return -1;
    if (!out->open(tmp, spec)) {
        std::string m = out->geterror();
        sp_file_abort(tmp);
        return sp_err_set(err, "%s: cannot create: %s", path, m.c_str());
    }
    return 0;
}

int finish_output(const char *path, std::unique_ptr<ImageOutput> &out, bool ok, const char *tmp,
                  sp_err *err)
{
    if (!ok) {
        std::string m = out->geterror();
        out->close();
        sp_file_abort(tmp);
        return sp_err_set(err, "%s: write failed: %s", path, m.c_str());
    }
    if (!out->close()) {
        std::string m = out->geterror();
        sp_file_abort(tmp);
        return sp_err_set(err, "%s: write failed: %s", path, m.c_str());
    }
    out.reset();
    return sp_file_commit(tmp, path, err);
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

extern "C" int img_write_u8(const char *path, int w, int h, int channels, const uint8_t *data,
                            int jpeg_quality, sp_err *err)
{
    std::string ext = lower_ext(path);
    bool jpeg = (ext == "jpg" || ext == "jpeg");
    if (!jpeg && ext != "png")
        return sp_err_set(err, "%s: 8-bit images are written as .png, .jpg or .jpeg, not '.%s'", path, ext.c_str());
    if (w <= 0 || h <= 0) return sp_err_set(err, "%s: image size %dx%d must be positive", path, w, h);
    if (channels < 1 || channels > 4) return sp_err_set(err, "%s: %d channels, expected 1..4", path, channels);
    if (jpeg && (channels == 2 || channels == 4))
        return sp_err_set(err, "%s: JPEG has no alpha channel (got %d channels)", path, channels);
    if (jpeg_quality < 0 || jpeg_quality > 100)
        return sp_err_set(err, "%s: JPEG quality %d, expected 1..100 (0 = default)", path, jpeg_quality);
    try {
        ImageSpec spec(w, h, channels, TypeDesc::UINT8);
        /* Our RGBA is straight alpha already: stop OIIO un-premultiplying it for PNG. */
        spec.attribute("oiio:UnassociatedAlpha", 1);
        if (jpeg) {
            int q = jpeg_quality ? jpeg_quality : 95;
            spec.attribute("Compression", "jpeg:" + std::to_string(q));
            spec.attribute("CompressionQuality", q);
        }
        std::unique_ptr<ImageOutput> out;
        char tmp[4096];
        if (open_output(path, spec, out, tmp, sizeof tmp, err)) return -1;
        bool ok = out->write_image(TypeDesc::UINT8, data);
        return finish_output(path, out, ok, tmp, err);
    } catch (const std::exception &e) {
        return sp_err_set(err, "%s: cannot write image: %s", path, e.what());
    }
}

extern "C" int img_write_float(const char *path, int w, int h, int channels, const float *data,
                               int half_exr, sp_err *err)
{
    std::string ext = lower_ext(path);
    if (ext != "exr" && ext != "hdr" && ext != "tif" && ext != "tiff")
        return sp_err_set(err, "%s: float images are written as .exr, .hdr or .tif, not '.%s'", path, ext.c_str());
    if (w <= 0 || h <= 0) return sp_err_set(err, "%s: image size %dx%d must be positive", path, w, h);
    if (channels < 1 || channels > 4) return sp_err_set(err, "%s: %d channels, expected 1..4", path, channels);
    if (ext == "hdr" && channels != 3)
        return sp_err_set(err, "%s: Radiance HDR holds RGB only (got %d channels)", path, channels);
    try {
        TypeDesc t = (ext == "exr" && half_exr) ? TypeDesc::HALF : TypeDesc::FLOAT;
        ImageSpec spec(w, h, channels, t);
        if (ext == "exr") spec.attribute("compression", "zip");
        std::unique_ptr<ImageOutput> out;
        char tmp[4096];
        if (open_output(path, spec, out, tmp, sizeof tmp, err)) return -1;
        bool ok = out->write_image(TypeDesc::FLOAT, data);
        return finish_output(path, out, ok, tmp, err);
    } catch (const std::exception &e) {
        return sp_err_set(err, "%s: cannot write image: %s", path, e.what());
    }
}

/* ---- colour ---------------------------------------------------------------------------- */

struct col_display {
    std::string view;
    bool raw = false;
    OCIO::ConstCPUProcessorRcPtr cpu;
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
