/* Fountain SDK: the film capability.
 *
 * "fountain.film/1": the water a film module holds on its mesh, as a
 * thickness field on the same texels as the wet map ("fountain.wetmap/1"):
 * res x res texels per triangle, texel (a, b) of triangle t at index
 * (t * res + b) * res + a, covering barycentric u = (a + 0.5) / res,
 * v = (b + 0.5) / res of P = A + u (B - A) + v (C - A), A B C the
 * triangle's welded vertices in order; texels with u + v > 1 are unused
 * (zero). The field is the module's one thickness field: the same values
 * drive its motion laws and are what outputs surface as the film layer.
 * Pointers stay valid until the next step. */
#ifndef FOUNTAIN_EXT_FILM_H
#define FOUNTAIN_EXT_FILM_H

#include "fountain/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FTN_CAP_FILM "fountain.film/1"

typedef struct ftn_film_field {
    uint32_t struct_size;
    const char *geometry;     /* the scene geometry the film lies on */
    uint32_t triangle_count;
    uint32_t resolution;      /* texels per triangle edge */
    const double *thickness;  /* m, triangle_count * res * res */
    const float *velocity;    /* m/s, world space, 3 per texel (x y z);
                                 the film's mean velocity there, 0 where dry;
                                 NULL after a step the host flagged
                                 FTN_STEP_UNREAD (none worked out) */
    double density;           /* kg/m^3 of the film's water */
} ftn_film_field;

typedef struct ftn_film_api {
    uint32_t struct_size;
    ftn_status (*get)(void *instance, ftn_film_field *out);
} ftn_film_api;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* FOUNTAIN_EXT_FILM_H */
