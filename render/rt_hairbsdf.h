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
 * The per-fibre terms (variances, logistic scale, tilt) are derived from the parameters on
 * every call; that costs a few dozen flops next to the transcendental work of an evaluation.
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

/* h for a hit on a round fibre: wo and the surface normal n at the hit, both in the local
 * frame above. Returns sin(phi_o - phi_n) clamped to [-1, 1]. */
float rt_hair_h_from_normal(const float wo[3], const float n[3]);

#endif
