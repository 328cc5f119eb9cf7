/* rt_sky: the Preetham daylight sky, its ground and the sun (see rt_sky.h for the model, its
 * units and what is approximate). Evaluated in double: the image is built once per sample. */
#include "rt_sky.h"

#include <math.h>
#include <string.h>

#define PI_D 3.14159265358979323846
#define DEG 0.017453292519943295

static double clamp_turbidity(double T) { return T < 1.7 ? 1.7 : (T > 10.0 ? 10.0 : T); }

/* theta_s of a sun elevation, kept in [0, pi/2] for the sky formulas */
static double sun_theta(const rt_sky_params *p)
{
    double e = (double)p->sun_elevation_deg;
    if (e < 0) e = 0;
    if (e > 90) e = 90;
    return (90.0 - e) * DEG;
}

void rt_sky_sun_dir(const rt_sky_params *p, float dir[3])
{
    double e = (double)p->sun_elevation_deg * DEG, a = (double)p->sun_azimuth_deg * DEG;
    dir[0] = (float)(sin(a) * cos(e));
    dir[1] = (float)sin(e);
    dir[2] = (float)(-cos(a) * cos(e));
}

double rt_sky_zenith_luminance(double T, double theta_s)
{
    double chi = (4.0 / 9.0 - T / 120.0) * (PI_D - 2.0 * theta_s);
    double y = (4.0453 * T - 4.9710) * tan(chi) - 0.2155 * T + 2.4192;
    return y > 0 ? y : 0;
}

static double zenith_chroma(const double m[3][4], double T, double ts)
{
    double t2 = ts * ts, t3 = t2 * ts;
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = m[i][0] * t3 + m[i][1] * t2 + m[i][2] * ts + m[i][3];
    return T * T * r[0] + T * r[1] + r[2];
}

static const double XZ[3][4] = {{0.00166, -0.00375, 0.00209, 0.0},
                                {-0.02903, 0.06377, -0.03202, 0.00394},
                                {0.11693, -0.21196, 0.06052, 0.25886}};
static const double YZ[3][4] = {{0.00275, -0.00610, 0.00317, 0.0},
                                {-0.04214, 0.08970, -0.04153, 0.00516},
                                {0.15346, -0.26756, 0.06670, 0.26688}};

static void perez_coeffs(double T, double cY[5], double cx[5], double cy[5])
{
    cY[0] = 0.1787 * T - 1.4630; cY[1] = -0.3554 * T + 0.4275; cY[2] = -0.0227 * T + 5.3251;
    cY[3] = 0.1206 * T - 2.5771; cY[4] = -0.0670 * T + 0.3703;
    cx[0] = -0.0193 * T - 0.2592; cx[1] = -0.0665 * T + 0.0008; cx[2] = -0.0004 * T + 0.2125;
    cx[3] = -0.0641 * T - 0.8989; cx[4] = -0.0033 * T + 0.0452;
    cy[0] = -0.0167 * T - 0.2608; cy[1] = -0.0950 * T + 0.0092; cy[2] = -0.0079 * T + 0.2102;
    cy[3] = -0.0441 * T - 1.6537; cy[4] = -0.0109 * T + 0.0529;
}

static double perez(const double c[5], double theta, double gamma)
{
    double ct = cos(theta);
    if (ct < 0.01) ct = 0.01;
    double cg = cos(gamma);
    return (1.0 + c[0] * exp(c[1] / ct)) * (1.0 + c[2] * exp(c[3] * gamma) + c[4] * cg * cg);
}

void rt_sky_preetham_xyY(double T, double theta_s, double theta, double gamma, double xyY[3])
{
    double cY[5], cx[5], cy[5];
    perez_coeffs(T, cY, cx, cy);
    double Yz = rt_sky_zenith_luminance(T, theta_s);
    double xz = zenith_chroma(XZ, T, theta_s), yz = zenith_chroma(YZ, T, theta_s);
    xyY[0] = xz * perez(cx, theta, gamma) / perez(cx, 0.0, theta_s);
    xyY[1] = yz * perez(cy, theta, gamma) / perez(cy, 0.0, theta_s);
    xyY[2] = Yz * perez(cY, theta, gamma) / perez(cY, 0.0, theta_s);
}

