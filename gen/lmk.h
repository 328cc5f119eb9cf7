/* lmk: what the 478 FaceMesh landmarks mean, for the dataset writer and its tests.
 *
 * MediaPipe's order and contours (face_mesh_connections), the 10 iris points, and a
 * 68-point iBUG/300W subset derived from the FaceMesh points (each iBUG point is the FaceMesh
 * vertex at the same anatomical place; the jaw line follows the face oval, so iBUG jaw points
 * sit on the FaceMesh oval rather than on the 300W annotators' jaw edge). Left/right are the
 * subject's own: 33 is the outer corner of the subject's right eye. */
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

/* FaceMesh index of iBUG point k (0..67). */
int lmk_ibug68(int k);

/* Group name of landmark i (the first group containing it) or "face" when in none. */
const char *lmk_group_of(int i);

#endif
