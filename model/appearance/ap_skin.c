/* ap_skin: skin colour from chromophores, and the appearance parameters.
 *
 * The albedo model is a two-layer one, evaluated every 10 nm from 380 to 780 nm (the
 * resolution of the tabulated spectra):
 *   epidermis (thickness 50 um): melanin, a eumelanin/pheomelanin blend, plus baseline tissue
 *     absorption and a small lumped carotene/bilirubin band; scattering as the dermis, doubled.
 *     Treated as a Kubelka-Munk layer (K = 2 mu_a, S = mu_s') giving R1, T1.
 *   dermis (semi-infinite): blood (oxy/deoxy haemoglobin, 150 g/L) plus baseline absorption;
 *     diffuse reflectance R2 from the dipole diffusion approximation (Jensen et al. 2001) with
 *     the internal-reflection parameter A for n = 1.4.
 *   R = R1 + T1^2 R2 / (1 - R1 R2)   (Kubelka-Munk layer composition).
 * Absorption spectra:
 *   melanin (eumelanin): Jacques 1998 ("Skin optics", OMLC News), mu_a = 1.70e12 lambda^-3.48
 *     cm^-1 inside melanosomes; pheomelanin: the same scaled by the ratio of Donner & Jensen's
 *     2006 fits (2.9e15 lambda^-4.75 / 6.6e11 lambda^-3.33), i.e. relatively weaker in the red;
 *   baseline skin: Jacques 1998, 0.244 + 85.3 exp(-(lambda - 154)/66.2) cm^-1;
 *   haemoglobin: molar extinction of HbO2 and Hb from S. Prahl's compilation (OMLC), at 10 nm;
 *   reduced scattering: Jacques 2013 (Phys. Med. Biol. 58 R37) skin average,
 *     mu_s' = 46 (lambda / 500 nm)^-1.421 cm^-1.
 * Colour: CIE 1931 2-degree observer in the multi-lobe Gaussian fit of Wyman, Sloan & Shirley
 * 2013 (JCGT 2(2)), illuminant D65 (CIE 10 nm table), XYZ -> linear Rec.709 (IEC 61966-2-1).
 * The two free constants (epidermis thickness and the carotene band) were set so the ITA of
 * the melanin range Jacques gives (1.3-43 % volume fraction) spans Chardon et al.'s six
 * classes, as measured skin does (Del Bino & Bernerd 2013). */
#include "ap.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define AP_PI 3.14159265358979323846

/* ---- spectral data --------------------------------------------------------------------- */

/* CIE D65 relative SPD, 380..780 nm every 10 nm. */
static const double k_d65[41] = {
    49.98, 54.65, 82.75, 91.49, 93.43, 86.68, 104.86, 117.01, 117.81, 114.86, 115.92,
    108.81, 109.35, 107.80, 104.79, 107.69, 104.41, 104.05, 100.00, 96.33, 95.79, 88.69,
    90.01, 89.60, 87.70, 83.29, 83.70, 80.03, 80.21, 82.28, 78.28, 69.72, 71.61, 74.35,
    61.60, 69.89, 75.09, 63.59, 46.42, 66.81, 63.38};

/* Molar extinction coefficients (cm^-1 / M) of HbO2 and Hb, 380..780 nm every 10 nm
 * (Prahl's compilation, rounded). */
static const double k_hb[41][2] = {
    {122000, 108000}, {166000, 134000}, {266232, 223296}, {466840, 303956}, {480360, 407560},
    {214120, 528600}, {62816, 413280},  {62816, 103292},  {44480, 23388},   {33209, 16156},
    {26629, 14550},   {23684, 16684},   {20932, 20035},   {20035, 25773},   {24202, 31589},
    {39956, 39036},   {53236, 46592},   {43016, 53412},   {32613, 53788},   {44496, 45072},
    {50104, 37020},   {14400, 28324},   {3200, 14677},    {1506, 9443},     {942, 6509},
    {610, 5148},      {442, 4345},      {368, 3750},      {319, 3226},      {294, 2795},
    {277, 2407},      {276, 2051},      {290, 1794},      {314, 1540},      {348, 1325},
    {390, 1102},      {446, 1115},      {518, 1405},      {586, 1548},      {650, 1311},
    {710, 1075}};