static void xyY_to_rgb(const double xyY[3], double rgb[3])
{
    double x = xyY[0], y = xyY[1] > 1e-6 ? xyY[1] : 1e-6, Y = xyY[2];
    double X = x / y * Y, Z = (1.0 - x - y) / y * Y;
    rgb[0] = 3.2406 * X - 1.5372 * Y - 0.4986 * Z;
    rgb[1] = -0.9689 * X + 1.8758 * Y + 0.0415 * Z;
    rgb[2] = 0.0557 * X - 0.2040 * Y + 1.0570 * Z;
    for (int k = 0; k < 3; k++)
        if (!(rgb[k] > 0)) rgb[k] = 0;
}

void rt_sky_sun_irradiance(const rt_sky_params *p, float rgb[3])
{
    double e = (double)p->sun_elevation_deg;
    if (!(e > 0)) {
        rgb[0] = rgb[1] = rgb[2] = 0;
        return;
    }
    double T = clamp_turbidity((double)p->turbidity);
    double ts_deg = 90.0 - (e > 90 ? 90 : e);
    double m = 1.0 / (cos(ts_deg * DEG) + 0.15 * pow(93.885 - ts_deg, -1.253));
    double beta = 0.04608 * T - 0.04586;
    static const double lam[3] = {0.680, 0.550, 0.440}; /* micrometres */
    for (int k = 0; k < 3; k++) {
        double tr = exp(-0.008735 * pow(lam[k], -4.08) * m);
        double ta = exp(-beta * pow(lam[k], -1.3) * m);
        rgb[k] = (float)(127.5 * tr * ta * (double)p->scale);
    }
}

int rt_sky_image(const rt_sky_params *p, int w, int h, float *rgb, sp_err *err)
{
    if (!p || !rgb || w < 1 || h < 2)
        return sp_err_set(err, "rt_sky_image: need parameters and an image of at least 1x2 (got %dx%d)", w, h);
    if (!isfinite(p->sun_elevation_deg) || !isfinite(p->sun_azimuth_deg) || !isfinite(p->turbidity) ||
        !(p->ground_albedo >= 0 && p->ground_albedo <= 1) || !(p->scale >= 0) || !isfinite(p->scale))
        return sp_err_set(err, "rt_sky_image: bad parameters (elevation %g, azimuth %g, turbidity %g, "
                               "ground albedo %g in [0,1], scale %g >= 0)",
                          (double)p->sun_elevation_deg, (double)p->sun_azimuth_deg, (double)p->turbidity,
                          (double)p->ground_albedo, (double)p->scale);
    double T = clamp_turbidity((double)p->turbidity), ts = sun_theta(p);
    float sd[3];
    rt_sky_sun_dir(p, sd);
    /* the sky's direction to the sun: the clamped elevation (a set sun keeps a horizon glow) */
    double se = (90.0 - ts / DEG) * DEG, sa = (double)p->sun_azimuth_deg * DEG;
    double sun[3] = {sin(sa) * cos(se), sin(se), -cos(sa) * cos(se)};
    double esky[3] = {0, 0, 0};
    for (int j = 0; j < h; j++) {
        double theta = PI_D * (j + 0.5) / h;
        double st = sin(theta), ct = cos(theta);
        for (int i = 0; i < w; i++) {
            float *o = rgb + 3 * ((size_t)j * (size_t)w + (size_t)i);
            if (ct <= 0) { o[0] = o[1] = o[2] = 0; continue; } /* ground: filled below */
            double phi = 2.0 * PI_D * ((i + 0.5) / w - 0.5);
            double d[3] = {sin(phi) * st, ct, -cos(phi) * st};
            double cg = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
            cg = cg > 1 ? 1 : (cg < -1 ? -1 : cg);
            double xyY[3], c[3];
            rt_sky_preetham_xyY(T, ts, theta, acos(cg), xyY);
            xyY_to_rgb(xyY, c);
            double dw = (2.0 * PI_D / w) * (PI_D / h) * st; /* texel solid angle */
            for (int k = 0; k < 3; k++) {
                o[k] = (float)(c[k] * (double)p->scale);
                esky[k] += (double)o[k] * ct * dw;
            }
        }
    }
    float es[3];
    rt_sky_sun_irradiance(p, es);
    double sin_e = sd[1] > 0 ? sd[1] : 0;
    float g[3];
    for (int k = 0; k < 3; k++)
        g[k] = (float)((double)p->ground_albedo * (esky[k] + (double)es[k] * sin_e) / PI_D);
    for (int j = 0; j < h; j++) {
        double ct = cos(PI_D * (j + 0.5) / h);
        if (ct > 0) continue;
        for (int i = 0; i < w; i++) memcpy(rgb + 3 * ((size_t)j * (size_t)w + (size_t)i), g, sizeof g);
    }
    return 0;
}
