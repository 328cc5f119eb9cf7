/* rt_sky: an analytic daylight sky (Preetham, Shirley & Smits 1999, "A Practical Analytic Model
 * for Daylight") with a ground, as a lat-long image for rt_env_new_image, and the sun as a
 * distant disc light (rt.h RT_LIGHT_DISTANT). Generic: no head or recipe knowledge.
 *
 * Conventions: the lat-long layout of rt.h (row 0 = zenith, +y up; map azimuth phi = 2 pi
 * (s - 0.5), direction (sin phi sin theta, cos theta, -cos phi sin theta)). The sun's azimuth
 * is that phi: 0 = -z (the map centre), 90 = +x; elevation above the horizon (y = 0).
 * Units: luminance in kcd/m^2 (Y = 1 is 1000 cd/m^2, Preetham's unit for the zenith) times
 * params.scale, colour as scene-linear Rec.709 (CIE xyY of the model -> XYZ -> Rec.709, negative
 * channels clipped).
 *
 * The model: Perez' distribution Y(theta, gamma) = Yz F(theta, gamma) / F(0, theta_s) with
 * F = (1 + A e^(B / cos theta)) (1 + C e^(D gamma) + E cos^2 gamma), for Y and the chromaticities
 * x, y, coefficients linear in turbidity; the zenith values Yz, xz, yz from the paper's fits
 * (Appendix A.2). cos theta is clamped to >= 0.01 near the horizon (the formula's B / cos term).
 * Below the horizon: a Lambertian ground of albedo ground_albedo under the sky and sun,
 * radiance albedo (E_sky + E_sun sin(elevation)) / pi (no shadowing, no haze).
 * The sun (approximate): extraterrestrial illuminance 127.5 klux (white, luminance 1 per unit),
 * attenuated per channel at 680, 550, 440 nm by Rayleigh and Angstrom aerosol transmittance
 * (Preetham Appendix A.1: tau_r = exp(-0.008735 lambda^-4.08 m), tau_a = exp(-beta lambda^-1.3 m),
 * beta = 0.04608 T - 0.04586, relative optical mass m after Kasten); ozone, water vapour and
 * the sun's limb darkening are left out. */
#ifndef RT_SKY_H
#define RT_SKY_H

#include "sp_err.h"

typedef struct rt_sky_params {
    float sun_elevation_deg; /* above the horizon, [-90, 90]; <= 0: no sun light, a dusk sky */
    float sun_azimuth_deg;   /* map azimuth (0 = -z, 90 = +x) */
    float turbidity;         /* haze, clamped to [1.7, 10] (the fits' range: 2 clear .. 10 hazy) */
    float ground_albedo;     /* [0, 1] */
    float scale;             /* multiplies every radiance (1: kcd/m^2) */
} rt_sky_params;

/* The angular radius of the sun disc (degrees). */
#define RT_SKY_SUN_HALF_ANGLE_DEG 0.2665f

/* Unit direction towards the sun (map frame). */
void rt_sky_sun_dir(const rt_sky_params *p, float dir[3]);

/* Preetham's zenith luminance (kcd/m^2) for turbidity T and the sun's zenith angle theta_s. */
double rt_sky_zenith_luminance(double T, double theta_s);

/* The model's CIE xyY (Y in kcd/m^2, unscaled) for a view at zenith angle theta (< pi/2) and
 * angle gamma to the sun, sun at zenith angle theta_s. */
void rt_sky_preetham_xyY(double T, double theta_s, double theta, double gamma, double xyY[3]);

/* The sun's irradiance on a surface facing it (Rec.709, times scale); 0 when it is set. */
void rt_sky_sun_irradiance(const rt_sky_params *p, float rgb[3]);

/* Fills rgb (3 w h floats, caller-owned) with the sky above the horizon and the ground below,
 * without the sun disc (add it as an RT_LIGHT_DISTANT of rt_sky_sun_irradiance). Returns 0,
 * or -1 and fills err on bad arguments. */
int rt_sky_image(const rt_sky_params *p, int w, int h, float *rgb, sp_err *err);

#endif
