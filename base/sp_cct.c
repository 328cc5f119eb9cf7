/* sp_cct: colour temperature to linear Rec.709; see sp_cct.h. */
#include "sp_cct.h"

void sp_cct_xy(double kelvin, double *x, double *y)
{
    double t = kelvin < 1667.0 ? 1667.0 : kelvin > 25000.0 ? 25000.0 : kelvin;
    double i1 = 1e3 / t, i2 = i1 * i1, i3 = i2 * i1; /* powers of 1000/T */
    double xc = t <= 4000.0 ? -0.2661239 * i3 - 0.2343589 * i2 + 0.8776956 * i1 + 0.179910
                            : -3.0258469 * i3 + 2.1070379 * i2 + 0.2226347 * i1 + 0.240390;
    double x2 = xc * xc, x3 = x2 * xc, yc;
    if (t <= 2222.0)
        yc = -1.1063814 * x3 - 1.34811020 * x2 + 2.18555832 * xc - 0.20219683;
    else if (t <= 4000.0)
        yc = -0.9549476 * x3 - 1.37418593 * x2 + 2.09137015 * xc - 0.16748867;
    else
        yc = 3.0817580 * x3 - 5.87338670 * x2 + 3.75112997 * xc - 0.37001483;
    *x = xc;
    *y = yc;
}

void sp_cct_rgb(double kelvin, float rgb[3])
{
    double x, y;
    sp_cct_xy(kelvin, &x, &y);
    double X = x / y, Y = 1.0, Z = (1.0 - x - y) / y;
    double c[3] = {3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z,
                   -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z,
                   0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z};
    for (int k = 0; k < 3; k++)
        if (c[k] < 0) c[k] = 0;
    double lum = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    for (int k = 0; k < 3; k++) rgb[k] = (float)(c[k] / lum);
}
