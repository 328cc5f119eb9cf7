/* test_cct: colour temperature -> chromaticity and linear Rec.709 (base/sp_cct.h).
 * Reference chromaticities of the Planckian locus: CIE illuminant A (2856 K: x 0.4476,
 * y 0.4074) and the 6500 K black body (x 0.3135, y 0.3236), CIE 15:2004 tables. */
#include <math.h>
#include <stdio.h>

#include "sp_cct.h"
#include "sp_test.h"

static float lum(const float c[3]) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

int main(void)
{
    double x, y;
    sp_cct_xy(2856, &x, &y);
    CHECK(fabs(x - 0.4476) < 0.002 && fabs(y - 0.4074) < 0.002, "2856 K: xy %.4f %.4f", x, y);
    sp_cct_xy(6500, &x, &y);
    CHECK(fabs(x - 0.3135) < 0.002 && fabs(y - 0.3236) < 0.002, "6500 K: xy %.4f %.4f", x, y);

    float c[3];
    sp_cct_rgb(6500, c);
    for (int k = 0; k < 3; k++) CHECK(fabsf(c[k] - 1.0f) < 0.06f, "6500 K channel %d = %.3f, expected ~1", k, c[k]);
    float prev_rb = INFINITY;
    for (double t = 1000; t <= 30000; t *= 1.25) {
        sp_cct_rgb(t, c);
        CHECK(fabsf(lum(c) - 1.0f) < 1e-4f, "%.0f K: luminance %.5f, expected 1", t, lum(c));
        for (int k = 0; k < 3; k++) CHECK(c[k] >= 0 && isfinite(c[k]), "%.0f K channel %d = %g", t, k, c[k]);
        float rb = c[0] / (c[2] + 1e-6f);
        CHECK(rb <= prev_rb + 1e-6f, "%.0f K: red/blue %.4f should fall with temperature (was %.4f)", t, rb, prev_rb);
        prev_rb = rb;
    }
    sp_cct_rgb(2700, c);
    CHECK(c[0] > c[1] && c[1] > c[2], "2700 K should be warm: %.3f %.3f %.3f", c[0], c[1], c[2]);
    sp_cct_rgb(10000, c);
    CHECK(c[2] > c[1] && c[1] > c[0], "10000 K should be blue: %.3f %.3f %.3f", c[0], c[1], c[2]);
    return sp_test_result();
}
