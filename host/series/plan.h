/* plan.h - a test series' plan file: factors and levels, replicates, the
 * design, the keys common to every specimen (docs/series.md).
 *
 *     # the paper's experiment
 *     specimen = dem               # the base specimen of every test
 *     replicates = 4               # specimens per group
 *     seed = 1                     # specimen k (0, 1, ...) is packed from seed + k
 *     variability = 0.05           # specimen-to-specimen scatter of the material
 *     set speed_mm_per_min = 5     # a key of `tensile params` for every specimen
 *     factor moisture = fresh dry  # a factor and its levels
 *     level moisture fresh = specimen=dem:fresh
 *     level moisture dry = specimen=dem:dry dem_strength_cov=0.25
 *     factor variety = SD9 SD12    # levels without keys: a factor with no effect
 *
 * One statement a line, '#' to the end of the line a comment. A file is
 * taken whole or not at all: the first bad line (unknown statement or key, a
 * bad value, a level of no factor, a name twice) is "FILE:LINE: what". */
#ifndef PLAN_H
#define PLAN_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint64_t */

#define PLAN_MAX_FACTORS 8
#define PLAN_MAX_LEVELS 16
#define PLAN_MAX_LEVEL_SETS 8
#define PLAN_MAX_SETS 64
#define PLAN_MAX_RESPONSES 8
#define PLAN_NAME_MAX 64
#define PLAN_VALUE_MAX 512

/* KEY=VALUE: a key of `tensile params`, or "specimen" in a level. */
typedef struct {
    char key[PLAN_NAME_MAX];
    char value[PLAN_VALUE_MAX];
} plan_kv_t;

typedef struct {
    char name[PLAN_NAME_MAX];
    int levels;
    char level[PLAN_MAX_LEVELS][PLAN_NAME_MAX];
    plan_kv_t set[PLAN_MAX_LEVELS][PLAN_MAX_LEVEL_SETS];
    int sets[PLAN_MAX_LEVELS];
    int level_line[PLAN_MAX_LEVELS]; /* the line of its `level` statement, 0 if none */
    int line;                        /* the line of the factor */
} plan_factor_t;

typedef enum {
    PLAN_DESIGN_FULL, /* every combination of the levels */
    PLAN_DESIGN_L4,   /* orthogonal array L4(2^3): up to 3 factors of 2 levels, 4 groups */
    PLAN_DESIGN_L9,   /* L9(3^4), the paper's kind: up to 4 factors of 3 levels, 9 groups */
} plan_design_t;

typedef struct {
    char path[1024];
    char specimen[PLAN_VALUE_MAX]; /* default "dem" */
    int replicates;                /* default 1 */
    uint64_t seed;                 /* default 1 */
    double var_modulus, var_strength; /* coefficients of variation, default 0 */
    double max_time_s;             /* default 600 */
    plan_design_t design;
    plan_kv_t set[PLAN_MAX_SETS];
    int sets;
    plan_factor_t factor[PLAN_MAX_FACTORS];
    int factors;
    char response[PLAN_MAX_RESPONSES][PLAN_NAME_MAX]; /* results.csv names; default tensile_strength modulus */
    int responses;
} plan_t;

/* Read and check the plan file path into p. 0, or -1 with "FILE:LINE: what"
 * (or "FILE: what") in err. */
int plan_load(plan_t *p, const char *path, char *err, size_t err_len);

/* The number of groups the design makes of the factors, and group g's level
 * of every factor (level[f]). */
size_t plan_groups(const plan_t *p);
void plan_group_levels(const plan_t *p, size_t g, int *level);
const char *plan_design_name(plan_design_t d);

#endif /* PLAN_H */
