/* img_sensor: exposure, noise, white balance, response curve and JPEG artefacts; see
 * img_sensor.h for the model of each.
 *
 * The noise is one hash per value (sp_hash3 of seed, pixel, channel) and a Box-Muller pair of
 * which one half is used: no state, so a tile or thread split cannot change it. The JPEG round
 * trip goes through the existing in-memory encoder and decoder (img_encode_u8, img_decode_float)
 * and the display's inverse (col_display_unapply). */
#include "img_sensor.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sp_cct.h"
#include "sp_rng.h"

static const char *const k_responses[] = {"linear", "contrast", "flat", "filmic", NULL};

const char *const *img_sensor_responses(void) { return k_responses; }

int img_sensor_response_find(const char *name)
{
    for (int i = 0; k_responses[i]; i++)
        if (!strcmp(k_responses[i], name)) return i;
    return -1;
}

void img_sensor_exposure(float *rgb, size_t npix, float ev)
{
    if (ev == 0.0f) return;
    float g = exp2f(ev);
    for (size_t i = 0; i < 3 * npix; i++) rgb[i] *= g;
}

/* Standard normal from a 64-bit hash (Box-Muller, first of the pair). */
static float normal_of(uint64_t h)
{
    float u1 = ((float)(uint32_t)(h >> 40) + 0.5f) * 0x1p-24f;  /* (0, 1) */
    float u2 = (float)(uint32_t)((h >> 8) & 0xffffffu) * 0x1p-24f;
    return sqrtf(-2.0f * logf(u1)) * cosf(2.0f * 3.14159265358979f * u2);
}

void img_sensor_noise(float *rgb, size_t npix, float shot, float read, uint64_t seed)
{
    if (!(shot > 0) && !(read > 0)) return;
    float r2 = read * read;
    for (size_t p = 0; p < npix; p++)
        for (unsigned c = 0; c < 3; c++) {
            float *x = &rgb[3 * p + c];
            float var = shot * (*x > 0 ? *x : 0.0f) + r2;
            *x += sqrtf(var) * normal_of(sp_hash3(seed, (uint64_t)p, c));
        }
}

void img_sensor_wb_gains(float kelvin, float tint, float gain[3])
{
    float w[3];
    sp_cct_rgb((double)kelvin, w);
    w[1] *= exp2f(tint);
    float y = 0.2126f * w[0] + 0.7152f * w[1] + 0.0722f * w[2];
    for (int c = 0; c < 3; c++) {
        float wc = w[c] / y;
        gain[c] = wc > 1e-4f ? 1.0f / wc : 1e4f;
    }
}

void img_sensor_white_balance(float *rgb, size_t npix, float kelvin, float tint)
{
    if (!(kelvin > 0)) return;
    float g[3];
    img_sensor_wb_gains(kelvin, tint, g);
    for (size_t p = 0; p < npix; p++)
        for (unsigned c = 0; c < 3; c++) rgb[3 * p + c] *= g[c];
}

float img_sensor_curve(int curve, float x)
{
    if (curve == IMG_SN_LINEAR || !(x > 0)) return x; /* negatives (noise) pass unchanged */
    switch (curve) {
    case IMG_SN_CONTRAST: return 0.18f * powf(x / 0.18f, 1.2f);
    case IMG_SN_FLAT: return 0.18f * powf(x / 0.18f, 0.8f);
    case IMG_SN_FILMIC: return x * (1.0f + x / 16.0f) / (1.0f + x);
    default: return x;
    }
}

void img_sensor_response(float *rgb, size_t npix, int curve)
{
    if (curve == IMG_SN_LINEAR) return;
    for (size_t i = 0; i < 3 * npix; i++) rgb[i] = img_sensor_curve(curve, rgb[i]);
}

int img_sensor_jpeg(const col_display *d, float *rgb, int w, int h, int quality, sp_err *err)
{
    if (quality < 1 || quality > 100) return sp_err_set(err, "sensor JPEG quality %d, expected 1..100", quality);
    size_t n = (size_t)w * (size_t)h;
    uint8_t *px = malloc(3 * n);
    if (!px) return sp_err_set(err, "sensor JPEG: out of memory");
    col_display_apply(d, rgb, NULL, w * h, px);
    void *bytes = NULL;
    size_t len = 0;
    float *dec = NULL;
    int dw = 0, dh = 0, dc = 0, rc = -1;
    if (img_encode_u8("jpg", w, h, 3, px, quality, &bytes, &len, err) ||
        img_decode_float("jpg", bytes, len, &dw, &dh, &dc, &dec, err))
        goto done;
    if (dw != w || dh != h || dc != 3) {
        sp_err_set(err, "sensor JPEG: decoded %dx%dx%d, expected %dx%dx3", dw, dh, dc, w, h);
        goto done;
    }
    rc = col_display_unapply(d, dec, w * h, rgb, err);
done:
    free(px);
    free(bytes);
    free(dec);
    return rc;
}
