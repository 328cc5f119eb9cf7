/* lmk: FaceMesh landmark groups and the iBUG-68 subset; see lmk.h.
 * Contours follow MediaPipe's face_mesh_connections (FACEMESH_LIPS, _LEFT_EYE, ...),
 * written as ordered loops. */
#include "lmk.h"

#include <stddef.h>

static const int lips_outer[] = {61, 146, 91, 181, 84, 17, 314, 405, 321, 375, 291,
                                 409, 270, 269, 267, 0, 37, 39, 40, 185};
static const int lips_inner[] = {78, 95, 88, 178, 87, 14, 317, 402, 318, 324, 308,
                                 415, 310, 311, 312, 13, 82, 81, 80, 191};
static const int eye_right[] = {33, 7, 163, 144, 145, 153, 154, 155, 133,
                                173, 157, 158, 159, 160, 161, 246};
static const int eye_left[] = {263, 249, 390, 373, 374, 380, 381, 382, 362,
                               398, 384, 385, 386, 387, 388, 466};
static const int brow_right[] = {46, 53, 52, 65, 55, 70, 63, 105, 66, 107};
static const int brow_left[] = {276, 283, 282, 295, 285, 300, 293, 334, 296, 336};
static const int face_oval[] = {10, 338, 297, 332, 284, 251, 389, 356, 454, 323, 361, 288,
                                397, 365, 379, 378, 400, 377, 152, 148, 176, 149, 150, 136,
                                172, 58, 132, 93, 234, 127, 162, 21, 54, 103, 67, 109};
static const int iris_right[] = {468, 469, 470, 471, 472};
static const int iris_left[] = {473, 474, 475, 476, 477};
static const int nose_tip[] = {1, 4};

#define N(a) (int)(sizeof(a) / sizeof((a)[0]))

static const lmk_group groups[] = {
    {"lips_outer", lips_outer, N(lips_outer), 1},
    {"lips_inner", lips_inner, N(lips_inner), 1},
    {"eye_right", eye_right, N(eye_right), 1},
    {"eye_left", eye_left, N(eye_left), 1},
    {"brow_right", brow_right, N(brow_right), 0},
    {"brow_left", brow_left, N(brow_left), 0},
    {"face_oval", face_oval, N(face_oval), 1},
    {"iris_right", iris_right, N(iris_right), 0},
    {"iris_left", iris_left, N(iris_left), 0},
    {"nose_tip", nose_tip, N(nose_tip), 0},
    {NULL, NULL, 0, 0},
};

/* iBUG 68: jaw 0-16 (subject's right to left), brows 17-26, nose 27-35, eyes 36-47,
 * mouth outer 48-59, inner 60-67. */
static const int ibug68[LMK_IBUG68_COUNT] = {
    162, 234, 93, 58, 172, 136, 149, 148, 152, 377, 378, 365, 397, 288, 323, 454, 389,
    71, 63, 105, 66, 107, 336, 296, 334, 293, 301,
    168, 197, 5, 4, 75, 97, 2, 326, 305,
    33, 160, 158, 133, 153, 144, 362, 385, 387, 263, 373, 380,
    61, 39, 37, 0, 267, 269, 291, 405, 314, 17, 84, 181,
    78, 82, 13, 312, 308, 317, 14, 87};

const lmk_group *lmk_groups(void) { return groups; }

int lmk_ibug68(int k) { return (k >= 0 && k < LMK_IBUG68_COUNT) ? ibug68[k] : -1; }

const char *lmk_group_of(int i)
{
    for (const lmk_group *g = groups; g->name; g++)
        for (int k = 0; k < g->count; k++)
            if (g->index[k] == i) return g->name;
    return "face";
}
