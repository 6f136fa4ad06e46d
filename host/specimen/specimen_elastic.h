/* specimen_elastic.h - the linear-elastic, brittle dumb-bell: the simplest specimen.
 *
 * F = k u with k = 1 / dumbbell_compliance(geometry, E) until the neck stress
 * F / neck area reaches the strength; then it is broken for good and carries
 * nothing (F = 0, stiffness 0). Compression (u < 0) is elastic too and never
 * breaks it. Fast and exactly known, it is the reference the plant's tests and
 * the firmware's result tests are checked against. */
#ifndef SPECIMEN_ELASTIC_H
#define SPECIMEN_ELASTIC_H

#include <stddef.h>                 /* size_t */
#include "dem_core/dumbbell.h"      /* dumbbell_t */
#include "specimen.h"               /* specimen_t */

/* A new elastic specimen (free it with s->ops->destroy(s)), or NULL with a
 * message in err when the geometry is impossible (dumbbell_check), the modulus
 * or the strength is not a positive finite number, or memory runs out. */
specimen_t *specimen_elastic_create(const dumbbell_t *g, double modulus_pa, double strength_pa,
                                    char *err, size_t err_len);

#endif /* SPECIMEN_ELASTIC_H */
