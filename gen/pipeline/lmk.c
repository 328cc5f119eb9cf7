/* lmk: FaceMesh landmark groups and the iBUG-68 subset; see lmk.h.
 * Contours follow MediaPipe's face_mesh_connections (FACEMESH_LIPS, _LEFT_EYE, ...),
 * written as ordered loops. */
#include "lmk.h"

#include <stddef.h>
#include <string.h>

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

/* The 300w jaw, 0 (subject's right, ear level) to 16, as points on the face oval. Derived on the
 * neutral mean head by tests/gen/test_jaw68.c (which checks this table against its derivation and
 * prints it with SPHEAR_JAW68_DERIVE=1): the head is projected frontally, its points 17..67 are
 * similarity-fitted onto the 300W mean shape (OpenFace's dlib mean, see docs/dataset.md), and
 * each jaw point is the point of the oval polyline nearest to the mean shape's, averaged with the
 * mirror of its partner 16 - k so the table is exactly symmetric. */
static const lmk_blend jaw300w[17] = {
    {162, 127, 0.754f}, {127, 234, 0.834f}, {93, 132, 0.083f}, {132, 58, 0.231f},
    {58, 172, 0.418f}, {136, 150, 0.028f}, {150, 149, 0.839f}, {176, 148, 0.728f},
    {152, 152, 0.000f}, {377, 400, 0.272f}, {378, 379, 0.161f}, {379, 365, 0.972f},
    {397, 288, 0.582f}, {288, 361, 0.769f}, {361, 323, 0.917f}, {454, 356, 0.166f},
    {356, 389, 0.246f}};

/* iBUG's own left/right pairs (jaw reversed, brows 17-21 <-> 26-22, nose wings, eyes from the
 * outer corners, mouth from the corners); tests/gen/test_jaw68.c checks them against the
 * mirrored neutral head. */
static const signed char ibug68_mirror[LMK_IBUG68_COUNT] = {
    16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0,
    26, 25, 24, 23, 22, 21, 20, 19, 18, 17,
    27, 28, 29, 30, 35, 34, 33, 32, 31,
    45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40,
    54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55,
    64, 63, 62, 61, 60, 67, 66, 65};

const lmk_group *lmk_groups(void) { return groups; }

int lmk_ibug68(int k) { return (k >= 0 && k < LMK_IBUG68_COUNT) ? ibug68[k] : -1; }

int lmk_jaw_parse(const char *name)
{
    if (name && !strcmp(name, "facemesh")) return LMK_JAW_FACEMESH;
    if (name && !strcmp(name, "300w")) return LMK_JAW_300W;
    return -1;
}

const char *lmk_jaw_name(lmk_jaw jaw) { return jaw == LMK_JAW_300W ? "300w" : "facemesh"; }

lmk_blend lmk_ibug68_blend(lmk_jaw jaw, int k)
{
    if (k < 0 || k >= LMK_IBUG68_COUNT) return (lmk_blend){-1, -1, 0};
    if (jaw == LMK_JAW_300W && k < 17) return jaw300w[k];
    return (lmk_blend){ibug68[k], ibug68[k], 0};
}

void lmk_blend_eval(lmk_blend b, const float *pts, int dim, float *out)
{
    for (int d = 0; d < dim; d++)
        out[d] = (1.0f - b.w) * pts[dim * b.a + d] + b.w * pts[dim * b.b + d];
}

int lmk_blend_nearer(lmk_blend b) { return b.w <= 0.5f ? b.a : b.b; }

int lmk_ibug68_mirror(int k) { return (k >= 0 && k < LMK_IBUG68_COUNT) ? ibug68_mirror[k] : -1; }

const char *lmk_group_of(int i)
{
    for (const lmk_group *g = groups; g->name; g++)
        for (int k = 0; k < g->count; k++)
            if (g->index[k] == i) return g->name;
    return "face";
}

void lmk_mirror_partners(const float *L, int flip[LMK_COUNT])
{
    double cx = 0;
    for (int i = 0; i < 468; i++) cx += L[3 * i];
    cx /= 468;
    for (int i = 0; i < LMK_COUNT; i++) {
        int lo = i < 468 ? 0 : 468, hi = i < 468 ? 468 : LMK_COUNT;
        double mx = 2 * cx - L[3 * i], best = 1e30;
        for (int j = lo; j < hi; j++) {
            double dx = L[3 * j] - mx, dy = L[3 * j + 1] - L[3 * i + 1], dz = L[3 * j + 2] - L[3 * i + 2];
            double d = dx * dx + dy * dy + dz * dz;
            if (d < best) { best = d; flip[i] = j; }
        }
    }
}