#define AP_EPI_THICK_CM 0.005
#define AP_CAROTENE 12.0 /* cm^-1 at the 452 nm band peak, lumped carotene + bilirubin */

static double ap_lerp10(double nm, int col, int hb)
{
    double t = (nm - 380.0) / 10.0;
    if (t < 0) t = 0;
    if (t > 40) t = 40;
    int i = (int)t;
    if (i > 39) i = 39;
    double f = t - i;
    if (hb) return k_hb[i][col] * (1 - f) + k_hb[i + 1][col] * f;
    return k_d65[i] * (1 - f) + k_d65[i + 1] * f;
}

static double ap_lobe(double l, double mu, double s1, double s2)
{
    double s = l < mu ? s1 : s2, t = (l - mu) / s;
    return exp(-0.5 * t * t);
}

static void ap_cmf(double l, double *x, double *y, double *z)
{
    *x = 1.056 * ap_lobe(l, 599.8, 37.9, 31.0) + 0.362 * ap_lobe(l, 442.0, 16.0, 26.7) -
         0.065 * ap_lobe(l, 501.1, 20.4, 26.2);
    *y = 0.821 * ap_lobe(l, 568.8, 46.9, 40.5) + 0.286 * ap_lobe(l, 530.9, 16.3, 31.1);
    *z = 1.217 * ap_lobe(l, 437.0, 11.8, 36.0) + 0.681 * ap_lobe(l, 459.0, 26.0, 13.8);
}

double ap_skin_reflectance(double l, double mel, double eu, double blood, double ox)
{
    double base = 0.244 + 85.3 * exp(-(l - 154.0) / 66.2);
    double mu_eu = 1.70e12 * pow(l, -3.48);
    double ratio = (2.9e15 * pow(l, -4.75)) / (6.6e11 * pow(l, -3.33));
    double mu_mel = eu * mu_eu + (1.0 - eu) * mu_eu * ratio;
    double car = AP_CAROTENE * (exp(-0.5 * pow((l - 452.0) / 22.0, 2)) + 0.9 * exp(-0.5 * pow((l - 482.0) / 18.0, 2)));
    double mua_e = mel * mu_mel + (1.0 - mel) * base + car;
    double mus = 46.0 * pow(l / 500.0, -1.421);
    double eps = ox * ap_lerp10(l, 0, 1) + (1.0 - ox) * ap_lerp10(l, 1, 1);
    double mu_blood = 2.303 * eps * 150.0 / 64500.0;
    double mua_d = blood * mu_blood + (1.0 - blood) * base;
    /* dermis: total diffuse reflectance of the dipole model */
    double ap = mus / (mus + mua_d), eta = 1.4;
    double fdr = -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
    double A = (1 + fdr) / (1 - fdr), s = sqrt(3.0 * (1.0 - ap));
    double r2 = 0.5 * ap * (1.0 + exp(-4.0 / 3.0 * A * s)) * exp(-s);
    /* epidermis: Kubelka-Munk layer */
    double K = 2.0 * mua_e, S = 2.0 * mus, d = AP_EPI_THICK_CM;
    double a = (S + K) / S, b = sqrt(a * a - 1.0);
    double sh = sinh(b * S * d), ch = cosh(b * S * d);
    double r1 = sh / (a * sh + b * ch), t1 = b / (a * sh + b * ch);
    return r1 + t1 * t1 * r2 / (1.0 - r1 * r2);
}

static void ap_xyz_to_rgb(const double xyz[3], float rgb[3])
{
    rgb[0] = (float)(3.2404542 * xyz[0] - 1.5371385 * xyz[1] - 0.4985314 * xyz[2]);
    rgb[1] = (float)(-0.9692660 * xyz[0] + 1.8760108 * xyz[1] + 0.0415560 * xyz[2]);
    rgb[2] = (float)(0.0556434 * xyz[0] - 0.2040259 * xyz[1] + 1.0572252 * xyz[2]);
}

