/* sc_studio: a procedural photo studio around a head: 1..SC_STUDIO_MAX area lights (square
 * softboxes or spheres, render/ rt_light) placed by distance, elevation and azimuth around the
 * face centre, coloured by a colour temperature (base/sp_cct.h) and scaled to an irradiance at
 * the face centre, and a flat backdrop behind the head, facing the camera.
 *
 * Frame: the head looks along +z (world), +x is the subject's left (base/sp_labels.h), +y up.
 * A light at azimuth a, elevation e, distance d sits at centre + d (sin a cos e, sin e,
 * cos a cos e) and faces the centre; intensity is the irradiance it gives a surface at the centre
 * that faces it (radiance = intensity / (pi F), F the centre's form factor of the square, or
 * intensity d^2 / (pi r^2) for a sphere), times sp_cct_rgb(kelvin) (luminance 1).
 * A light whose direction is within 40 degrees of the camera's is moved to at least 1.25x the
 * camera's distance (+ its size), behind the camera, so it never hides the face.
 * The backdrop: a 12 m square DIFFUSE plane 1.2 m behind the face centre, opposite the camera,
 * label 0 (background) and AOV_TRANSPARENT, so labels, depth, template coordinates, normals,
 * albedo and rt_visibility are those of an empty background (only alpha sees it). */
#ifndef SC_STUDIO_H
#define SC_STUDIO_H

#include "rt.h"
#include "sp_err.h"

#define SC_STUDIO_MAX 4

typedef struct sc_area {
    int sphere;          /* 1: sphere of diameter size_m, 0: square of edge size_m */
    float size_m, distance_m, elevation_deg, azimuth_deg, kelvin, intensity;
} sc_area;

typedef struct sc_studio {
    int count;                     /* lights used, 0..SC_STUDIO_MAX */
    sc_area light[SC_STUDIO_MAX];
    float backdrop_color[3];       /* linear albedo; all < 0: no backdrop */
} sc_studio;

/* The render light of area light a around face centre c (camera at cam, for the rule above). */
void sc_studio_light(const sc_area *a, const float c[3], const float cam[3], rt_light_desc *out);

/* Adds the lights and the backdrop (a material and a mesh) to scene (before rt_scene_commit).
 * Returns 0, or -1 and fills err. */
int sc_studio_add(rt_scene *scene, const sc_studio *st, const float face_centre[3], const float cam[3],
                  sp_err *err);

#endif
