/* lmk: what the 478 FaceMesh landmarks mean, for the dataset writer and its tests.
 *
 * MediaPipe's order and contours (face_mesh_connections), the 10 iris points, and a
 * 68-point iBUG/300W subset derived from the FaceMesh points. Points 17..67 (brows, nose, eyes,
 * mouth) are the FaceMesh vertices at the same anatomical place. The jaw 0..16 comes in two
 * conventions (recipe outputs.jaw_68):
 *   facemesh  FaceMesh face-oval vertices. The oval runs up to the temples, so 0/16 sit
 *             ~8 % of the face height above the eye corners (300W: ~0.5 % below) and 3/13
 *             are ~0.2 inter-ocular distances off the 300W mean shape.
 *   300w      the 300-W annotators' jaw: from ear level just below the eye corners down to
 *             the chin, spaced as in the 300W mean shape. Each point lies on the FaceMesh
 *             oval between two neighbouring oval vertices (lmk_blend), so it follows every
 *             identity, expression and pose as the oval does.
 * Left/right are the subject's own: 33 is the outer corner of the subject's right eye. */
#ifndef LMK_H
#define LMK_H

#define LMK_COUNT 478
#define LMK_IBUG68_COUNT 68

typedef struct lmk_group {
    const char *name;      /* "lips_outer", "eye_right", ... */
    const int *index;      /* FaceMesh indices, in contour order */
    int count;
    int closed;            /* 1 for a closed loop */
} lmk_group;

/* The groups, NULL-name terminated. Static storage. */
const lmk_group *lmk_groups(void);

/* FaceMesh index of iBUG point k (0..67) in the facemesh convention; -1 out of range. */
int lmk_ibug68(int k);

typedef enum lmk_jaw { LMK_JAW_FACEMESH = 0, LMK_JAW_300W = 1 } lmk_jaw;

/* "facemesh" / "300w" (the recipe's words) to a convention, -1 if unknown; and back. */
int lmk_jaw_parse(const char *name);
const char *lmk_jaw_name(lmk_jaw jaw);

/* A point fixed to two FaceMesh landmarks: (1 - w) L[a] + w L[b], 0 <= w < 1. A plain FaceMesh
 * point has a == b and w == 0. Interpolate 3D positions (then project: a chord of two surface
 * points projects to the chord of their projections, so K x 3D = 2D holds as for the 478). */
typedef struct lmk_blend {
    int a, b;
    float w;
} lmk_blend;

/* iBUG point k (0..67) in convention jaw. Points 17..67 are lmk_ibug68(k) in both conventions;
 * out of range gives {-1, -1, 0}. The 300w jaw is left/right symmetric: point 16 - k is point
 * k mirrored (a and b swapped for their mirror partners, w -> 1 - w). */
lmk_blend lmk_ibug68_blend(lmk_jaw jaw, int k);

/* out[0..dim) = the blend of per-landmark data pts (dim floats per landmark). */
void lmk_blend_eval(lmk_blend b, const float *pts, int dim, float *out);

/* The landmark nearer to the point (a when w <= 0.5): whose visibility the point takes. */
int lmk_blend_nearer(lmk_blend b);

/* The mirror partner of iBUG point k under a horizontal flip (the subject's left and right
 * swap): 16 - k on the jaw, 45 for 36, ... The same in both conventions; -1 out of range. */
int lmk_ibug68_mirror(int k);

/* The mirror partner of every one of the 478 landmarks (horizontal flip: the subject's left and
 * right swap), from their positions lm3d (3 x 478, a head frame with x across the face, e.g. the
 * neutral head): the point nearest to each point's reflection about the face's plane of
 * symmetry; face points pair with face points, iris points with iris points. */
void lmk_mirror_partners(const float *lm3d, int flip[LMK_COUNT]);

/* Group name of landmark i (the first group containing it) or "face" when in none. */
const char *lmk_group_of(int i);

#endif