void ap_skin_albedo(float mel, float eu, float blood, float ox, float rgb[3])
{
    double xyz[3] = {0, 0, 0}, n = 0;
    for (int i = 0; i <= 40; i++) {
        double l = 380.0 + 10.0 * i, x, y, z, e = ap_lerp10(l, 0, 0);
        ap_cmf(l, &x, &y, &z);
        double r = ap_skin_reflectance(l, mel, eu, blood, ox);
        xyz[0] += x * e * r;
        xyz[1] += y * e * r;
        xyz[2] += z * e * r;
        n += y * e;
    }
    for (int k = 0; k < 3; k++) xyz[k] /= n;
    ap_xyz_to_rgb(xyz, rgb);
    for (int k = 0; k < 3; k++) if (rgb[k] < 0) rgb[k] = 0;
}

static double ap_labf(double t) { return t > 216.0 / 24389.0 ? cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; }

void ap_rgb_to_lab(const float rgb[3], float lab[3])
{
    double X = 0.4124564 * rgb[0] + 0.3575761 * rgb[1] + 0.1804375 * rgb[2];
    double Y = 0.2126729 * rgb[0] + 0.7151522 * rgb[1] + 0.0721750 * rgb[2];
    double Z = 0.0193339 * rgb[0] + 0.1191920 * rgb[1] + 0.9503041 * rgb[2];
    double fx = ap_labf(X / 0.95047), fy = ap_labf(Y), fz = ap_labf(Z / 1.08883);
    lab[0] = (float)(116.0 * fy - 16.0);
    lab[1] = (float)(500.0 * (fx - fy));
    lab[2] = (float)(200.0 * (fy - fz));
}

float ap_ita_deg(const float rgb[3])
{
    float lab[3];
    ap_rgb_to_lab(rgb, lab);
    return (float)(atan2(lab[0] - 50.0, lab[2]) * 180.0 / AP_PI);
}

/* ---- Fitzpatrick bands ----------------------------------------------------------------- */

/* Melanin bands follow Jacques' ranges (light 1.3-6.3 %, moderate 11-16 %, dark 18-43 %),
 * cut where the model's ITA crosses Chardon's class limits with a margin for blood in
 * [0.01, 0.05] and the eumelanin band; tests/appearance checks every corner. */
static const ap_skin_type k_types[6] = {
    {1, 0.010f, 0.029f, 0.30f, 0.60f, 55.0f, 90.0f, "very light"},
    {2, 0.037f, 0.063f, 0.40f, 0.70f, 41.0f, 55.0f, "light"},
    {3, 0.072f, 0.092f, 0.50f, 0.80f, 28.0f, 41.0f, "intermediate"},
    {4, 0.114f, 0.137f, 0.60f, 0.90f, 10.0f, 28.0f, "tan"},
    {5, 0.176f, 0.266f, 0.70f, 1.00f, -30.0f, 10.0f, "brown"},
    {6, 0.340f, 0.500f, 0.80f, 1.00f, -90.0f, -30.0f, "dark"}};

const ap_skin_type *ap_skin_type_range(int type)
{
    return (type >= 1 && type <= 6) ? &k_types[type - 1] : NULL;
}

/* ---- iris names ------------------------------------------------------------------------ */

static const char *const k_iris_names[AP_IRIS_COUNT] = {"brown", "dark_brown", "hazel", "amber",
                                                        "green", "blue", "grey"};

const char *ap_iris_name(int c) { return (c >= 0 && c < AP_IRIS_COUNT) ? k_iris_names[c] : NULL; }

int ap_iris_index(const char *name)
{
    for (int i = 0; i < AP_IRIS_COUNT; i++)
        if (name && !strcmp(name, k_iris_names[i])) return i;
    return -1;
}

/* ---- parameter table ------------------------------------------------------------------- */

#define AP_F(field, lo, hi, doc) {#field, offsetof(ap_params, field), lo, hi, 0, doc}
#define AP_I(field, lo, hi, doc) {#field, offsetof(ap_params, field), lo, hi, 1, doc}

typedef ap_param_info ap_field;

