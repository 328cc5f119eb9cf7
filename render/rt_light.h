/* rt_light: the analytic lights of a scene (rt.h rt_light_desc), private to render/.
 *
 * Rectangles are sampled uniformly by area (pdf dist^2 / (A |cos|) in solid angle), spheres
 * uniformly inside the cone they subtend (pdf 1 / (2 pi (1 - cos theta_max))), distant discs
 * uniformly inside their cone. The same pdfs are returned for a direction that hits the light,
 * so BSDF sampling and light sampling are weighted against each other by MIS consistently. */
#ifndef RT_LIGHT_H
#define RT_LIGHT_H

#include "rt_internal.h"

typedef struct rt_light {
    enum rt_light_type type;
    sp_v3 L;           /* radiance */
    sp_v3 p, u, v, n;  /* RECT: centre, half edges, unit normal (u x v); SPHERE: centre p */
    float area;        /* RECT: 4 |u x v| */
    float r;           /* SPHERE */
    sp_v3 dir;         /* DISTANT: unit, towards the light */
    float cos_max;     /* DISTANT: cos of the angular radius */
    int two_sided;
} rt_light;

/* The closest area light (RECT, SPHERE) hit by the ray o + t d, t in (tnear, tfar), d unit.
 * Returns its index and fills *t, *Le (the radiance towards o, 0 from a one-sided back) and
 * *pdf (the solid-angle pdf rt_light_sample would give that direction from o); -1 if none. */
int rt_lights_hit(const rt_scene *s, sp_v3 o, sp_v3 d, float tnear, float tfar, float *t, sp_v3 *Le,
                  float *pdf);
/* Does some area light cross the ray within (tnear, tfar)? (shadow rays) */
int rt_lights_block(const rt_scene *s, sp_v3 o, sp_v3 d, float tnear, float tfar);
/* Radiance of the distant light l along an escaping unit direction d (0 outside its disc), and
 * its pdf. */
sp_v3 rt_light_distant_eval(const rt_light *l, sp_v3 d, float *pdf);
/* Samples a direction from point x towards light l from u0, u1: returns the radiance, fills
 * the unit direction, the distance to the light's surface (INFINITY for distant lights) and the
 * solid-angle pdf; 0 radiance and pdf 0 when x cannot see the light (behind a one-sided
 * rectangle, inside a sphere). */
sp_v3 rt_light_sample(const rt_light *l, sp_v3 x, float u0, float u1, sp_v3 *wi, float *dist,
                      float *pdf);

#endif
