/* dem_internal.h - the model's state, shared by the files of dem_core that work on it. */
#ifndef DEM_INTERNAL_H
#define DEM_INTERNAL_H

#include <stdbool.h>    /* bool */
#include <stddef.h>     /* size_t */
#include <stdint.h>     /* uint32_t, uint64_t */
#include "dem.h"        /* dem_config_t, DEM_MAX_GROUPS */
#include "dem_grid.h"   /* dem_grid_t */
#include "dem_pairs.h"  /* dem_pairs_t */
#include "dem_simd.h"   /* dem_simd_t */

/* Contact bonds go through the force passes in blocks of this many: a block's
 * pass-1 output stays in the first-level cache until pass 2 reads it, and the
 * blocks are the unit of work of the threads. */
#define DEM_BOND_BLOCK 512

/* Consecutive blocks make a slab, at most DEM_SLABS of them in a model: a
 * slab owns the spheres from its first block's lo to the next slab's, and it
 * alone adds to them (one thread runs a slab's blocks in order); a share for
 * a sphere of another slab is spilled. A slab several times as long as the
 * reach of a bond along the sphere order keeps the spills few in any model
 * (53 000 finer spheres: 72 % of the bonds reach beyond a one-block owner,
 * 8 % beyond their 15-block slab). The slab size
 * is the model's, not the thread count's: so are the sums. */
#define DEM_SLABS 16

/* A block of contact bonds [q * DEM_BOND_BLOCK, ...) and what its last pass
 * left for the serial end of the step. */
typedef struct {
    uint32_t lo;              /* its first (least) i when the bonds were ordered */
    size_t nbrk;              /* its bonds at a strength, ascending */
    uint32_t brk_idx[DEM_BOND_BLOCK];
    uint8_t brk_mode[DEM_BOND_BLOCK];
    size_t nspill;            /* shares of spheres it does not own, in its order */
    uint32_t *spill_p;        /* sphere of each */
    double *spill_v;          /* force x y z, torque x y z of each */
    double strain[16];        /* its strain energy lane sums: u^2 by lane, then fs^2 */
} dem_bond_block_t;

/* The automatic thread count's windows, in steps: it uses the faster count
 * for a while, then tries the other for a short window. A try that loses
 * doubles the wait before the next one (up to ADAPT_USE_MAX), and a try
 * already twice as slow as the faster count ends at once, so that on a busy
 * machine, where the threads crawl, the tries cost little; a try that wins
 * brings the wait back to ADAPT_USE_STEPS, so a change of load is noticed. */
#define ADAPT_USE_STEPS 2000
#define ADAPT_USE_MAX 256000
#define ADAPT_TRY_STEPS 200

/* The automatic thread count (config threads 0): per-step wall time on one
 * thread [0] and on threads_max [1], over windows of steps. */
typedef struct {
    bool on, trying;
    double cost_s[2];
    double win_s;
    uint64_t win_steps, use_steps;
    uint64_t steps_on[2];
} dem_thread_adapt_t;

struct dem {
    dem_config_t cfg;
    size_t n, nfree;          /* free particles are [0, nfree), groups follow */
    size_t gstart[DEM_MAX_GROUPS + 1];
    /* particles, internal order */
    double *x, *y, *z;
    double *vx, *vy, *vz;     /* velocity at the half step */
    double *wx, *wy, *wz;     /* spin at the half step */
    double *fx, *fy, *fz;     /* force of the last step */
    double *tx, *ty, *tz;     /* torque of the last step */
    double *r, *inv_m, *inv_i, *mass_real;
    double *x0, *y0, *z0;     /* group members: position at the start */
    int8_t *group;
    uint32_t *orig, *slot;    /* internal -> caller id, caller id -> internal */
    uint16_t *nbond;          /* intact bonds per particle */
    double *dref_w;           /* damping reference weight per free particle (0: from rest) */
    double *ke_term;          /* scratch: each free particle's kinetic energy term */
    int dref_a, dref_b;       /* its two groups */
    uint8_t *mark;            /* scratch, one per particle */
    /* group members that touch the free ones (moved every step) */
    uint32_t *kin_live;
    size_t nkin_live;
    /* groups */
    double gv[DEM_MAX_GROUPS][3], gw[DEM_MAX_GROUPS][3], gu[DEM_MAX_GROUPS][3];
    double gv_last[DEM_MAX_GROUPS][3], gw_last[DEM_MAX_GROUPS][3]; /* of the last drift */
    double gf[DEM_MAX_GROUPS][3], gf_sum[DEM_MAX_GROUPS][3];
    uint64_t gf_steps;
    /* pairs */
    dem_pairs_t bonds, broken, nbr, nbr_spare;
    size_t bonds_made, broken_tension, broken_shear;
    uint32_t *adj_start, *adj; /* every pair ever bonded (CSR), kept out of nbr */
    /* neighbour list */
    dem_grid_t grid;
    double skin_m, travel_m;  /* skin; bound on any particle's travel since the build */
    double r_max;
    uint64_t rebuilds;
    size_t contacts;          /* unbonded pairs in touch, last step */
    /* time */
    double dt, dt_crit1;      /* step; critical step at mass scale 1 */
    double time;
    uint64_t steps;
    dem_energy_t energy;
    dem_bond_block_t *blocks; /* the contact bonds' blocks (bonds only ever get fewer) */
    size_t nblocks;
    size_t slab_blocks;       /* blocks per slab (DEM_SLABS) */
    double *scratch;          /* bond pass outputs: 8 per bond of a block, one block per thread */
    double *ps;               /* vector bond pass: each sphere's x y z vx vy vz wx wy as one line */
    double strain_next_j;     /* strain energy found by the last force pass that was asked */
    dem_simd_t path;          /* the instruction set of the hot passes (dem_simd.h) */
    int threads;              /* threads of the next steps (1 or threads_max) */
    int threads_max;          /* the configured count, or every core */
    dem_thread_adapt_t adapt; /* the automatic thread count's measurements */
    /* scratch for breaks found in one step */
    uint32_t *brk_idx;
    uint8_t *brk_mode;
    size_t nbrk, brk_cap;
};

