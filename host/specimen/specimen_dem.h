/* specimen_dem.h - the bonded-particle DEM dumb-bell as the plant's specimen.
 *
 * Wraps dem_core's specimen in host/specimen/specimen.h: each step moves the moving grip
 * to the elongation the plant found and answers the grip force (the mean over
 * the DEM steps of the tick); stiffness() is a fit of the recent curve (the
 * initial elastic estimate before there is one). Presets: "" or "default"
 * (= "fresh", the CLI's `--specimen dem`), "dry", "model1", "model2"
 * (`dem:NAME`). Every DEM parameter is a key of host/common/dem_params.def. */
#ifndef SPECIMEN_DEM_H
#define SPECIMEN_DEM_H

#include <stdbool.h>                    /* bool */
#include <stddef.h>                     /* size_t */
#include <stdint.h>                     /* uint64_t */
#include "dem_core/dem_specimen.h"      /* dem_specimen_t, dem_specimen_stats_t */
#include "dem_core/dumbbell.h"          /* dumbbell_t */
#include "host/common/hparams.h"        /* hparams_t */
#include "specimen.h"                   /* specimen_t */

/* Writes preset's values into the DEM keys of p, except those marked in
 * user_set (indexed by hparam id; NULL: none is). A CLI that applies --set after
 * this, or passes its hp_set here, gets "preset, then the user's keys" exactly.
 * 0, or -1 with a message (unknown preset). */
int specimen_dem_preset_apply(const char *preset, hparams_t *p, const bool *user_set, char *err,
                              size_t err_len);

/* A new DEM specimen from the DEM keys of params with the preset laid under
 * them: each key still at its table default takes the preset's value (so one
 * set by the user to something else wins; a key set to exactly its default is
 * indistinguishable and gets the preset's: use specimen_dem_preset_apply for
 * that). The packing and the bond strengths are drawn from seed. NULL with a
 * message naming what is wrong (bad key, geometry, a packing that cannot
 * reach the porosity, out of memory). */
specimen_t *specimen_dem_create(const char *preset, const dumbbell_t *geometry,
                                const hparams_t *params, uint64_t seed, char *err, size_t err_len);

/* True when s was made by specimen_dem_create. */
bool specimen_is_dem(const specimen_t *s);

/* VTK snapshots (dem_core/dem_vtk.h) into dir every every_s of machine time,
 * from now, and one when the specimen fractures: dem_particles_NNNNNN.vtk and
 * dem_bonds_NNNNNN.vtk, plus .vtk.series files that give ParaView the times.
 * every_s <= 0 or dir NULL: off. 0, or -1 with a message (not a DEM specimen,
 * directory not creatable). A snapshot that cannot be written stops the
 * snapshots; specimen_dem_stats says why. */
int specimen_dem_set_output(specimen_t *s, const char *dir, double every_s, char *err,
                            size_t err_len);

typedef struct {
    dem_specimen_stats_t dem;  /* particles, bonds broken, energies, peak, fracture, ... */
    double realtime_factor;    /* machine seconds per wall second spent stepping */
    double wall_s;             /* wall time spent in step() */
    unsigned snapshots;        /* VTK snapshots written */
    const char *simd;          /* the instruction-set path of the step (dem_simd.h) */
    int threads;               /* and its threads (every core when automatic) */
    bool threads_auto;         /* dem_threads 0: one or all, whichever was faster */
    double threads_share;      /* the share of the steps that ran on all of them */
    char output_error[160];    /* why snapshots stopped; "" when they did not */
} specimen_dem_stats_t;

/* 0, or -1 when s is not a DEM specimen. */
int specimen_dem_stats(const specimen_t *s, specimen_dem_stats_t *st);

/* The core specimen, for its history (force, elongation and broken bonds of
 * every tick) and model; NULL when s is not a DEM specimen. */
const dem_specimen_t *specimen_dem_core(const specimen_t *s);

#endif /* SPECIMEN_DEM_H */
