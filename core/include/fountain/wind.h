/* The scene's wind: a steady velocity plus gusts, the same field for the
 * host and every module. Gusts are a sum of FTN_WIND_MODES travelling
 * plane waves whose directions, wave vectors, frequencies and phases are
 * drawn once from the seed (counter-based, random.h), so the field is a
 * pure function of (seed, position, time): deterministic for any thread
 * count and any order of evaluation. Each mode's velocity is
 * perpendicular to its wave vector, so the gust field is divergence-free;
 * its RMS speed is the gust amplitude, its wavelength the gust scale, its
 * mean period the gust period. C99, header only. */
#ifndef FOUNTAIN_WIND_H
#define FOUNTAIN_WIND_H

#include <fountain/plugin.h>
#include <fountain/random.h>

#include <math.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FTN_WIND_MODES 4

typedef struct ftn_wind_field {
    double velocity[3];
    double k[FTN_WIND_MODES][3];   /* wave vectors, 1/m */
    double e[FTN_WIND_MODES][3];   /* mode velocities (amplitude included), m/s */
    double omega[FTN_WIND_MODES];  /* angular frequencies, 1/s */
    double phase[FTN_WIND_MODES];
    int gusty;
} ftn_wind_field;

/* Whether the wind is anything but still air. */
static inline int ftn_wind_any(const ftn_wind *w) {
    return w->velocity[0] != 0.0 || w->velocity[1] != 0.0 || w->velocity[2] != 0.0 || w->gust_amplitude > 0.0;
}

static inline void ftn_wind_prepare(const ftn_wind *w, uint64_t seed, ftn_wind_field *f) {
    const uint64_t stream = 0x57494E44ull; /* "WIND" */
    const double two_pi = 6.283185307179586;
    int m, a;
    for (a = 0; a < 3; ++a) f->velocity[a] = w->velocity[a];
    f->gusty = w->gust_amplitude > 0.0 && w->gust_scale > 0.0 && w->gust_period > 0.0;
    for (m = 0; m < FTN_WIND_MODES; ++m) {
        /* A uniform direction for k, a uniform direction perpendicular to it for e. */
        double z = 2.0 * ftn_random_uniform(seed, stream, (uint64_t)m, 0, 0) - 1.0;
        double phi = two_pi * ftn_random_uniform(seed, stream, (uint64_t)m, 0, 1);
        double s = sqrt(1.0 - z * z), kn = f->gusty ? two_pi / w->gust_scale : 0.0;
        double kd[3], p[3], q[3], psi, amp, nq;
        kd[0] = s * cos(phi), kd[1] = s * sin(phi), kd[2] = z;
        /* p: any unit vector perpendicular to kd; q = kd x p. */
        if (fabs(kd[2]) < 0.9) p[0] = -kd[1], p[1] = kd[0], p[2] = 0.0;
        else p[0] = 0.0, p[1] = -kd[2], p[2] = kd[1];
        nq = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (a = 0; a < 3; ++a) p[a] /= nq;
        q[0] = kd[1] * p[2] - kd[2] * p[1], q[1] = kd[2] * p[0] - kd[0] * p[2], q[2] = kd[0] * p[1] - kd[1] * p[0];
        psi = two_pi * ftn_random_uniform(seed, stream, (uint64_t)m, 0, 2);
        /* Each mode has mean square |e|^2 / 2: the sum has the amplitude's square. */
        amp = f->gusty ? w->gust_amplitude * sqrt(2.0 / FTN_WIND_MODES) : 0.0;
        for (a = 0; a < 3; ++a) {
            f->k[m][a] = kn * kd[a];
            f->e[m][a] = amp * (cos(psi) * p[a] + sin(psi) * q[a]);
        }
        /* Frequencies uniform over [0.5, 1.5) times 2 pi / gust_period. */
        f->omega[m] = f->gusty ? two_pi / w->gust_period * (0.5 + ftn_random_uniform(seed, stream, (uint64_t)m, 0, 3)) : 0.0;
        f->phase[m] = two_pi * ftn_random_uniform(seed, stream, (uint64_t)m, 0, 4);
    }
}

/* The air's velocity at x and time t. */
static inline void ftn_wind_at(const ftn_wind_field *f, const double x[3], double t, double out[3]) {
    int m;
    out[0] = f->velocity[0], out[1] = f->velocity[1], out[2] = f->velocity[2];
    if (!f->gusty) return;
    for (m = 0; m < FTN_WIND_MODES; ++m) {
        double s = sin(f->k[m][0] * x[0] + f->k[m][1] * x[1] + f->k[m][2] * x[2] - f->omega[m] * t + f->phase[m]);
        out[0] += f->e[m][0] * s, out[1] += f->e[m][1] * s, out[2] += f->e[m][2] * s;
    }
}

#ifdef __cplusplus
}
#endif

#endif /* FOUNTAIN_WIND_H */