/* The record of sphere i in ps: DEM_PS_STRIDE doubles from DEM_PS_STRIDE * i
 * (wz stays in its array: eight doubles are one cache line). */
#define DEM_PS_STRIDE 8

/* Group member i where its group has taken it, moving with velocity v and
 * spin w. */
static inline void dem_member_follow(dem_t *d, size_t i, const double v[3], const double w[3])
{
    const int g = d->group[i];
    const size_t m = i - d->nfree;
    d->x[i] = d->x0[m] + d->gu[g][0];
    d->y[i] = d->y0[m] + d->gu[g][1];
    d->z[i] = d->z0[m] + d->gu[g][2];
    d->vx[i] = v[0];
    d->vy[i] = v[1];
    d->vz[i] = v[2];
    d->wx[i] = w[0];
    d->wy[i] = w[1];
    d->wz[i] = w[2];
}

/* dem_neigh.c: (re)builds the Verlet list of unbonded candidate pairs. */
int dem_neigh_build(dem_t *d);

/* dem_bonds.c: the bonds between every pair closer than the gap, stress free,
 * sorted by (i, j), their strengths drawn from seed; who was ever bonded to
 * whom; the contact bonds' blocks; room for the breaks. 0, or -1 when out of
 * memory. */
int dem_bonds_make(dem_t *d, uint64_t seed);
/* The bonds the last force pass found broken (brk_idx, ascending) moved to the
 * broken list. */
void dem_bonds_retire(dem_t *d);

/* dem_integrate.c: kick (with the forces of the last step) and drift of every
 * free particle, the group members in touch following their groups. Returns
 * the largest speed (for the list's travel bound). With energy, the kinetic
 * energy goes to d->energy. */
double dem_integrate(dem_t *d, bool energy);

/* dem_threads.c: the automatic thread count told that nsteps took seconds
 * (it may change d->threads); the clock it is measured with. */
void dem_threads_adapt(dem_t *d, long nsteps, double seconds);
double dem_wall_s(void);

/* dem_force.c: forces and torques of every pair of a list added into f/t.
 * Where strain2 is not NULL, each pair's twice elastic energy (as
 * dem_force_strain_energy counts it, after this step's breaks) is added to *strain2. */
void dem_force_bonds_contact(dem_t *d, double *strain2);
void dem_force_bonds_parallel(dem_t *d, double *strain2);
void dem_force_contacts(dem_t *d, dem_pairs_t *p, double *strain2);
/* The elastic energy of every bond and contact at the present positions, in a
 * pass of its own. */
double dem_force_strain_energy(const dem_t *d);
/* The contact bonds' blocks, and the bonds, sorted by i, ordered for the bond
 * pass: within each block, i's runs grouped by their length (each bond keeps
 * its fields). 0, or -1 when out of memory. */
int dem_force_blocks_make(dem_t *d);
void dem_force_blocks_free(dem_t *d);
/* The spheres [p0, p1) thread t of n integrates: those its share of the bond
 * blocks owns. */
void dem_force_thread_spheres(const dem_t *d, int t, int n, size_t *p0, size_t *p1);
/* The group members in touch: their force and torque sums set to zero. */
void dem_force_clear_members(dem_t *d);
/* The vector bond pass's records of spheres [i0, i1) from their arrays (none
 * where the scalar pass runs). */
void dem_force_records(dem_t *d, size_t i0, size_t i1);

#endif /* DEM_INTERNAL_H */
