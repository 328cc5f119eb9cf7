/* rt: the path tracer on Embree 3 (public interface of render/).
 *
 * A device (Embree device + a persistent thread pool) makes scenes; a scene holds triangle
 * meshes and curves with materials and per-primitive labels; rt_render traces one image of a
 * scene from a pinhole camera under an environment and fills an RGB image and the AOVs
 * (template coordinates, label, depth, normal, albedo, alpha) from the same camera paths.
 * rt_visibility answers "is this 3D point seen by the camera, and if not, what hides it".
 *
 * Conventions (also in docs/render.md):
 * - Units: whatever the caller uses (the generator: metres). Depth is in those units.
 * - Camera (OpenCV): x_c = R x_w + t; the camera looks along +z_c, x_c right, y_c down in the
 *   image. A point projects to continuous pixel coordinates u = fx x_c/z_c + cx,
 *   v = fy y_c/z_c + cy. Pixel (i, j) (column i, row j, row 0 at the top) covers
 *   [i, i+1) x [j, j+1), so pixel 0's centre is u = 0.5. frame planes are row-major:
 *   index j*width + i.
 * - Lat-long environment maps: world +y is up. Row 0 of the image is the zenith (+y), the last
 *   row the nadir. Column coordinate s in [0,1) (s = (col + 0.5)/w at texel centres) maps to
 *   the azimuth phi = 2 pi (s - 0.5) with direction (sin phi sin theta, cos theta,
 *   -cos phi sin theta): the image centre (s = 0.5) is the direction -z, s = 0.75 is +x,
 *   s = 0.25 is -x, the left/right edges are +z. rotation_deg turns the environment about +y
 *   (right-handed: +90 moves what was at -z to -x).
 * - Colour: scene-linear Rec.709 RGB throughout; display transforms live in image/img.h.
 *
 * Threads: rt_render runs its tiles on the device's pool; a device and its scenes must be used
 * from one caller thread at a time. Results do not depend on the thread count: a pixel's random
 * numbers depend only on (seed, pixel, sample index, dimension). */
#ifndef RT_H
#define RT_H

#include <stdint.h>

#include "sp_err.h"

typedef struct rt_device rt_device;
typedef struct rt_scene rt_scene;
typedef struct rt_texture rt_texture;
typedef struct rt_env rt_env;

/* ---- device ---------------------------------------------------------------------------- */

/* The most threads a device runs (its pool and Embree's). */
#define RT_MAX_THREADS 256

/* threads <= 0: all cores (at most RT_MAX_THREADS). Returns NULL and fills err when threads >
 * RT_MAX_THREADS (bad input), or when Embree or the thread pool cannot start. Embree errors of
 * later calls on the device are reported, with Embree's message, in the sp_err of the rt_ call
 * that failed. Caller frees with rt_device_free (after freeing its scenes). */
rt_device *rt_device_new(int threads, sp_err *err);
void rt_device_free(rt_device *dev);
int rt_device_threads(const rt_device *dev);

/* ---- textures -------------------------------------------------------------------------- */

enum rt_wrap { RT_WRAP_REPEAT = 0, RT_WRAP_CLAMP = 1 };

/* A float texture of w x h texels with 1..4 channels, row-major, row 0 at v = 0 (so a texel
 * (x, y) covers uv [x/w, (x+1)/w) x [y/h, (y+1)/h); callers whose images have row 0 at the top
 * and v up pass flip_v = 1). Data is copied. Bilinear filtering. Reference counted: materials
 * that use a texture retain it, so the caller may rt_texture_free it right after adding the
 * materials. Returns NULL and fills err on bad arguments or allocation failure. */
rt_texture *rt_texture_new(int w, int h, int channels, const float *data, enum rt_wrap wrap,
                           int flip_v, sp_err *err);
void rt_texture_free(rt_texture *tex);
/* A texture's texels as stored (row 0 at v = 0, after any flip_v), owned by the texture. */
const float *rt_texture_data(const rt_texture *tex, int *w, int *h, int *channels);

