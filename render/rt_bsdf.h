/* rt_bsdf: the scattering models of render/, as pure functions over a shading point.
 *
 * A shading point carries its local frame and the parameters resolved from the material and
 * its textures (rt_bsdf_setup does that from an rt_material). Three families:
 *   LAYERED    (RT_MAT_LAYERED, and DIFFUSE as its case with every option off): a diffuse
 *              base under up to two GGX lobes with Schlick Fresnel. The base is weighted by (1 - F(cos_i))(1 - F(cos_o))
 *              (energy the specular layer reflected cannot also be diffused) and by a
 *              symmetric grazing tint T(cos_i) T(cos_o), T(c) = 1 - s (1 - tint) (1 - c):
 *              near grazing light or view the diffuse colour shifts towards `tint`, the cheap
 *              look of light that travelled under the skin (red at the terminator) or through
 *              enamel edges (blue-grey). Symmetric in i and o, so reciprocal; it only removes
 *              energy, so it never exceeds the albedo.
 *   DIELECTRIC smooth Fresnel reflection/refraction (or a thin sheet: reflection 2F/(1+F) and
 *              straight transmission).
 *   HAIR       Chiang 2016 via rt_hairbsdf.
 * Convention: directions are world-space unit vectors pointing away from the surface;
 * eval returns f * |cos_i| (so hair and surfaces share one interface) and the solid-angle pdf
 * with which sample would have chosen wi; sample returns weight = f |cos_i| / pdf. */
#ifndef RT_BSDF_H
#define RT_BSDF_H

#include "rt.h"
#include "rt_hairbsdf.h"
#include "sp_math.h"

enum rt_bsdf_kind { RT_BSDF_LAYERED = 0, RT_BSDF_DIELECTRIC = 1, RT_BSDF_HAIR = 2 };

typedef struct rt_bsdf {
    enum rt_bsdf_kind kind;
    sp_v3 n, t, b;      /* shading frame (n = z), n on the side of wo for LAYERED */
    sp_v3 ng;           /* geometric normal, same side as n */
    /* LAYERED */
    sp_v3 diffuse;      /* albedo */
    sp_v3 tint;
    float tint_strength;
    float alpha1, alpha2, mix2; /* GGX alphas, weight of lobe 2 */
    float f0, spec;     /* Schlick F0, specular scale (0: no specular) */
    /* DIELECTRIC */
    float eta;          /* ior of the inside over the outside */
    int thin, entering; /* entering: wo is on the outer (front) side */
    /* HAIR (frame: t = x along the fibre, b = y across, n = z) */
    rt_hair_params hp;
    float h;
    /* HAIR, prepared (rt_hair_prep of hp, and the point for h and the wo given to setup): when
     * hprep is set, eval and sample use these and assume that same wo. */
    const rt_hair_prep *hprep;
    rt_hair_point hpt;
} rt_bsdf;

/* f |cos| for the pair; *pdf the solid-angle pdf of sampling wi (0 for delta BSDFs). */
sp_v3 rt_bsdf_eval(const rt_bsdf *b, sp_v3 wo, sp_v3 wi, float *pdf);

/* Samples wi from u[0..3]; returns 0 if no direction. *delta = 1 for specular events
 * (pdf then meaningless: MIS treats the vertex as not light-sampleable). */
int rt_bsdf_sample(const rt_bsdf *b, sp_v3 wo, const float u[4], sp_v3 *wi, sp_v3 *weight,
                   float *pdf, int *delta);

/* Is the BSDF a pure delta (no NEE)? */
static inline int rt_bsdf_is_delta(const rt_bsdf *b) { return b->kind == RT_BSDF_DIELECTRIC; }

/* Fresnel reflectance of a smooth dielectric for cos_i (> 0 outside) and eta = n_t / n_i. */
float rt_fresnel_dielectric(float cos_i, float eta);

/* Layered parameters of a material at a point with resolved albedo and roughness. */
void rt_bsdf_layered_from_material(rt_bsdf *b, const rt_material *m, sp_v3 albedo, float rough);

/* Approximate diffuse colour of a hair fibre (for the albedo AOV and the curve fallback). */
sp_v3 rt_hair_albedo(const rt_hair_params *hp);

#endif