static const ap_field k_fields[] = {
    AP_F(melanin, 0.005f, 0.50f, "epidermal melanin volume fraction"),
    AP_F(eumelanin, 0.0f, 1.0f, "eumelanin share of melanin (rest pheomelanin)"),
    AP_F(blood, 0.002f, 0.10f, "dermal blood volume fraction"),
    AP_F(oxygenation, 0.5f, 1.0f, "blood oxygen saturation"),
    AP_F(age, 10.0f, 90.0f, "age in years"),
    AP_F(redness, 0.0f, 1.0f, "flush of cheeks, nose, ears"),
    AP_F(lip_redness, 0.0f, 1.0f, "lip colour strength"),
    AP_F(eye_darkening, 0.0f, 1.0f, "darker eye surrounds"),
    AP_F(freckles, 0.0f, 1.0f, "freckle density"),
    AP_F(moles, 0.0f, 1.0f, "mole count / 12"),
    AP_F(blotches, 0.0f, 1.0f, "uneven pigmentation and redness"),
    AP_F(stubble, 0.0f, 1.0f, "shaved beard shadow"),
    AP_F(pores, 0.0f, 1.0f, "pore depth"),
    AP_F(wrinkles, 0.0f, 1.0f, "extra wrinkle depth"),
    AP_F(oiliness, 0.0f, 1.0f, "shiny T-zone"),
    AP_F(roughness, 0.25f, 0.8f, "base skin roughness"),
    AP_I(iris, 0, AP_IRIS_COUNT - 1, "iris colour index (ap_iris_name)"),
    AP_F(sclera_redness, 0.0f, 1.0f, "visible scleral vessels"),
    AP_F(teeth_shade, 0.0f, 1.0f, "teeth base shade, bright to dark"),
    AP_F(teeth_yellowing, 0.0f, 1.0f, "teeth yellowing"),
    AP_F(teeth_staining, 0.0f, 1.0f, "brown stains near gums / between teeth"),
    AP_F(teeth_erosion, 0.0f, 1.0f, "worn translucent incisal edges"),
    AP_F(teeth_cavities, 0.0f, 1.0f, "per-tooth probability of a cavity"),
    AP_F(teeth_missing, 0.0f, 1.0f, "mean per-tooth probability of a missing tooth"),
    AP_I(resolution, 64, 4096, "face skin map size in texels"),
    {NULL, 0, 0, 0, 0, NULL}};

const ap_param_info *ap_param_table(void) { return k_fields; }

static const ap_field *ap_find(const char *name)
{
    for (const ap_field *f = k_fields; f->name; f++)
        if (name && !strcmp(f->name, name)) return f;
    return NULL;
}

static double ap_field_get(const ap_params *p, const ap_field *f)
{
    const char *b = (const char *)p + f->offset;
    if (f->is_int) { int v; memcpy(&v, b, sizeof v); return v; }
    float v;
    memcpy(&v, b, sizeof v);
    return v;
}

int ap_param_set(ap_params *p, const char *name, double value, sp_err *err)
{
    const ap_field *f = ap_find(name);
    if (!f) return sp_err_set(err, "appearance: unknown parameter '%s'", name ? name : "(null)");
    if (!(value >= f->min && value <= f->max))
        return sp_err_set(err, "appearance: %s = %g is outside [%g, %g] (%s)", name, value, f->min, f->max, f->doc);
    char *b = (char *)p + f->offset;
    if (f->is_int) {
        if (value != floor(value)) return sp_err_set(err, "appearance: %s = %g must be an integer", name, value);
        int v = (int)value;
        memcpy(b, &v, sizeof v);
    } else {
        float v = (float)value;
        memcpy(b, &v, sizeof v);
    }
    return 0;
}

int ap_param_get(const ap_params *p, const char *name, double *value)
{
    const ap_field *f = ap_find(name);
    if (!f) return -1;
    *value = ap_field_get(p, f);
    return 0;
}

int ap_params_check(const ap_params *p, sp_err *err)
{
    for (const ap_field *f = k_fields; f->name; f++) {
        double v = ap_field_get(p, f);
        if (!(v >= f->min && v <= f->max))
            return sp_err_set(err, "appearance: %s = %g is outside [%g, %g] (%s)", f->name, v, f->min, f->max, f->doc);
    }
    return 0;
}