/* ---- materials ------------------------------------------------------------------------- */

enum rt_material_type {
    RT_MAT_DIFFUSE = 0, /* Lambert: albedo (x albedo_tex), optional normal map; nothing else */
    RT_MAT_LAYERED,     /* a Lambert base under one or two GGX lobes with dielectric (Schlick)
                           Fresnel, and an optional grazing tint of the base (see below) */
    RT_MAT_DIELECTRIC,  /* smooth glass-like: refracting (closed shells, e.g. a cornea) or thin
                           (RT_MATF_THIN); see docs/render.md for the "caustics off" rule */
    RT_MAT_HAIR,        /* hair fibre (Chiang 2016, rt_hairbsdf); on a mesh: Lambert in the
                           fibre's colour */
    RT_MAT_TYPE_COUNT
};

/* Material flags. */
enum {
    RT_MATF_AOV_TRANSPARENT = 1 << 0, /* skipped by AOVs and rt_visibility (cornea, tear line) */
    RT_MATF_THIN = 1 << 1             /* DIELECTRIC: thin sheet (no refraction) */
};

/* One material. Fields a type does not name below are ignored by it.
 *
 * LAYERED: f = base + (1 - mix) GGX(roughness) F + mix GGX(roughness2) F, where
 *   F = specular * Schlick(F0 from ior) at the microfacet normal, and
 *   base = albedo/pi (1 - specular F(cos_i)) (1 - specular F(cos_o)) T(cos_i) T(cos_o) with the
 *   grazing tint T(c) = 1 - grazing_strength (1 - grazing_tint) (1 - c), per channel.
 *   The tint turns the base towards grazing_tint where light or view graze the surface: a red
 *   tint is the cheap look of light that travelled under skin (the terminator), a blue-grey
 *   one that of translucent edges (enamel). Symmetric in i and o (reciprocal); it only removes
 *   energy. specular = 0 leaves a (tinted) Lambert base; lobe_mix = 0 one lobe;
 *   grazing_strength = 0 no tint. A low roughness (~0.2) is a sharp, wet-looking highlight.
 *   (The head presets: gen/scene/, prefix sc_.) */
typedef struct rt_material {
    enum rt_material_type type;
    unsigned flags;
    float albedo[3];          /* DIFFUSE, LAYERED: diffuse albedo (linear), times albedo_tex */
    float roughness;          /* LAYERED: lobe 1, GGX alpha = roughness^2; times roughness_tex */
    float roughness2;         /* LAYERED: lobe 2 roughness (used when lobe_mix > 0) */
    float lobe_mix;           /* LAYERED: weight of lobe 2 in [0,1] */
    float specular;           /* LAYERED: scale of the specular lobes in [0,1] (1 = physical) */
    float ior;                /* LAYERED: Fresnel index of the lobes; DIELECTRIC: its index */
    float grazing_tint[3];    /* LAYERED: colour the base turns to at grazing angles */
    float grazing_strength;   /* LAYERED: in [0,1]; 0 disables the tint */
    /* HAIR: melanin concentrations, longitudinal roughness, azimuthal roughness, cuticle tilt
     * (degrees). */
    float eumelanin, pheomelanin, hair_roughness, hair_azimuthal_roughness, cuticle_tilt_deg;
    /* Optional textures through the mesh UVs (retained). albedo: 3 or 4 channels (linear; 1
     * channel scales all three); normal: 3 channels tangent space in [0,1] encoding (OpenGL
     * convention, +v = +bitangent); roughness: 1 channel multiplier. */
    rt_texture *albedo_tex, *normal_tex, *roughness_tex;
    float normal_strength;    /* scales the tangent xy of the normal map (1 = as is) */
} rt_material;

/* Defaults for a type, then adjust: every type albedo 0.8 grey, normal_strength 1, no
 * textures, no flags; LAYERED roughness 0.3, roughness2 0.5, lobe_mix 0, specular 1, ior 1.45,
 * grazing_tint (1,1,1) strength 0 (one plain glossy lobe); DIELECTRIC ior 1.376 (cornea),
 * AOV_TRANSPARENT; HAIR eumelanin 1, pheomelanin 0.1, roughness 0.3, azimuthal 0.3, tilt 2. */
