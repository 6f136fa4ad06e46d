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
 * slab owns the free spheres from its first block's lo to the next slab's,
 * and the members of the groups whose first bond is in it (the spheres are
 * numbered along the specimen, so a grip's members go to the slab beside
 * them); it alone adds to them (one thread runs a slab's blocks in order);
 * a share for a sphere of another slab is spilled. A slab several times as long as the
 * reach of a bond along the sphere order keeps the spills few in any model
 * (53 000 finer spheres: 72 % of the bonds reach beyond a one-block owner,
 * 8 % beyond their 15-block slab). The slab size
 * is the model's, not the thread count's: so are the sums. */
#define DEM_SLABS 16
_Static_assert(DEM_SLABS <= 32, "a thread's slabs are a 32-bit mask");

/* A block of contact bonds [q * DEM_BOND_BLOCK, ...) and what its last pass
 * left for the serial end of the step. What the pass writes starts a cache
 * line of its own: the threads read the other blocks' first line each step. */
typedef struct {
    uint32_t lo;              /* its first (least) i when the bonds were ordered */
    uint32_t *spill_p;        /* sphere of each spill */
    double *spill_v;          /* each a force record (DEM_F_STRIDE): fx fy fz 0 tx ty tz 0 */
    _Alignas(64) size_t nspill; /* shares of spheres it does not own, in its order */
    uint32_t spill_lo, spill_hi; /* the least and one past the greatest sphere of those */
    size_t nbrk;              /* its bonds at a strength, ascending */
    double strain[16];        /* its strain energy lane sums: u^2 by lane, then fs^2 */
    uint32_t brk_idx[DEM_BOND_BLOCK];
    uint8_t brk_mode[DEM_BOND_BLOCK];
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

/* What one thread of a step tells the others, a cache line of its own. */
typedef struct {
    _Alignas(64) double vmax2; /* the largest speed squared of its kick-drift */
    size_t touching;          /* contacts in touch in its share of the lists */
    uint32_t spill_out;       /* its slabs (bit s) with a block that spilled beyond its share */
    bool broke;               /* a bond of its blocks at its strength */
} dem_thread_slot_t;

/* The automatic thread count (config threads 0): per-step wall time on one
 * thread [0] and on threads_max [1], over windows of steps. */
typedef struct {
    bool on, trying;
    double cost_s[2];
    double win_s;
    uint64_t win_steps, use_steps;
    uint64_t steps_on[2];
} dem_thread_adapt_t;

/* What a step writes of a group, on the thread that owns its members: lines
 * of its own, so that no two threads write one line. */
typedef struct {
    _Alignas(64) double gu[3]; /* displacement since the start */
    double gf[3];             /* the members' reaction at the last step's end */
    double gf_sum[3];         /* gf summed since the last dem_group_force_reset */
} dem_group_state_t;

struct dem {
    dem_config_t cfg;
    size_t n, nfree;          /* free particles are [0, nfree), groups follow */
    size_t gstart[DEM_MAX_GROUPS + 1];
    /* particles, internal order */
    double *x, *y, *z;
    double *vx, *vy, *vz;     /* velocity at the half step */
    double *wx, *wy, *wz;     /* spin at the half step */
    double *f;                /* force and torque of the last step (DEM_F_STRIDE a sphere) */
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
    double gv[DEM_MAX_GROUPS][3], gw[DEM_MAX_GROUPS][3]; /* as the caller set them */
    dem_group_state_t grp[DEM_MAX_GROUPS];
    /* pairs */
    dem_pairs_t bonds, broken, nbr, nbr_spare;
    size_t bonds_made, broken_tension, broken_shear;
    uint32_t *adj_start, *adj; /* every pair ever bonded (CSR), kept out of nbr */
    /* neighbour list */
    dem_grid_t grid;
    double skin_m;            /* skin */
    double r_max;
    double dt, dt_crit1;      /* step; critical step at mass scale 1 */
    dem_bond_block_t *blocks; /* the contact bonds' blocks (bonds only ever get fewer) */
    size_t nblocks;
    size_t slab_blocks;       /* blocks per slab (DEM_SLABS) */
    size_t member_slab[DEM_MAX_GROUPS]; /* the slab that owns each group's members */
    double *scratch;          /* bond pass outputs: a record a bond (DEM_OUT_STRIDE), a block a thread */
    double *ps;               /* vector bond pass: each sphere's x y z vx vy vz wx wy as one line */
    dem_simd_t path;          /* the instruction set of the hot passes (dem_simd.h) */
    int threads;              /* threads of the next steps (1 or threads_max) */
    int threads_max;          /* the configured count, or every core */
    dem_thread_adapt_t adapt; /* the automatic thread count's measurements */
    dem_thread_slot_t *tslot; /* one per thread of threads_max */
    /* What one thread writes every step (the others read it after a barrier
     * at most): after everything the threads read each step, from a cache
     * line of its own. */
    _Alignas(64) double time;
    uint64_t steps;
    double travel_m;          /* bound on any particle's travel since the list's build */
    uint64_t rebuilds;
    size_t contacts;          /* unbonded pairs in touch, last step */
    uint64_t gf_steps;        /* steps summed in the groups' gf_sum */
    double strain_next_j;     /* strain energy found by the last force pass that was asked */
    double strain_bonds2;     /* the parallel bonds' twice strain energy, of that pass */
    dem_energy_t energy;
    double gv_last[DEM_MAX_GROUPS][3], gw_last[DEM_MAX_GROUPS][3]; /* of the last drift */
    /* scratch for breaks found in one step */
    uint32_t *brk_idx;
    uint8_t *brk_mode;
    size_t nbrk, brk_cap;
};

/* The spheres a thread (or a slab) owns: the free ones [lo, lo + span) and the
 * members of the groups in the mask (bit g: group g). */
typedef struct dem_share {
    uint32_t lo, span;
    unsigned groups;
} dem_share_t;

/* The record of sphere i in ps: DEM_PS_STRIDE doubles from DEM_PS_STRIDE * i
 * (wz stays in its array: eight doubles are one cache line). */
#define DEM_PS_STRIDE 8

/* Sphere i's force and torque: one 64-byte record from DEM_F_STRIDE * i,
 * fx fy fz 0 tx ty tz 0, so that the scatter adds a bond's share to a sphere
 * as two four-lane vectors instead of six scalars (the zero lanes stay zero:
 * they only ever get 0 added). */
#define DEM_F_STRIDE 8
enum { DEM_F = 0, DEM_T = 4 }; /* the force's and the torque's offset in a record */

static inline double *dem_force_rec(const dem_t *d, size_t i)
{
    return d->f + DEM_F_STRIDE * i;
}

static inline void dem_force_clear(dem_t *d, size_t i)
{
    double *r = dem_force_rec(d, i);
    for (int c = 0; c < DEM_F_STRIDE; c++)
        r[c] = 0.0;
}

/* The contact bonds' pass 1 leaves each bond's result as one record of
 * DEM_OUT_STRIDE doubles: Fx Fy Fz ai qx qy qz aj (F the force on i, q = n x
 * Fs, ai and aj the lever arms), read by the scatter as two vectors. */
#define DEM_OUT_STRIDE 8

/* Group member i where its group has taken it, moving with velocity v and
 * spin w. */
static inline void dem_member_follow(dem_t *d, size_t i, const double v[3], const double w[3])
{
    const int g = d->group[i];
    const size_t m = i - d->nfree;
    d->x[i] = d->x0[m] + d->grp[g].gu[0];
    d->y[i] = d->y0[m] + d->grp[g].gu[1];
    d->z[i] = d->z0[m] + d->grp[g].gu[2];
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

/* dem_integrate.c: kick (with the forces of the last step) and drift of the
 * free spheres a share owns, its groups moved and their members in touch
 * following them. Returns the largest speed squared, groups included (for the
 * list's travel bound). With energy, each sphere's kinetic term goes to
 * d->ke_term. dem_integrate_finish, on one thread once every share is done:
 * with energy, the kinetic energy to d->energy; the groups' motion of the
 * drift kept (gv_last). */
double dem_integrate(dem_t *d, const dem_share_t *own, bool energy);
void dem_integrate_finish(dem_t *d, bool energy);

/* dem_threads.c: the automatic thread count told that nsteps took seconds
 * (it may change d->threads); the clock it is measured with. */
void dem_threads_adapt(dem_t *d, long nsteps, double seconds);
double dem_wall_s(void);

/* dem_force.c: the force pass of a step, in the phases of dem_step: threads
 * apart, then, once every thread's first phase is done, each adding what its
 * spheres are owed.
 * - dem_force_bonds_contact: thread t of nt runs its share of the contact
 *   bonds' blocks (its slabs' members cleared first); with strain, each block
 *   sums its bonds' twice elastic energy by lane.
 * - dem_force_bonds_gather: the spills to the spheres of thread t's share,
 *   in block order (of the other threads' blocks, only those that spilled
 *   beyond their own thread's share).
 * - dem_force_bonds_broke: whether any block of the nt threads found a bond
 *   at its strength.
 * - dem_force_bonds_finish (one thread, after every block): the breaks to
 *   d->brk_idx in block order; the strain energy's sum (0 without strain).
 * - dem_force_bonds_parallel: the parallel bonds, on one thread, straight into
 *   f/t; with strain2, their twice energy added to *strain2.
 * - dem_force_contacts: the contacts [k0, k1) of a list, each left in its
 *   pair; how many touch. dem_force_contacts_add: those the spheres of own
 *   are owed, in list order. dem_force_contacts_strain: e plus the twice
 *   energy of every compressed contact, in list order. */
void dem_force_bonds_contact(dem_t *d, int t, int nt, bool strain);
void dem_force_bonds_gather(dem_t *d, int t, int nt, const dem_share_t *own);
bool dem_force_bonds_broke(const dem_t *d, int nt);
double dem_force_bonds_finish(dem_t *d, int nt, bool strain);
void dem_force_bonds_parallel(dem_t *d, double *strain2);
size_t dem_force_contacts(dem_t *d, dem_pairs_t *p, size_t k0, size_t k1);
void dem_force_contacts_add(dem_t *d, const dem_pairs_t *p, const dem_share_t *own);
double dem_force_contacts_strain(const dem_pairs_t *p, double e);
/* The elastic energy of every bond and contact at the present positions, in a
 * pass of its own. */
double dem_force_strain_energy(const dem_t *d);
/* The contact bonds' blocks, and the bonds, sorted by i, ordered for the bond
 * pass: within each block, i's runs grouped by their length (each bond keeps
 * its fields). 0, or -1 when out of memory. */
int dem_force_blocks_make(dem_t *d);
void dem_force_blocks_free(dem_t *d);
static inline bool dem_share_owns(const dem_t *d, const dem_share_t *s, uint32_t p)
{
    return p - s->lo < s->span || (p >= d->nfree && (s->groups >> d->group[p] & 1U));
}
/* The spheres thread t of n integrates and sums the spills of: those its
 * share of the bond blocks owns. */
dem_share_t dem_force_thread_share(const dem_t *d, int t, int n);
/* The group members in touch of the groups in the mask: their force and
 * torque sums set to zero. */
void dem_force_clear_members(dem_t *d, unsigned groups);
/* The vector bond pass's records of spheres [i0, i1) from their arrays (none
 * where the scalar pass runs). */
void dem_force_records(dem_t *d, size_t i0, size_t i1);

#endif /* DEM_INTERNAL_H */
