/* fuzz_plan.c - the series plan reader (host/series/plan.c) on any bytes.
 *
 * The input is a plan file's content, through a memfd (no disk). A refused
 * plan says why; a taken one is within the reader's own bounds (factors,
 * levels, sets, responses, replicates at least 1), its design makes at least
 * one group, and every group's level of every factor is one of its levels. */
#define _GNU_SOURCE /* memfd_create, for fuzz_file.h: before the first header */
#include <stdint.h>          /* uint8_t */
#include <stdio.h>           /* snprintf */
#include <stdlib.h>          /* abort */
#include <unistd.h>          /* close */
#include "fuzz/fuzz_file.h"    /* fuzz_as_file */
#include "host/series/plan.h" /* plan_load, plan_groups, plan_group_levels */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static plan_t plan;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64], err[512] = "";
    int fd = fuzz_as_file(data, size, path, sizeof path);
    if (fd < 0)
        return 0;
    int rc = plan_load(&plan, path, err, sizeof err);
    close(fd);
    if (rc != 0) {
        if (err[0] == '\0')
            abort(); /* refused: says why */
        return 0;
    }
    if (plan.factors < 0 || plan.factors > PLAN_MAX_FACTORS || plan.sets < 0 || plan.sets > PLAN_MAX_SETS ||
        plan.responses < 0 || plan.responses > PLAN_MAX_RESPONSES || plan.replicates < 1)
        abort();
    size_t groups = plan_groups(&plan);
    if (groups == 0)
        abort();
    int level[PLAN_MAX_FACTORS];
    for (size_t g = 0; g < groups && g < 4096; g++) {
        plan_group_levels(&plan, g, level);
        for (int f = 0; f < plan.factors; f++)
            if (level[f] < 0 || level[f] >= plan.factor[f].levels)
                abort();
    }
    return 0;
}
