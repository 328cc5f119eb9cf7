/* sp_math: small vector and matrix helpers shared by model/, render/ and gen/.
 * Plain structs passed by value; row-major 3x3 matrices (m[r][c]). */
#ifndef SP_MATH_H
#define SP_MATH_H

#include <math.h>

#define SP_PI 3.14159265358979323846f
#define SP_DEG2RAD (SP_PI / 180.0f)

typedef struct sp_v3 { float x, y, z; } sp_v3;
typedef struct sp_m3 { float m[3][3]; } sp_m3;

static inline sp_v3 sp_v3_make(float x, float y, float z) { sp_v3 v = {x, y, z}; return v; }
static inline sp_v3 sp_v3_add(sp_v3 a, sp_v3 b) { return sp_v3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline sp_v3 sp_v3_sub(sp_v3 a, sp_v3 b) { return sp_v3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline sp_v3 sp_v3_scale(sp_v3 a, float s) { return sp_v3_make(a.x * s, a.y * s, a.z * s); }
static inline sp_v3 sp_v3_mul(sp_v3 a, sp_v3 b) { return sp_v3_make(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline float sp_v3_dot(sp_v3 a, sp_v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline sp_v3 sp_v3_cross(sp_v3 a, sp_v3 b)
{
    return sp_v3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float sp_v3_len(sp_v3 a) { return sqrtf(sp_v3_dot(a, a)); }
static inline sp_v3 sp_v3_norm(sp_v3 a)
{
    float l = sp_v3_len(a);
    return l > 0.0f ? sp_v3_scale(a, 1.0f / l) : a;
}

static inline sp_m3 sp_m3_identity(void)
{
    sp_m3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    return r;
}
static inline sp_v3 sp_m3_apply(sp_m3 a, sp_v3 v)
{
    return sp_v3_make(a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z,
                      a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
                      a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z);
}
static inline sp_m3 sp_m3_mul(sp_m3 a, sp_m3 b)
{
    sp_m3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    return r;
}
static inline sp_m3 sp_m3_transpose(sp_m3 a)
{
    sp_m3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r.m[i][j] = a.m[j][i];
    return r;
}
/* Rotations about the x, y, z axes by an angle in radians (right-handed). */
static inline sp_m3 sp_m3_rot_x(float a)
{
    float c = cosf(a), s = sinf(a);
    sp_m3 r = {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    return r;
}
static inline sp_m3 sp_m3_rot_y(float a)
{
    float c = cosf(a), s = sinf(a);
    sp_m3 r = {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    return r;
}
static inline sp_m3 sp_m3_rot_z(float a)
{
    float c = cosf(a), s = sinf(a);
    sp_m3 r = {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
    return r;
}
/* Orthonormal basis (t, b) around unit n (Duff et al. 2017). */
static inline void sp_basis(sp_v3 n, sp_v3 *t, sp_v3 *b)
{
    float sign = copysignf(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float bb = n.x * n.y * a;
    *t = sp_v3_make(1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x);
    *b = sp_v3_make(bb, sign + n.y * n.y * a, -n.y);
}

#endif
