/* jobs.h - a plan's specimens as jobs: each an independent, deterministic
 * `tensile run` with its own seed, keys and directory (docs/series.md).
 *
 * Specimen k (0, 1, ... in the design's order, replicates innermost) is
 * packed from seed + k and runs in DIR/specimens/sNNNN. Its material scatters
 * from specimen to specimen: the stiffnesses (kn and ks together, or the
 * elastic specimen's modulus) and the bond strengths (or the elastic
 * strength) are each multiplied by 1 + cv z, z a standard normal drawn from
 * the specimen's seed and truncated at +/-3. */
#ifndef JOBS_H
#define JOBS_H

#include <stddef.h>  /* size_t */
#include <stdint.h>  /* uint64_t */
#include "plan.h"    /* plan_t */

#define JOB_MAX_ARGS (16 + 2 * (PLAN_MAX_SETS + PLAN_MAX_FACTORS * PLAN_MAX_LEVEL_SETS + 4))

typedef struct {
    size_t index;                 /* k */
    size_t group;                 /* the design's group */
    int level[PLAN_MAX_FACTORS];  /* the group's level of every factor */
    int replicate;                /* 0 .. replicates-1 */
    uint64_t seed;
    char dir[32];                 /* "specimens/s0001", relative to the series directory */
    char specimen[PLAN_VALUE_MAX];
    double modulus_factor, strength_factor; /* the drawn scatter (1 without) */
    int argc;                     /* the `tensile` arguments: run --out ... */
    char *argv[JOB_MAX_ARGS + 1]; /* NULL-terminated; argv[0] is "run" */
    char buf[16384];              /* the arguments' text */
} series_job_t;

/* Every job of plan p into a new array (*jobs, *n), the --out of each
 * series_dir/dir. 0, or -1 with a message (a material file that cannot be
 * read, out of memory). */
int jobs_make(const plan_t *p, const char *series_dir, series_job_t **jobs, size_t *n, char *err, size_t err_len);

/* The group's name, its levels joined by '/' ("fresh/SD9"), "all" without factors. */
void jobs_group_name(const plan_t *p, const int *level, char *buf, size_t n);

#endif /* JOBS_H */