rt_material rt_material_default(enum rt_material_type type);

/* ---- scene ----------------------------------------------------------------------------- */

enum rt_build {
    RT_BUILD_FAST = 0,   /* low quality BVH: fastest build */
    RT_BUILD_MEDIUM = 1, /* default */
    RT_BUILD_HIGH = 2    /* spatial splits: slowest build, fastest traversal */
};

typedef struct rt_scene_opts {
    enum rt_build build;
    int compact;   /* RTC_SCENE_FLAG_COMPACT: smaller BVH nodes, slower traversal (the dataset
                      pipeline leaves it off: ~5 % less CPU, no more memory, measured) */
    int dynamic;   /* for sequences of the same topology: a two-level BVH whose meshes are
                      refit (not rebuilt) after rt_scene_update_mesh (~8x cheaper commits,
                      slightly slower traversal; see docs/render.md) */
} rt_scene_opts;

/* opts may be NULL (medium, compact off, dynamic off). Caller frees with rt_scene_free.
 * Returns NULL and fills err on failure. */
rt_scene *rt_scene_new(rt_device *dev, const rt_scene_opts *opts, sp_err *err);
void rt_scene_free(rt_scene *scene);
/* Drops all geometry and materials, keeps the allocation for the next sample. */
void rt_scene_clear(rt_scene *scene);

/* Returns the material's index (>= 0), or -1 and fills err. Textures are retained. */
int rt_scene_add_material(rt_scene *scene, const rt_material *mat, sp_err *err);

typedef struct rt_mesh_desc {
    int num_vertices, num_triangles;
    const float *positions;      /* 3 * num_vertices, required */
    const float *normals;        /* 3 * num_vertices or NULL (then faceted geometric normals) */
    const float *uvs;            /* 2 * num_vertices or NULL */
    const float *attrib;         /* 3 * num_vertices template coordinates, or NULL (AOV 0) */
    const uint32_t *triangles;   /* 3 * num_triangles, counter-clockwise = front */
    const int32_t *tri_material; /* per triangle, or NULL: all use `material` */
    const uint16_t *tri_label;   /* per triangle, or NULL: all use `label` */
    int material;
    uint16_t label;
} rt_mesh_desc;

/* Copies all arrays. Returns the mesh id (>= 0) or -1 and fills err (bad indices, material
 * out of range). The scene must be (re)committed before rendering. */
int rt_scene_add_mesh(rt_scene *scene, const rt_mesh_desc *desc, sp_err *err);

/* Replaces the positions (and normals, if given and the mesh has normals) of a mesh of the same
 * topology, for the next sample; at the next commit the BVH is refit if the scene is dynamic,
 * rebuilt otherwise. */
int rt_scene_update_mesh(rt_scene *scene, int mesh_id, const float *positions,
                         const float *normals, sp_err *err);

enum rt_curve_shape { RT_CURVE_ROUND = 0, RT_CURVE_FLAT = 1 /* camera-facing ribbon */ };
enum rt_curve_basis {
    RT_CURVE_BSPLINE = 0,    /* uniform cubic B-spline (smooth, approximating) */
    RT_CURVE_CATMULL_ROM = 1, /* interpolating: the curve passes through every point */
    RT_CURVE_LINEAR = 2       /* straight segments between the points: the fastest to trace,
                                 for strands that are thin on screen */
};

typedef struct rt_curves_desc {
    int num_strands;
    const int32_t *strand_points;   /* points per strand (>= 2) */
    const float *points;            /* 4 per point: x, y, z, radius; strands back to back */
    const int32_t *strand_material; /* per strand or NULL: all use `material` */
    const uint16_t *strand_label;   /* per strand or NULL: all use `label` */
    const float *strand_attrib;     /* 3 per strand template coordinate (e.g. root) or NULL */
    int material;
    uint16_t label;
    enum rt_curve_shape shape;
    enum rt_curve_basis basis;
} rt_curves_desc;