void ap_params_default(ap_params *p)
{
    memset(p, 0, sizeof *p);
    p->melanin = 0.10f;
    p->eumelanin = 0.65f;
    p->blood = 0.02f;
    p->oxygenation = 0.75f;
    p->age = 35.0f;
    p->redness = 0.4f;
    p->lip_redness = 0.5f;
    p->eye_darkening = 0.3f;
    p->freckles = 0.0f;
    p->moles = 0.2f;
    p->blotches = 0.3f;
    p->stubble = 0.0f;
    p->pores = 0.5f;
    p->wrinkles = 0.0f;
    p->oiliness = 0.4f;
    p->roughness = 0.5f;
    p->iris = AP_IRIS_BROWN;
    p->sclera_redness = 0.2f;
    p->teeth_shade = 0.3f;
    p->teeth_yellowing = 0.2f;
    p->teeth_staining = 0.0f;
    p->teeth_erosion = 0.0f;
    p->teeth_cavities = 0.0f;
    p->teeth_missing = 0.0f;
    p->resolution = 512;
}

/* ---- sampling and the code ------------------------------------------------------------- */

static float ap_u(sp_rng *r, float lo, float hi) { return lo + (hi - lo) * sp_rng_f01(r); }

/* Iris colour priors per skin type (rough population mixes: light skin carries most blue,
 * grey and green eyes; dark skin almost only brown). Order as enum ap_iris_color. */
static const float k_iris_prior[6][AP_IRIS_COUNT] = {
    {0.12f, 0.03f, 0.12f, 0.04f, 0.17f, 0.40f, 0.12f},
    {0.22f, 0.05f, 0.16f, 0.05f, 0.14f, 0.30f, 0.08f},
    {0.40f, 0.12f, 0.16f, 0.06f, 0.08f, 0.14f, 0.04f},
    {0.55f, 0.25f, 0.10f, 0.04f, 0.02f, 0.03f, 0.01f},
    {0.45f, 0.48f, 0.03f, 0.03f, 0.005f, 0.005f, 0.0f},
    {0.30f, 0.68f, 0.01f, 0.01f, 0.0f, 0.0f, 0.0f}};

int ap_params_sample(int fitz, sp_rng *r, ap_params *p, sp_err *err)
{
    const ap_skin_type *t = ap_skin_type_range(fitz);
    if (!t) return sp_err_set(err, "appearance: Fitzpatrick type %d, expected 1..6", fitz);
    int res = p->resolution >= 64 && p->resolution <= 4096 ? p->resolution : 512;
    ap_params_default(p);
    p->resolution = res;
    /* log-uniform melanin inside the band */
    p->melanin = (float)exp(log(t->melanin_min) + (log(t->melanin_max) - log(t->melanin_min)) * sp_rng_f01(r));
    p->eumelanin = ap_u(r, t->eu_min, t->eu_max);
    p->blood = ap_u(r, 0.01f, 0.05f);
    p->oxygenation = ap_u(r, 0.6f, 0.9f);
    p->age = ap_u(r, 18.0f, 80.0f);
    p->redness = ap_u(r, 0.1f, fitz <= 2 ? 0.9f : 0.6f);
    p->lip_redness = ap_u(r, 0.2f, 0.8f);
    p->eye_darkening = ap_u(r, 0.1f, fitz >= 4 ? 0.8f : 0.5f);
    p->freckles = fitz <= 2 ? (sp_rng_f01(r) < 0.5f ? ap_u(r, 0.2f, 1.0f) : 0.0f)
                            : (sp_rng_f01(r) < 0.1f ? ap_u(r, 0.0f, 0.4f) : 0.0f);
    p->moles = ap_u(r, 0.0f, 0.6f);
    p->blotches = ap_u(r, 0.1f, 0.6f);
    p->stubble = sp_rng_f01(r) < 0.35f ? ap_u(r, 0.2f, 1.0f) : 0.0f;
    p->pores = ap_u(r, 0.2f, 0.9f);
    p->wrinkles = ap_u(r, 0.0f, 0.5f);
    p->oiliness = ap_u(r, 0.0f, 1.0f);
    p->roughness = ap_u(r, 0.38f, 0.62f);
    float u = sp_rng_f01(r), acc = 0;
    p->iris = AP_IRIS_BROWN;
    for (int i = 0; i < AP_IRIS_COUNT; i++) {
        acc += k_iris_prior[fitz - 1][i];
        if (u < acc) { p->iris = i; break; }
    }
    p->sclera_redness = ap_u(r, 0.0f, 0.6f);
    p->teeth_shade = ap_u(r, 0.0f, 1.0f);
    p->teeth_yellowing = ap_u(r, 0.0f, 0.3f) + (p->age - 18.0f) / 62.0f * 0.4f;
    p->teeth_staining = sp_rng_f01(r) < 0.25f ? ap_u(r, 0.1f, 0.8f) : 0.0f;
    p->teeth_erosion = ap_u(r, 0.0f, 0.3f) + (p->age - 18.0f) / 62.0f * 0.4f;
    p->teeth_cavities = sp_rng_f01(r) < 0.3f ? ap_u(r, 0.02f, 0.15f) : 0.0f;
    p->teeth_missing = sp_rng_f01(r) < 0.3f ? ap_u(r, 0.01f, 0.06f + 0.1f * (p->age - 18.0f) / 62.0f) : 0.0f;
    return ap_params_check(p, err);
}

