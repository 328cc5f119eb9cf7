/* hr_scalp: where hair grows on the head, and the head as an obstacle for hair.
 *
 * Hair code sees the head only through hr_mesh, a read-only view of arrays (positions,
 * neutral template positions, triangles, per-triangle sp_label), so it depends on no head
 * model type; gen/ fills the view from the head model.
 *
 * Scalp parameterisation (defined on the neutral template, so it is the same for every
 * identity and expression). All in metres, in the template's head frame (ICT axes: +x the
 * subject's left, +y up, +z forward), C = (0, 0.05, 0) the cranium centre and the pole
 * P = (0, cos 15deg, -sin 15deg) (up, tilted 15 degrees back so the disc is centred on the
 * crown). For a template point p, d = (p - C)/|p - C|, theta = angle(d, P) and
 *     rho = sin(theta/2) / sin(theta_max/2),  theta_max = 130 deg  (Lambert equal-area),
 *     u = 0.5 + 0.5 rho cos(psi),  v = 0.5 - 0.5 rho sin(psi),
 * psi the azimuth of d about P measured from +x towards the front E_f = (0, sin 15, cos 15).
 * So u runs from the subject's right (0) to left (1), v from the front (0) to the back (1),
 * the crown is at (0.5, 0.5) and texel areas are nearly equal areas on the scalp. A scalp
 * point is the innermost outer-surface triangle (outward facing, theta <= theta_max + 5deg)
 * whose projection contains (u, v) - what a ray from C would hit first - stored as
 * (triangle, barycentric) so it follows every identity and expression.
 *
 * Root frame (used for the strand offsets of hr_repr): n = the interpolated, normalised
 * vertex normal of the posed mesh; t = the interpolated posed-surface gradient of v
 * ("towards the back", per-vertex, like a UV tangent), made orthogonal to n; b = n x t.
 *
 * Obstacle: a spherical height map about C of the posed head's innermost outer surface
 * (first hit from C), 128 x 256 cells in (polar angle from +y, azimuth); hr_posed_push_out
 * moves a point that lies closer to C than the surface (plus a margin) out along the ray
 * from C. The head and neck seen from C are close to star-shaped, which is what makes this
 * exact enough for scalp hair, beards and brows; directions that see no surface (the eye
 * holes when eyeballs are not part of the view, the neck opening) impose nothing.
 * Below the forehead a second, cylindrical map about the vertical axis through C (horizontal
 * first-hit distance per height and azimuth; for ear triangles the last hit, so hair goes over
 * an ear, not between ear and skull) takes over, since the neck, jaw and lips are star-shaped in
 * horizontal slices but not from C. Small openings (eyes, mouth) are closed by interpolating
 * across them in both maps. With a pose (hr_mesh.pose_R/t), both maps live in the head's own
 * unposed frame, so they stay valid when the head turns. */
#ifndef HR_SCALP_H
#define HR_SCALP_H

#include "sp_err.h"

typedef struct hr_mesh {
    int nverts, ntris;
    const float *pos;                /* nverts*3, posed positions, in units of unit_m */
    const float *tmpl;               /* nverts*3, neutral template positions (same units) */
    const int *tris;                 /* ntris*3 vertex indices */
    const unsigned char *tri_label;  /* ntris sp_label values, or NULL: every triangle is outer skin */
    const unsigned char *tri_outer;  /* optional, overrides tri_label: 0 not skin, 1 outer skin, 2 ear */
    float unit_m;                    /* metres per unit (0.01 for ICT's centimetres) */
    const float *pose_R;             /* optional rigid head pose, row-major 3x3 (NULL = none): */
    const float *pose_t;             /*   pos = R * unposed + t (t in units of unit_m)          */
} hr_mesh;

/* 1 if triangles with this label are outer skin (roots and obstacle); eyes, mouth interior,
 * teeth, eyelash strips and tear lines are not. */
int hr_label_is_outer(int label);

/* Scalp coordinates of a template point (metres). Returns rho (> 1 outside the disc). */
float hr_scalp_uv_of(const float p_m[3], float *u, float *v);
/* Inverse direction: the unit vector from C for (u, v) (rho <= 1). */
void hr_scalp_dir_of(float u, float v, float d[3]);
/* The centre C in metres. */
void hr_scalp_centre(float c[3]);

typedef struct hr_scalp hr_scalp; /* opaque: the uv lookup of the template mesh */

/* Builds the lookup from m->tmpl. Caller frees with hr_scalp_free. A template vertex that is
 * non-finite or beyond 1 km is an error (bad input), not undefined behaviour. */
int hr_scalp_build(const hr_mesh *m, hr_scalp **out, sp_err *err);
void hr_scalp_free(hr_scalp *s);

/* Locates the scalp point for (u, v): 0 and (tri, bary) if the head is there, -1 if not. */
int hr_scalp_locate(const hr_scalp *s, float u, float v, int *tri, float bary[3]);

typedef struct hr_posed hr_posed; /* opaque: per-vertex frames and the obstacle of a posed head */

/* Builds frames and obstacle from m->pos (the scalp must come from a mesh of the same
 * topology). Caller frees with hr_posed_free. Fails (bad input) on a posed vertex or pose that
 * is non-finite or beyond 1 km, so hr_generate never grows hair from NaN. */
int hr_posed_build(const hr_scalp *s, const hr_mesh *m, hr_posed **out, sp_err *err);
void hr_posed_free(hr_posed *p);

/* Root position (metres) and frame (t, b, n) of a surface point on the posed head. */
void hr_posed_frame(const hr_posed *p, int tri, const float bary[3], float root[3], float t[3], float b[3],
                    float n[3]);

/* The posed corners of a triangle (metres). */
void hr_posed_tri(const hr_posed *p, int tri, float p0[3], float p1[3], float p2[3]);

/* Pushes p (metres, in place) out of the head to at least margin_m beyond its surface.
 * Returns 1 if it moved. */
int hr_posed_push_out(const hr_posed *p, float pt[3], float margin_m);

/* World <-> the head's own unposed frame (identity when the mesh has no pose). */
void hr_posed_to_local(const hr_posed *p, const float w[3], float l[3]);
void hr_posed_to_world(const hr_posed *p, const float l[3], float w[3]);

/* The centre C of the posed head (world). */
void hr_posed_centre(const hr_posed *p, float c[3]);

/* Surface radius from C in direction of p (metres; 0 where no surface is seen) - the
 * conservative (max over neighbouring cells) value push_out uses. */
float hr_posed_surface_radius(const hr_posed *p, const float pt[3]);

#endif