/* Copies. The first and last point of every strand are replicated once, so a Catmull-Rom
 * strand starts and ends exactly at its first/last point and a B-spline strand near them.
 * Returns the curve set id (>= 0) or -1 and fills err. */
int rt_scene_add_curves(rt_scene *scene, const rt_curves_desc *desc, sp_err *err);

/* Builds or refits the BVH. Must be called after adding/updating geometry. */
int rt_scene_commit(rt_scene *scene, sp_err *err);

/* Read access to a scene's contents as they are rendered (for exporters such as `sphear-gen
 * scene export`). Pointers belong to the scene and stay valid until it is cleared or freed. */
int rt_scene_material_count(const rt_scene *scene);
const rt_material *rt_scene_material(const rt_scene *scene, int i); /* NULL out of range */
int rt_scene_geometry_count(const rt_scene *scene);   /* meshes and curve sets, by id */
int rt_scene_is_curves(const rt_scene *scene, int id); /* 1 curve set, 0 mesh or no such id */
/* The triangles of mesh id as added (3 indices each) and their materials; -1 if id is not a
 * mesh. */
int rt_scene_mesh_triangles(const rt_scene *scene, int id, int *num_triangles,
                            const uint32_t **triangles, const int32_t **tri_material);

/* ---- environment ----------------------------------------------------------------------- */

/* Lat-long RGB float image (3*w*h, row-major, row 0 = zenith), copied; builds the
 * importance-sampling tables. Caller frees with rt_env_free. Both return NULL and fill err on
 * bad arguments or allocation failure. */
rt_env *rt_env_new_image(const float *rgb, int w, int h, sp_err *err);
rt_env *rt_env_new_constant(float r, float g, float b, sp_err *err);
void rt_env_free(rt_env *env);

/* ---- camera, settings, frame ----------------------------------------------------------- */

typedef struct rt_camera {
    int width, height;
    float fx, fy, cx, cy; /* pixels */
    float R[3][3];        /* world -> camera rotation, row-major */
    float t[3];           /* x_c = R x_w + t */
    /* Thin lens (defocus). Zero (a memset camera) is the pinhole. With aperture_radius > 0 and
     * focus_distance > 0, every path sample leaves a point of the lens disc of that radius
     * (scene units, in the camera's x-y plane about the centre; one sampler pair per sample,
     * deterministic like the rest) towards the point where the pinhole ray through its pixel
     * position meets the plane z_c = focus_distance (scene units). Points on that plane stay
     * sharp; a point at depth z is blurred into a disc of diameter
     * 2 aperture_radius fx |1/z - 1/focus_distance| pixels (the circle of confusion; the image
     * scale stays the pinhole's fx). aperture_radius > 0 with focus_distance <= 0 is a
     * pinhole. */
    float aperture_radius, focus_distance;
    /* Camera shake over the shutter (motion blur). Zero is a still camera. A rotation vector in
     * camera space (axis times angle, radians) swept over the shutter: the sample at shutter
     * time tau in [-1/2, 1/2) (one more sampler value) sees the camera turned by the rotation
     * tau * motion_rot about its centre, i.e. world -> camera exp(tau [w])^T R. A small
     * rotation about the camera y axis streaks the image by about fx |w| pixels along x.
     * The exact planes (depth, tmpl, label), rt_camera_project and rt_visibility use the
     * pinhole ray through the lens centre at the shutter centre (tau = 0), so labels and
     * landmarks are those of the sharp pinhole camera: exact for geometry at the focus plane,
     * while the RGB, alpha, albedo and normal planes show the defocus and motion. */
    float motion_rot[3];
} rt_camera;

enum rt_background {
    RT_BG_ENV = 0,        /* camera rays that miss see the environment; alpha 0 there */
    RT_BG_COLOR = 1,      /* they see bg_color */
    RT_BG_TRANSPARENT = 2 /* they see black (rgb is premultiplied by alpha) */
};