/* Standard normal CDF. */
static double ap_phi(double x) { return 0.5 * erfc(-x / sqrt(2.0)); }

void ap_params_from_code(const float beta[AP_CODE_DIM], ap_params *p)
{
    double q[AP_CODE_DIM];
    for (int k = 0; k < AP_CODE_DIM; k++) {
        double b = beta[k];
        if (!(b > -4.0)) b = -4.0; /* also NaN */
        if (b > 4.0) b = 4.0;
        q[k] = ap_phi(b);
    }
    int res = p->resolution;
    ap_params_default(p);
    p->resolution = res;
    /* melanin log-uniform over the full range: equal code mass per stop of melanin, which
     * spreads the six types evenly (each band covers a similar log width) */
    p->melanin = (float)exp(log(0.01) + (log(0.5) - log(0.01)) * q[0]);
    p->eumelanin = (float)(0.3 + 0.7 * q[1]);
    p->blood = (float)(0.01 + 0.04 * q[2]);
    p->oxygenation = (float)(0.6 + 0.3 * q[3]);
    p->age = (float)(18.0 + 62.0 * q[4]);
    p->redness = (float)q[5];
    p->lip_redness = (float)(0.1 + 0.8 * q[6]);
    p->eye_darkening = (float)(0.8 * q[7]);
    p->freckles = (float)(q[8] > 0.7 ? (q[8] - 0.7) / 0.3 : 0.0);
    p->moles = (float)(0.6 * q[9]);
    p->blotches = (float)(0.7 * q[10]);
    p->stubble = (float)(q[11] > 0.6 ? (q[11] - 0.6) / 0.4 : 0.0);
    p->pores = (float)(0.1 + 0.8 * q[12]);
    p->wrinkles = (float)(0.6 * q[13]);
    p->oiliness = (float)q[14];
    p->roughness = (float)(0.35 + 0.3 * q[15]);
    p->sclera_redness = (float)(0.6 * q[16]);
    p->teeth_shade = (float)q[17];
    p->teeth_yellowing = (float)(0.7 * q[18]);
    p->teeth_staining = (float)(q[19] > 0.75 ? (q[19] - 0.75) / 0.25 : 0.0);
    int iris = (int)(q[20] * AP_IRIS_COUNT);
    p->iris = iris >= AP_IRIS_COUNT ? AP_IRIS_COUNT - 1 : iris;
    p->teeth_erosion = (float)(0.6 * q[21]);
    p->teeth_cavities = (float)(q[22] > 0.8 ? 0.5 * (q[22] - 0.8) : 0.0);
    p->teeth_missing = (float)(q[23] > 0.8 ? 0.5 * (q[23] - 0.8) : 0.0);
    /* components 24..31 are reserved (kept in the annotation, unused) */
}
