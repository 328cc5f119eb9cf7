/* rt_hairbsdf: the hair fibre scattering model of Chiang, Bitterli, Tappan and Burley,
 * "A Practical and Controllable Hair and Fur Model for Production Path Tracing" (EGSR 2016),
 * as pure functions (no Embree, no scene): evaluation, importance sampling and pdf.
 *
 * The fibre is a rough dielectric cylinder (index eta, absorption sigma_a per unit of fibre
 * radius inside it) with tilted cuticle scales (alpha). Light leaves by p = 0 (R, reflection),
 * p = 1 (TT, through), p = 2 (TRT, one internal bounce) and a residual lobe p >= 3 summed in
 * closed form. Each lobe is Mp(theta) * Ap(h) * Np(phi): a longitudinal lobe with the modified
 * Bessel function I0 (evaluated in log form when the roughness is low, where I0 overflows),
 * an attenuation from Fresnel and absorption, and an azimuthal trimmed logistic.
 *
 * Local frame (all directions are unit vectors in it):
 *   x  runs along the fibre (root to tip, the curve tangent);
 *   y  is perpendicular to x: the direction across the fibre along which h is measured;
 *   z  = x cross y.
 *   theta = asin(w.x) is the angle out of the normal plane; phi = atan2(w.z, w.y).
 *   h in [-1, 1] is the signed offset of the hit point across the fibre, as seen from wo:
 *   h = sin(phi_o - phi_n), phi_n the azimuth of the fibre's surface normal at the hit.
 *   For a ray hitting a round fibre, rt_hair_h_from_normal computes it. For a flat ribbon
 *   facing the camera, take z = the ribbon normal towards the viewer, y = the width
 *   direction, and h = -1 + 2 v with v in [0,1] the position across the width along +y
 *   (wo then has phi_o = pi/2 and h = cos(phi_n), consistent with the definition).
 *
 * Two levels of precomputation keep transcendental functions off the hot path (issue 10):
 * rt_hair_prep holds what depends on the parameters alone (made once per material), and
 * rt_hair_point what depends on (h, wo) alone (made once per shading point); the one-shot
 * rt_hair_eval / _pdf / _sample build both on every call (tests, reference). Mp, Np and the
 * elementary functions are approximations with stated bounded errors (rt_hairbsdf.c; checked
 * against exact formulas by tests/render/test_hair_approx.c).
 *
 * Convention: rt_hair_eval returns f(wo, wi) * |cos| already, i.e. sum_p Mp Ap Np per unit
 * solid angle of wi, so the integrator multiplies the incident radiance by it and by no cosine.
 * With sigma_a = 0 its integral over the sphere is 1 (white furnace). rt_hair_sample returns
 * weight = eval / pdf for the sampled direction.
 *
 * wo points away from the fibre towards the viewer, wi away from it towards the light.
 * The model is reciprocal only where Chiang's is: alpha = 0, h = 0 and |theta_i| = |theta_o|
 * (Ap depends on theta_o and h alone, and the cuticle tilt shifts lobes asymmetrically). */
#ifndef RT_HAIRBSDF_H
#define RT_HAIRBSDF_H

typedef struct rt_hair_params {
    float sigma_a[3]; /* absorption coefficient inside the fibre, per unit fibre radius (Rec.709 rgb) */
    float beta_m;     /* longitudinal roughness in (0, 1]; 0.3 is typical */
    float beta_n;     /* azimuthal roughness in (0, 1]; 0.3 is typical */
    float alpha;      /* cuticle scale tilt in degrees; 2 is typical */
    float eta;        /* index of refraction of the fibre; 1.55 for keratin */
} rt_hair_params;

/* Chiang's absorption from melanin concentrations: eumelanin (dark brown-black; ~8 for black
 * hair, ~1.3 brown, ~0.3 blonde) and pheomelanin (red; ~0.5-3 for red hair). Fills
 * out->sigma_a and sets beta_m, beta_n, alpha, eta to the typical values above. */
void rt_hair_params_from_melanin(float eumelanin, float pheomelanin, rt_hair_params *out);

/* Chiang's inverse mapping from a desired multiple-scattered colour (linear rgb in (0,1])
 * to sigma_a, given beta_n. */
void rt_hair_sigma_a_from_color(const float color[3], float beta_n, float sigma_a[3]);

/* f(wo, wi) |cos| (see the convention above) into f_out[3]. */
void rt_hair_eval(const rt_hair_params *hp, float h, const float wo[3], const float wi[3], float f_out[3]);

/* Samples wi for wo from u[4] uniform in [0,1): u[0] picks the lobe, u[1], u[2] the
 * longitudinal angle, u[3] the azimuth. Writes wi, weight = f |cos| / pdf (rgb) and *pdf
 * (per solid angle). A *pdf of 0 means no sample (weight 0). */
void rt_hair_sample(const rt_hair_params *hp, float h, const float wo[3], const float u[4], float wi[3],
                    float weight[3], float *pdf);

/* Solid-angle pdf of rt_hair_sample choosing wi. */
float rt_hair_pdf(const rt_hair_params *hp, float h, const float wo[3], const float wi[3]);

/* Per-material constants (no pointers: copy freely). */
typedef struct rt_hair_prep {
    float sigma_a[3], eta;
    float v[4], inv_v[4], mp_k[4], e2v[4]; /* variance per lobe, 1/v, 1/(v (1-e^{-2/v})), e^{-2/v} */
    float s, inv_s, np_k, cdf_lo, cdf_k;   /* logistic scale, 1/(s (cdf(pi)-cdf(-pi))), cdf(-pi), cdf range */
    float sin2k[3], cos2k[3];              /* sin/cos of 2^k alpha */
} rt_hair_prep;

/* Per-shading-point state for a given (prep, h, wo). */
typedef struct rt_hair_point {
    float sin_o, cos_o, phi_o;
    float sin_op[4], cos_op[4]; /* theta_o tilted per lobe */
    float phi_p[3];             /* azimuthal lobe centres */
    float ap[4][3], ap_pdf[4];
} rt_hair_point;

void rt_hair_prepare(const rt_hair_params *hp, rt_hair_prep *out);
void rt_hair_point_setup(const rt_hair_prep *l, float h, const float wo[3], rt_hair_point *out);
/* f |cos| into f[3] and, if pdf is not NULL, the sampling pdf of wi (one pass for both). */
void rt_hair_point_eval(const rt_hair_prep *l, const rt_hair_point *g, const float wi[3], float f[3], float *pdf);
/* As rt_hair_sample, for a prepared point. */
void rt_hair_point_sample(const rt_hair_prep *l, const rt_hair_point *g, const float u[4], float wi[3],
                          float weight[3], float *pdf);

/* The approximations, exposed for tests/render/test_hair_approx.c (stated error bounds there and
 * in rt_hairbsdf.c): Mp for variance v, the trimmed logistic Np(dphi) on [-pi, pi] for scale s,
 * and the elementary functions (fexp: x in [-87, 88]; flog: normal x > 0; fsincos: |x| < 400). */
float rt_hair_mp(float cos_i, float cos_o, float sin_i, float sin_o, float v);
float rt_hair_np(float dphi, float s);
float rt_hair_fexp(float x);
float rt_hair_flog(float x);
float rt_hair_fatan2(float y, float x);
void rt_hair_fsincos(float x, float *s, float *c);

/* h for a hit on a round fibre: wo and the surface normal n at the hit, both in the local
 * frame above. Returns sin(phi_o - phi_n) clamped to [-1, 1]. */
float rt_hair_h_from_normal(const float wo[3], const float n[3]);

#endif