typedef struct rt_settings {
    int spp;              /* samples per pixel (>= 1) */
    int max_depth;        /* max scattering events along a path (>= 1) */
    int rr_depth;         /* Russian roulette from this depth on */
    uint64_t seed;
    float env_rotation_deg, env_exposure_ev; /* env radiance scaled by 2^exposure_ev */
    enum rt_background background;
    float bg_color[3];
    /* Optional distant key light: irradiance (on a surface facing it) per channel, direction
     * *towards* the light (world, need not be normalised); off when all irradiance is 0. */
    float key_irradiance[3];
    float key_dir[3];
    float clamp_indirect; /* >0: clamp each indirect contribution's max channel (fireflies) */
    enum rt_strategy {
        RT_STRATEGY_MIS = 0,        /* the default */
        RT_STRATEGY_LIGHT_ONLY = 1, /* env only by light sampling (tests) */
        RT_STRATEGY_BSDF_ONLY = 2   /* env only by BSDF sampling (tests) */
    } strategy;
    /* Bounded hair-hair multiple scattering (issue 10; docs/render.md "Hair bounces"): from a
     * path's K-th hair scattering event on, the usual Russian roulette (survival probability
     * min(max throughput channel, 0.95)) runs at every vertex whatever rr_depth says. A hair
     * bounce keeps roughly the fibre's attenuation (dark hair ~0.05-0.3), so most paths end
     * there and the survivors carry a throughput of ~1: unbiased (the same mean image), more
     * noise only in the multiply-scattered light of dark hair, which is dim.
     * K = hair_bounces; 0 = RT_HAIR_BOUNCES_DEFAULT, < 0 = off (roulette from rr_depth only). */
    int hair_bounces;
    /* Optional: called from the render threads after each finished tile with the tiles done
     * so far and the total (for a progress display; must be thread-safe and quick). It never
     * changes what is rendered. */
    void (*progress)(void *user, int tiles_done, int tiles_total);
    void *progress_user;
    /* Adaptive sampling: > 0 lets a pixel stop before spp (which becomes the maximum) once the
     * estimated standard error of its mean, in approximate display units (sRGB-like encoded
     * luminance, 0..1; 0.01 is ~2.5 of 255 levels), falls below this, checked every 4 samples
     * after min(spp, max(8, spp/8)) samples. A pixel's decision depends only on its own
     * samples, so results stay thread-count independent. 0 (default): plain fixed spp. */
    float noise_threshold;
} rt_settings;

/* spp 16, max_depth 6, rr_depth 3, seed 0, env as background, no key light, no clamp, no
 * progress callback, noise_threshold 0 (no adaptive sampling). */
rt_settings rt_settings_default(void);

/* rt_settings.hair_bounces = 0 means this K. */
#define RT_HAIR_BOUNCES_DEFAULT 1

/* Output planes, all width*height (x3 for rgb, normal, tmpl, albedo), row-major.
 * - rgb: scene-linear Rec.709 radiance, box-filtered over the pixel (coverage-weighted).
 * - alpha: fraction of camera samples that hit geometry.
 * - albedo, normal: coverage-weighted means over the samples that hit geometry, of the first
 *   hit not flagged AOV_TRANSPARENT (normal: world-space shading normal, renormalised;
 *   albedo: the material's diffuse colour there); 0 where alpha = 0.
 * - depth, tmpl, label: exact, from one extra ray through the pixel centre (no blending across
 *   edges), first hit not flagged AOV_TRANSPARENT; depth = camera-space z in scene units,
 *   tmpl = the interpolated mesh attribute (curves: the strand's attribute); background:
 *   depth 0, tmpl 0, label 0. */
typedef struct rt_frame {
    int width, height;
    float *rgb, *alpha, *depth, *normal, *tmpl, *albedo;
    uint16_t *label;
    /* variance: per pixel, the estimated variance of the rgb mean's luminance (sample variance
     * of the luminance / samples taken; 0 with one sample), in scene-linear units squared;
     * samples: camera samples taken per pixel (spp, or fewer with noise_threshold). Both filled
     * by every rt_render; used by rt_denoise (render/rt_denoise.h). */
    float *variance;
    uint32_t *samples;
    /* statistics of the last rt_render into this frame: rays traced (closest-hit + shadow) */
    uint64_t rays, shadow_rays;
} rt_frame;

/* Caller frees with rt_frame_free. NULL and err filled on a bad size or allocation failure. */
rt_frame *rt_frame_new(int width, int height, sp_err *err);
void rt_frame_free(rt_frame *frame);

/* Renders into out (same size as the camera). Returns 0, or -1 and fills err. */
int rt_render(rt_scene *scene, const rt_camera *cam, const rt_env *env, const rt_settings *s,
              rt_frame *out, sp_err *err);

/* Projects a world point to continuous pixel coordinates; returns 0 if behind the camera. */
int rt_camera_project(const rt_camera *cam, const float p[3], float *u, float *v, float *z);

enum rt_vis { RT_VISIBLE = 0, RT_OCCLUDED = 1, RT_OUTSIDE_FRAME = 2 };

/* Is world point p visible from the camera centre? A hit closer than (distance - eps) that is
 * not AOV_TRANSPARENT occludes; *occluder_label (may be NULL) gets its label (0 otherwise).
 * OUTSIDE_FRAME when p is behind the camera or projects outside [0,w) x [0,h). */
enum rt_vis rt_visibility(rt_scene *scene, const rt_camera *cam, const float p[3], float eps,
                          uint16_t *occluder_label);


/* ---- lights (render/rt_light.c) -------------------------------------------------------- */

/* Analytic light sources in a scene, besides the environment: sampled by next-event estimation
 * (one light per vertex, chosen uniformly) with MIS against BSDF sampling, and seen by camera
 * rays and reflections that hit them. They are not Embree geometry: they do not appear in the
 * AOVs (label, depth, template coordinates, alpha, albedo, normal) nor in rt_visibility, but
 * they block shadow rays towards the environment and other lights, and paths end on them
 * (they emit, they do not reflect). */
enum rt_light_type {
    RT_LIGHT_RECT = 0,   /* parallelogram position + a u + b v, a, b in [-1, 1]; emits on the side
                            of u x v (one-sided) or on both (two_sided) */
    RT_LIGHT_SPHERE = 1, /* sphere (position, radius), emits outwards */
    RT_LIGHT_DISTANT = 2 /* a disc at infinity (the sun): direction towards it, angular radius
                            half_angle_deg (> 0); seen by rays that escape (not by camera rays
                            when the background is a colour or transparent) */
};

typedef struct rt_light_desc {
    enum rt_light_type type;
    float radiance[3];     /* emitted radiance, linear RGB (all types) */
    float position[3];     /* RECT: centre; SPHERE: centre */
    float u[3], v[3];      /* RECT: half-edge vectors (need not be orthogonal, not parallel) */
    int two_sided;         /* RECT */
    float radius;          /* SPHERE (> 0) */
    float direction[3];    /* DISTANT: towards the light (need not be normalised) */
    float half_angle_deg;  /* DISTANT: angular radius in (0, 30]; the sun: 0.2665 */
} rt_light_desc;

/* Copies the light into the scene (rt_scene_clear removes it; no commit needed). Returns its
 * index (>= 0) or -1 and fills err (bad type, degenerate size, negative or non-finite
 * radiance). A distant disc of radiance L gives the irradiance L pi sin^2(half angle) on a
 * surface facing it (rt_light_distant_radiance converts). */
int rt_scene_add_light(rt_scene *scene, const rt_light_desc *light, sp_err *err);
int rt_scene_light_count(const rt_scene *scene);
/* The radiance of a distant disc of angular radius half_angle_deg that gives irradiance E. */
float rt_light_distant_radiance(float irradiance, float half_angle_deg);

#endif
