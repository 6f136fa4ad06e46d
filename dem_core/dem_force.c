/* dem_force.c - the force-displacement laws: contact bonds, parallel bonds, contacts.
 *
 * Conventions, for a pair (i, j) with i < j: n is the unit vector from i to j and
 * d the distance; the normal force fn is positive in tension (it pulls i towards
 * j); the shear force fs and the moments are those acting on i, and j gets the
 * opposite. The contact point sits on the axis at lever * d from i, so the arms
 * ai + aj = d; then the moments of every pair about any point cancel exactly.
 *
 * The shear spring is incremental, as in PFC: each step the stored force is
 * carried into the new contact plane (the component along the new normal is
 * dropped) and turned with the pair's mean spin about the normal, then the
 * shear displacement increment of the step (relative velocity of the contact
 * points, tangential part, times dt) adds ks times itself. The normal force is
 * total, kn (d - rest), so it is exactly the gradient of 1/2 kn (d - rest)^2. */
#include <math.h>           /* sqrt, fabs */
#include <stdlib.h>         /* malloc, calloc, free */
#include <string.h>         /* memcpy */
#include "dem_internal.h"   /* struct dem, dem_pairs_t, dem_bond_block_t */
#include "dem_vec.h"        /* vd4, vd8: the portable vector types */

/* Records a bond that broke in this step (dem_bonds_retire takes it after the loop). */
static void note_break(dem_t *d, size_t k, uint8_t mode)
{
    if (d->nbrk < d->brk_cap) {
        d->brk_idx[d->nbrk] = (uint32_t)k;
        d->brk_mode[d->nbrk] = mode;
        d->nbrk++;
    }
}

/* The same for a contact bond, in its block's own list (blocks run on threads). */
static inline void note_block_break(dem_bond_block_t *blk, size_t k, uint8_t mode)
{
    blk->brk_idx[blk->nbrk] = (uint32_t)k;
    blk->brk_mode[blk->nbrk] = mode;
    blk->nbrk++;
}

/* A pair's result for the scatter: the force on i (fn along the normal plus
 * the shear force) and n x Fs, which each side's lever arm makes its torque.
 * PAIR_RESULT into a contact list's output fields; BOND_RESULT into a contact
 * bond's record (DEM_OUT_STRIDE), whose lever arms pass 1 writes beside. */
#define PAIR_RESULT(o, k, fn, nx, ny, nz, fsx, fsy, fsz)                                          \
    do {                                                                                           \
        (o)->ofx[k] = (fn) * (nx) + (fsx);                                                         \
        (o)->ofy[k] = (fn) * (ny) + (fsy);                                                         \
        (o)->ofz[k] = (fn) * (nz) + (fsz);                                                         \
        (o)->oqx[k] = (ny) * (fsz) - (nz) * (fsy);                                                 \
        (o)->oqy[k] = (nz) * (fsx) - (nx) * (fsz);                                                 \
        (o)->oqz[k] = (nx) * (fsy) - (ny) * (fsx);                                                 \
    } while (0)
#define BOND_RESULT(rec, fn, nx, ny, nz, fsx, fsy, fsz)                                            \
    do {                                                                                           \
        double *r_ = (rec);                                                                        \
        r_[0] = (fn) * (nx) + (fsx);                                                               \
        r_[1] = (fn) * (ny) + (fsy);                                                               \
        r_[2] = (fn) * (nz) + (fsz);                                                               \
        r_[4] = (ny) * (fsz) - (nz) * (fsy);                                                       \
        r_[5] = (nz) * (fsx) - (nx) * (fsz);                                                       \
        r_[6] = (nx) * (fsy) - (ny) * (fsx);                                                       \
    } while (0)

/* The unbonded law on a pair's present state: compression only, Coulomb cap. */
static inline void unbonded(double mu, double *fn, double *fsx, double *fsy, double *fsz)
{
    if (*fn >= 0.0) {
        *fn = 0.0;
        *fsx = *fsy = *fsz = 0.0;
        return;
    }
    double cap = -mu * *fn, fs2 = *fsx * *fsx + *fsy * *fsy + *fsz * *fsz;
    if (fs2 > cap * cap) {
        double s = cap / sqrt(fs2);
        *fsx *= s;
        *fsy *= s;
        *fsz *= s;
    }
}

/* Contact bonds in two passes, so that the heavy one has no scatter and no branch:
 *  1. per bond (vectorisable: the two spheres' state gathered): the normal and
 *     the updated shear force, written back, and the pair's force F on i, n x fs
 *     and the two lever arms into the bond's record in scratch; a bond at or
 *     past a strength is only flagged;
 *  2. the flagged bonds get the unbonded law instead (rare, scalar), then every
 *     bond's force and moments are added to its two spheres (the scatter, a
 *     bond at a time, each share two four-lane vectors).
 * The vector and the plain C pass do the same operations in the same order
 * (separate multiplies and adds, correctly rounded sqrt and division), so they
 * give the same bits; test_dem_kernel checks that on every path. */
typedef struct {
    const uint32_t *restrict bi, *restrict bj;
    const double *restrict x, *restrict y, *restrict z;
    const double *restrict vx, *restrict vy, *restrict vz;
    const double *restrict wx, *restrict wy, *restrict wz;
    const double *restrict ps; /* the vector pass's sphere records (DEM_PS_STRIDE) */
    const double *restrict rest, *restrict lever, *restrict sn, *restrict ss;
    double *restrict sx, *restrict sy, *restrict sz;
    double *restrict out; /* bond k's record from DEM_OUT_STRIDE * k */
    /* The strain energy's sums of u^2 (u = dist - rest) and fs^2, bond k in lane
     * k % 8, so that the vector and the C pass add the same terms in the same
     * order; bonds at a strength are left to unbond_flagged. NULL: not wanted. */
    double *restrict su2, *restrict sfs2;
    double kn, ksdt, hdt;
} bond_pass_t;

/* Pass 1 for bonds [k0, k1), plain C: the reference. */
static void bond_pass_c(dem_bond_block_t *blk, const bond_pass_t *a, size_t k0, size_t k1)
{
    for (size_t k = k0; k < k1; k++) {
        const uint32_t i = a->bi[k], j = a->bj[k];
        const double ex = a->x[j] - a->x[i], ey = a->y[j] - a->y[i], ez = a->z[j] - a->z[i];
        const double dist = sqrt(ex * ex + ey * ey + ez * ez), inv = 1.0 / dist;
        const double nx = ex * inv, ny = ey * inv, nz = ez * inv;
        const double ai = a->lever[k] * dist, aj = dist - ai;
        const double u = dist - a->rest[k], fn = a->kn * u;
        /* Velocity of j's contact point relative to i's: dv - (ai wi + aj wj) x n. */
        const double px = ai * a->wx[i] + aj * a->wx[j], py = ai * a->wy[i] + aj * a->wy[j],
                     pz = ai * a->wz[i] + aj * a->wz[j];
        const double vrx = (a->vx[j] - a->vx[i]) - (py * nz - pz * ny);
        const double vry = (a->vy[j] - a->vy[i]) - (pz * nx - px * nz);
        const double vrz = (a->vz[j] - a->vz[i]) - (px * ny - py * nx);
        const double vn = vrx * nx + vry * ny + vrz * nz;
        double fsx = a->sx[k], fsy = a->sy[k], fsz = a->sz[k];
        const double fsn = fsx * nx + fsy * ny + fsz * nz;
        fsx = fsx - fsn * nx;
        fsy = fsy - fsn * ny;
        fsz = fsz - fsn * nz;
        const double om = a->hdt * ((a->wx[i] + a->wx[j]) * nx + (a->wy[i] + a->wy[j]) * ny +
                                    (a->wz[i] + a->wz[j]) * nz);
        const double cx = ny * fsz - nz * fsy, cy = nz * fsx - nx * fsz, cz = nx * fsy - ny * fsx;
        fsx = fsx + (om * cx + a->ksdt * (vrx - vn * nx));
        fsy = fsy + (om * cy + a->ksdt * (vry - vn * ny));
        fsz = fsz + (om * cz + a->ksdt * (vrz - vn * nz));
        const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
        if (fn >= a->sn[k] || fs2 >= a->ss[k] * a->ss[k]) {
            note_block_break(blk, k, fn >= a->sn[k] ? 1 : 2);
        } else if (a->su2 != NULL) {
            a->su2[k & 7U] += u * u;
            a->sfs2[k & 7U] += fs2;
        }
        a->sx[k] = fsx;
        a->sy[k] = fsy;
        a->sz[k] = fsz;
        double *rec = a->out + DEM_OUT_STRIDE * k;
        BOND_RESULT(rec, fn, nx, ny, nz, fsx, fsy, fsz);
        rec[3] = ai;
        rec[7] = aj;
    }
}

/* The vector pass reads each sphere's position, velocity and two of its spin
 * components from one cache line (d->ps: x y z vx vy vz wx wy), and wz from
 * its array: eight records loaded and transposed cost far less than the
 * sixteen gathers they replace (the pass was bound by gathers). The kick-drift
 * writes the free spheres' records as it goes, the bond pass those of the
 * group members in touch. */

_Static_assert(DEM_PS_STRIDE == DEM_VEC_RECORD, "the records dem_vec.h loads are the model's");

/* Pass 1 and the record writer at each vector width (dem_bond_vec.inc). */
#define VW 4
#define V vd4
#define VM vm4
#define VN(name) vec4_##name
#define RECORDS_TO_LANES vd4_records_to_lanes
#include "dem_bond_vec.inc"
#undef VW
#undef V
#undef VM
#undef VN
#undef RECORDS_TO_LANES
#define VW 8
#define V vd8
#define VM vm8
#define VN(name) vec8_##name
#define RECORDS_TO_LANES vd8_records_to_lanes
#include "dem_bond_vec.inc"
#undef VW
#undef V
#undef VM
#undef VN
#undef RECORDS_TO_LANES

/* One copy of the vector pass per instruction set, at the width that fits its
 * registers: the same source, compiled for each target (GCC inlines the
 * generic body into the target function and maps the vector types onto that
 * target's registers); two of each, so that the pass without the strain
 * energy has no test in its loop. */
#define VECTOR_PASS(name, width, attrs)                                                            \
    attrs static size_t name(dem_bond_block_t *blk, const bond_pass_t *a, size_t k0, size_t n)     \
    {                                                                                              \
        return a->su2 != NULL ? vec##width##_bond_pass(blk, a, k0, n, true)                        \
                              : vec##width##_bond_pass(blk, a, k0, n, false);                      \
    }                                                                                              \
    attrs static void name##_records(dem_t *d, size_t i0, size_t i1)                               \
    {                                                                                              \
        vec##width##_records(d, i0, i1);                                                           \
    }

#if defined(__x86_64__) && defined(__GNUC__)
VECTOR_PASS(bond_pass_avx2, 4, __attribute__((target("arch=x86-64-v3"))))
VECTOR_PASS(bond_pass_avx512, 8, __attribute__((target("arch=x86-64-v4"))))
#endif
#if defined(__aarch64__)
VECTOR_PASS(bond_pass_neon, 4, ) /* Advanced SIMD is aarch64's baseline */
#endif

typedef size_t (*bond_pass_fn)(dem_bond_block_t *, const bond_pass_t *, size_t, size_t);
typedef void (*records_fn)(dem_t *, size_t, size_t);

/* Each path's vector pass and record writer (none: the scalar pass). */
static const struct {
    bond_pass_fn pass;
    records_fn records;
} vector_paths[DEM_SIMD_PATHS] = {
#if defined(__x86_64__) && defined(__GNUC__)
    [DEM_SIMD_AVX2] = { bond_pass_avx2, bond_pass_avx2_records },
    [DEM_SIMD_AVX512] = { bond_pass_avx512, bond_pass_avx512_records },
#endif
#if defined(__aarch64__)
    [DEM_SIMD_NEON] = { bond_pass_neon, bond_pass_neon_records },
#endif
};

static bond_pass_fn vector_pass(const dem_t *d)
{
    return vector_paths[d->path].pass;
}

static records_fn records_writer(const dem_t *d)
{
    return vector_paths[d->path].records;
}

void dem_force_clear_members(dem_t *d, unsigned groups)
{
    for (size_t q = 0; q < d->nkin_live; q++) {
        const size_t i = d->kin_live[q];
        if (groups >> d->group[i] & 1U)
            dem_force_clear(d, i);
    }
}

void dem_force_records(dem_t *d, size_t i0, size_t i1)
{
    records_fn w = records_writer(d);
    if (w != NULL)
        w(d, i0, i1);
}

/* The flagged bonds of a block get the unbonded law on the same state (a
 * bond at its strength leaves a contact), written over their pass-1 output. */
static void unbond_flagged(const dem_t *d, dem_bond_block_t *blk, const bond_pass_t *a)
{
    const dem_pairs_t *b = &d->bonds;
    for (size_t q = 0; q < blk->nbrk; q++) {
        size_t m = blk->brk_idx[q];
        uint32_t i = b->i[m], j = b->j[m];
        double ex = d->x[j] - d->x[i], ey = d->y[j] - d->y[i], ez = d->z[j] - d->z[i];
        double dist = sqrt(ex * ex + ey * ey + ez * ez);
        double nx = ex / dist, ny = ey / dist, nz = ez / dist;
        double u = dist - b->rest[m], fn = d->cfg.kn_n_per_m * u;
        double fsx = b->fsx[m], fsy = b->fsy[m], fsz = b->fsz[m];
        unbonded(d->cfg.friction, &fn, &fsx, &fsy, &fsz);
        if (a->su2 != NULL && u < 0.0) { /* a contact now: strained only in compression */
            a->su2[m & 7U] += u * u;
            a->sfs2[m & 7U] += fsx * fsx + fsy * fsy + fsz * fsz;
        }
        b->fsx[m] = fsx;
        b->fsy[m] = fsy;
        b->fsz[m] = fsz;
        BOND_RESULT(a->out + DEM_OUT_STRIDE * m, fn, nx, ny, nz, fsx, fsy, fsz);
    }
}

/* Pass 2 asks at each bond whether it starts a new i. Sorted by i, the answers
 * follow the packing: the branch predictor learns their whole pattern for a
 * model of a few thousand spheres (it repeats every step) but not for fifty
 * thousand, which then mispredicts about one run in three. Grouped by run
 * length, the answers repeat with the run's length as period, which it follows
 * at any size (docs/dem.md, "Cost against size"). */
static void order_bonds(dem_t *d)
{
    dem_pairs_t *b = &d->bonds;
    for (size_t k0 = 0; k0 < b->n; k0 += DEM_BOND_BLOCK) {
        const size_t n = b->n - k0 < DEM_BOND_BLOCK ? b->n - k0 : DEM_BOND_BLOCK;
        /* Sorted by i, the block's first i is its least: the block owns the
         * spheres from it to the next block's (the first block from 0). */
        d->blocks[k0 / DEM_BOND_BLOCK].lo = k0 == 0 ? 0 : b->i[k0];
        /* The block's runs of one i (the bonds come sorted by i), then their
         * bonds run by run, shortest runs first, in i order within a length. */
        uint16_t start[DEM_BOND_BLOCK], len[DEM_BOND_BLOCK];
        uint32_t perm[DEM_BOND_BLOCK];
        size_t nruns = 0, longest = 0;
        for (size_t q = 0; q < n;) {
            size_t e = q + 1;
            while (e < n && b->i[k0 + e] == b->i[k0 + q])
                e++;
            start[nruns] = (uint16_t)q;
            len[nruns++] = (uint16_t)(e - q);
            longest = e - q > longest ? e - q : longest;
            q = e;
        }
        size_t w = 0;
        for (size_t l = 1; l <= longest; l++)
            for (size_t r = 0; r < nruns; r++)
                if (len[r] == l)
                    for (size_t q = 0; q < l; q++)
                        perm[w++] = (uint32_t)(start[r] + q);
        double scratch[DEM_BOND_BLOCK];
        dem_pairs_permute(b, k0, n, perm, scratch); /* each bond keeps its fields */
    }
}

int dem_force_blocks_make(dem_t *d)
{
    const size_t nblocks = (d->bonds.n + DEM_BOND_BLOCK - 1) / DEM_BOND_BLOCK;
    d->nblocks = nblocks;
    d->slab_blocks = nblocks > DEM_SLABS ? (nblocks + DEM_SLABS - 1) / DEM_SLABS : 1;
    d->blocks = aligned_alloc(_Alignof(dem_bond_block_t), (nblocks ? nblocks : 1) * sizeof *d->blocks);
    if (d->blocks == NULL)
        return -1;
    memset(d->blocks, 0, (nblocks ? nblocks : 1) * sizeof *d->blocks);
    for (size_t q = 0; q < nblocks; q++) {
        /* At most one spill per bond's j and one per run of i; each a force
         * record's shape. */
        const size_t most = 2 * DEM_BOND_BLOCK;
        d->blocks[q].spill_p = malloc(most * sizeof *d->blocks[q].spill_p);
        d->blocks[q].spill_v = aligned_alloc(32, most * DEM_F_STRIDE * sizeof(double));
        if (d->blocks[q].spill_p == NULL || d->blocks[q].spill_v == NULL)
            return -1;
    }
    order_bonds(d);
    /* Each group's members to the slab of its first bond (the last slab where
     * it has none): a grip's to the slab of the spheres beside it. */
    const size_t slabs = (nblocks + d->slab_blocks - 1) / d->slab_blocks;
    for (int g = 0; g < DEM_MAX_GROUPS; g++)
        d->member_slab[g] = slabs > 0 ? slabs - 1 : 0;
    for (size_t k = d->bonds.n; k-- > 0;) {
        const uint32_t i = d->bonds.i[k], j = d->bonds.j[k];
        if (j >= d->nfree)
            d->member_slab[d->group[j]] = k / DEM_BOND_BLOCK / d->slab_blocks;
        if (i >= d->nfree)
            d->member_slab[d->group[i]] = k / DEM_BOND_BLOCK / d->slab_blocks;
    }
    return 0;
}

void dem_force_blocks_free(dem_t *d)
{
    for (size_t q = 0; q < d->nblocks && d->blocks != NULL; q++) {
        free(d->blocks[q].spill_p);
        free(d->blocks[q].spill_v);
    }
    free(d->blocks);
    d->blocks = NULL;
    d->nblocks = 0;
}

/* Pass 2 of one block: F on i, -F on j; n x fs times each side's lever arm on
 * both. Bonds come in runs of one i (order_bonds), so i's share is
 * summed in registers over its run and stored once (j > i, so no j of the run
 * is this i). A bond moved by a break's swap-remove is a run of its own: any
 * order gives the right sums. A sphere outside the block's own range [lo, hi)
 * gets its share through the block's spill list instead, applied after every
 * block in block order: each sphere then receives its sums in one order, on
 * any number of threads.
 *
 * On AVX2 and AVX-512 every share is two four-lane vectors, the force and the
 * torque with a zero lane each, added to the sphere's record (DEM_F_STRIDE):
 * lane by lane the same adds as six scalars, so the same bits, in about half
 * the instructions. The baseline copy (SSE2, and aarch64's) adds the six
 * scalars: there GCC splits a four-lane vector in halves and keeps the run's
 * sums in memory, and the vector body made the scalar path 10 % slower. */
VEC_INLINE vd4 load4(const double *p)
{
    vd4 v;
    memcpy(&v, p, sizeof v);
    return v;
}

VEC_INLINE void store4(double *p, vd4 v)
{
    memcpy(p, &v, sizeof v);
}

/* (a0, a1, a2, 0): a record half without its fourth lane. A mask rather than
 * a shuffle: two ANDs on SSE2, where GCC builds the shuffle through memory. */
VEC_INLINE vd4 xyz0(vd4 a)
{
    const vm4 keep = { -1, -1, -1, 0 };
    return (vd4)((vm4)a & keep);
}

/* A new entry of the block's spill list for sphere p: where its share goes. */
static inline double *spill_entry(dem_bond_block_t *blk, uint32_t p)
{
    const size_t e = blk->nspill++;
    blk->spill_lo = p < blk->spill_lo ? p : blk->spill_lo;
    blk->spill_hi = p + 1 > blk->spill_hi ? p + 1 : blk->spill_hi;
    blk->spill_p[e] = p;
    return blk->spill_v + DEM_F_STRIDE * e;
}

VEC_INLINE void spill(dem_bond_block_t *blk, uint32_t p, vd4 f, vd4 t)
{
    double *v = spill_entry(blk, p);
    store4(v + DEM_F, f);
    store4(v + DEM_T, t);
}

/* A share added to sphere p's record. */
VEC_INLINE void add_share(double *rec, vd4 f, vd4 t)
{
    store4(rec + DEM_F, load4(rec + DEM_F) + f);
    store4(rec + DEM_T, load4(rec + DEM_T) + t);
}

VEC_INLINE void scatter_body(dem_t *d, dem_bond_block_t *blk, const bond_pass_t *a, size_t k0,
                             size_t k1, const dem_share_t *own)
{
    const dem_pairs_t *b = &d->bonds;
    double *restrict f = d->f;
    const uint32_t lo = own->lo, span = own->span;
    uint32_t cur = b->i[k0];
    const vd4 zero = { 0.0, 0.0, 0.0, 0.0 };
    vd4 sf = zero, st = zero; /* the run's sums on cur */
    for (size_t m = k0; m < k1; m++) {
        const uint32_t i = b->i[m], j = b->j[m];
        if (i != cur) {
            if (dem_share_owns(d, own, cur))
                add_share(f + DEM_F_STRIDE * (size_t)cur, sf, st);
            else
                spill(blk, cur, sf, st);
            sf = st = zero;
            cur = i;
        }
        const double *rec = a->out + DEM_OUT_STRIDE * m; /* Fx Fy Fz ai qx qy qz aj */
        const vd4 r0 = load4(rec), r1 = load4(rec + 4);
        const vd4 F = xyz0(r0), q = xyz0(r1);
        const double ai = r0[3], aj = r1[3];
        sf += F;
        st += ai * q;
        if (j - lo < span || dem_share_owns(d, own, j)) {
            double *fj = f + DEM_F_STRIDE * (size_t)j;
            store4(fj + DEM_F, load4(fj + DEM_F) - F);
            store4(fj + DEM_T, load4(fj + DEM_T) + aj * q);
        } else { /* x - F is x + (-F), to the bit */
            spill(blk, j, -F, aj * q);
        }
    }
    if (k1 > k0) {
        if (dem_share_owns(d, own, cur))
            add_share(f + DEM_F_STRIDE * (size_t)cur, sf, st);
        else
            spill(blk, cur, sf, st);
    }
}

/* The same adds, six scalars a share: the baseline's scatter (its sums in
 * registers, each spill written as scalars: no vector reads what scalars
 * just wrote). */
static inline void spill6(dem_bond_block_t *blk, uint32_t p, double fx, double fy, double fz,
                          double tx, double ty, double tz)
{
    double *v = spill_entry(blk, p);
    v[DEM_F] = fx;
    v[DEM_F + 1] = fy;
    v[DEM_F + 2] = fz;
    v[DEM_F + 3] = 0.0;
    v[DEM_T] = tx;
    v[DEM_T + 1] = ty;
    v[DEM_T + 2] = tz;
    v[DEM_T + 3] = 0.0;
}

static void scatter_plain(dem_t *d, dem_bond_block_t *blk, const bond_pass_t *a, size_t k0,
                          size_t k1, const dem_share_t *own)
{
    const dem_pairs_t *b = &d->bonds;
    double *restrict f = d->f;
    const uint32_t lo = own->lo, span = own->span;
    uint32_t cur = b->i[k0];
    double sfx = 0.0, sfy = 0.0, sfz = 0.0, stx = 0.0, sty = 0.0, stz = 0.0;
#define RUN_END()                                                                                  \
    do {                                                                                           \
        if (dem_share_owns(d, own, cur)) {                                                         \
            double *fc = f + DEM_F_STRIDE * (size_t)cur;                                           \
            fc[DEM_F] += sfx;                                                                      \
            fc[DEM_F + 1] += sfy;                                                                  \
            fc[DEM_F + 2] += sfz;                                                                  \
            fc[DEM_T] += stx;                                                                      \
            fc[DEM_T + 1] += sty;                                                                  \
            fc[DEM_T + 2] += stz;                                                                  \
        } else {                                                                                   \
            spill6(blk, cur, sfx, sfy, sfz, stx, sty, stz);                                        \
        }                                                                                          \
    } while (0)
    for (size_t m = k0; m < k1; m++) {
        const uint32_t i = b->i[m], j = b->j[m];
        if (i != cur) {
            RUN_END();
            sfx = sfy = sfz = stx = sty = stz = 0.0;
            cur = i;
        }
        const double *rec = a->out + DEM_OUT_STRIDE * m; /* Fx Fy Fz ai qx qy qz aj */
        const double Fx = rec[0], Fy = rec[1], Fz = rec[2], ai = rec[3];
        const double qx = rec[4], qy = rec[5], qz = rec[6], aj = rec[7];
        sfx += Fx;
        sfy += Fy;
        sfz += Fz;
        stx += ai * qx;
        sty += ai * qy;
        stz += ai * qz;
        if (j - lo < span || dem_share_owns(d, own, j)) {
            double *fj = f + DEM_F_STRIDE * (size_t)j;
            fj[DEM_F] -= Fx;
            fj[DEM_F + 1] -= Fy;
            fj[DEM_F + 2] -= Fz;
            fj[DEM_T] += aj * qx;
            fj[DEM_T + 1] += aj * qy;
            fj[DEM_T + 2] += aj * qz;
        } else { /* x - F is x + (-F), to the bit */
            spill6(blk, j, -Fx, -Fy, -Fz, aj * qx, aj * qy, aj * qz);
        }
    }
    if (k1 > k0)
        RUN_END();
#undef RUN_END
}

/* The vector scatter compiled for each instruction set with 256-bit
 * registers, as the bond pass. */
typedef void (*scatter_fn)(dem_t *, dem_bond_block_t *, const bond_pass_t *, size_t, size_t,
                           const dem_share_t *);
#define SCATTER(name, attrs)                                                                       \
    attrs static void name(dem_t *d, dem_bond_block_t *blk, const bond_pass_t *a, size_t k0,      \
                           size_t k1, const dem_share_t *own)                                      \
    {                                                                                              \
        scatter_body(d, blk, a, k0, k1, own);                                                      \
    }
#if defined(__x86_64__) && defined(__GNUC__)
SCATTER(scatter_avx2, __attribute__((target("arch=x86-64-v3"))))
SCATTER(scatter_avx512, __attribute__((target("arch=x86-64-v4"))))
#endif

static scatter_fn scatter_of(dem_simd_t path)
{
    static const scatter_fn copies[DEM_SIMD_PATHS] = {
#if defined(__x86_64__) && defined(__GNUC__)
        [DEM_SIMD_AVX2] = scatter_avx2,
        [DEM_SIMD_AVX512] = scatter_avx512,
#endif
    };
    return copies[path] != NULL ? copies[path] : scatter_plain;
}

/* The spills of blocks [q0, q1), in block order, to the spheres of a share:
 * each thread those it owns once every block has run (the order each sphere
 * sees is the block order, whoever adds). */
static void add_spills(dem_t *d, size_t q0, size_t q1, const dem_share_t *own)
{
    double *restrict f = d->f;
    const uint32_t free_hi = own->lo + own->span, nfree = (uint32_t)d->nfree;
    for (size_t q = q0; q < q1; q++) {
        const dem_bond_block_t *blk = &d->blocks[q];
        const bool to_free = blk->spill_lo < free_hi && blk->spill_hi > own->lo;
        const bool to_members = own->groups != 0U && blk->spill_hi > nfree;
        if (!to_free && !to_members)
            continue; /* none of its spills is ours: its list stays in the other core */
        for (size_t e = 0; e < blk->nspill; e++) {
            const uint32_t p = blk->spill_p[e];
            if (!dem_share_owns(d, own, p))
                continue;
            const double *v = blk->spill_v + DEM_F_STRIDE * e;
            add_share(f + DEM_F_STRIDE * (size_t)p, load4(v + DEM_F), load4(v + DEM_T));
        }
    }
}

/* The contact bonds' blocks left after breaks (parallel bonds have none). */
static size_t active_blocks(const dem_t *d)
{
    return d->blocks != NULL ? (d->bonds.n + DEM_BOND_BLOCK - 1) / DEM_BOND_BLOCK : 0;
}

/* What the slabs [s0, s1) own together: the free spheres from the first's lo
 * to the next slab's (the last slab left after breaks: to the last free
 * one), and the members of the groups given to any of them (those of a slab
 * gone with its bonds go to the last). */
static dem_share_t slab_share(const dem_t *d, size_t s0, size_t s1)
{
    const size_t nb = active_blocks(d), sb = d->slab_blocks, slabs = (nb + sb - 1) / sb;
    const uint32_t nfree = (uint32_t)d->nfree;
    uint32_t lo = d->blocks[s0 * sb].lo, hi = s1 < slabs ? d->blocks[s1 * sb].lo : nfree;
    lo = lo < nfree ? lo : nfree;
    hi = hi < nfree ? hi : nfree;
    dem_share_t s = { lo, hi - lo, 0U };
    for (int g = 0; g < DEM_MAX_GROUPS; g++) {
        const size_t m = d->member_slab[g] < slabs ? d->member_slab[g] : slabs - 1;
        if (m >= s0 && m < s1)
            s.groups |= 1U << g;
    }
    return s;
}

/* Both passes of block q, on whichever thread runs it. */
static void bond_block(dem_t *d, size_t q, double *scratch, bond_pass_fn vec, bool strain)
{
    dem_pairs_t *b = &d->bonds;
    dem_bond_block_t *blk = &d->blocks[q];
    const size_t k0 = q * DEM_BOND_BLOCK;
    const size_t k1 = k0 + DEM_BOND_BLOCK < b->n ? k0 + DEM_BOND_BLOCK : b->n;
    double *o = scratch; /* indexed by the bond number: offset so k0 lands at 0 */
    const bond_pass_t a = {
        .bi = b->i, .bj = b->j, .x = d->x, .y = d->y, .z = d->z,
        .vx = d->vx, .vy = d->vy, .vz = d->vz, .wx = d->wx, .wy = d->wy, .wz = d->wz,
        .ps = d->ps, .rest = b->rest, .lever = b->lever, .sn = b->sn, .ss = b->ss,
        .sx = b->fsx, .sy = b->fsy, .sz = b->fsz,
        .out = o - DEM_OUT_STRIDE * k0,
        .su2 = strain ? blk->strain : NULL, .sfs2 = strain ? blk->strain + 8 : NULL,
        .kn = d->cfg.kn_n_per_m, .ksdt = d->cfg.ks_n_per_m * d->dt, .hdt = 0.5 * d->dt,
    };
    blk->nbrk = 0;
    blk->nspill = 0;
    blk->spill_lo = UINT32_MAX;
    blk->spill_hi = 0;
    if (strain)
        for (unsigned l = 0; l < 16; l++)
            blk->strain[l] = 0.0;
    size_t k = k0;
    if (vec != NULL)
        k = vec(blk, &a, k0, k1);
    bond_pass_c(blk, &a, k, k1);
    if (blk->nbrk > 0)
        unbond_flagged(d, blk, &a);
    const dem_share_t own = slab_share(d, q / d->slab_blocks, q / d->slab_blocks + 1);
    scatter_of(d->path)(d, blk, &a, k0, k1, &own);
}


/* The blocks [b0, b1) thread t of n runs: whole slabs, contiguous shares,
 * each starting at the slab boundary nearest to t / n of the blocks (the
 * last slab may be short: shares of slabs alone would be uneven). */
static size_t share_start(size_t nb, size_t sb, size_t t, size_t n)
{
    const size_t slabs = (nb + sb - 1) / sb, near = (t * nb / n + sb / 2) / sb;
    const size_t start = (near < slabs ? near : slabs) * sb;
    return start < nb ? start : nb;
}

static void thread_blocks(const dem_t *d, int t, int n, size_t *b0, size_t *b1)
{
    const size_t nb = active_blocks(d), sb = d->slab_blocks;
    *b0 = share_start(nb, sb, (size_t)t, (size_t)n);
    *b1 = share_start(nb, sb, (size_t)t + 1, (size_t)n);
}

dem_share_t dem_force_thread_share(const dem_t *d, int t, int n)
{
    const size_t nb = active_blocks(d), sb = d->slab_blocks;
    if ((nb + sb - 1) / sb < (size_t)n) {
        /* fewer slabs than threads (parallel bonds: none): even shares of the
         * free spheres, the members to the last thread */
        const uint32_t p0 = (uint32_t)(d->nfree * (size_t)t / (size_t)n);
        const uint32_t p1 = (uint32_t)(d->nfree * (size_t)(t + 1) / (size_t)n);
        return (dem_share_t){ p0, p1 - p0, t == n - 1 ? ~0U : 0U };
    }
    size_t b0, b1;
    thread_blocks(d, t, n, &b0, &b1);
    if (b1 <= b0) /* no slab of its own (as many slabs as threads, unevenly long) */
        return (dem_share_t){ 0U, 0U, 0U };
    dem_share_t s = slab_share(d, b0 / sb, (b1 + sb - 1) / sb);
    if (t == 0) { /* from the first sphere */
        s.span += s.lo;
        s.lo = 0;
    }
    return s;
}

/* Bonds go through both passes a block at a time, so that pass 1's output is
 * still in the first-level cache when pass 2 reads it; the blocks run on the
 * model's threads, each sphere summed by the one slab that owns it. Each
 * thread takes a contiguous share of the slabs, and the kick-drift gives it
 * the spheres they own (dem_force_thread_share): a sphere's forces, velocity
 * and record then stay in one core's caches from step to step. */
__attribute__((noinline)) void dem_force_bonds_contact(dem_t *d, int t, int nt, bool strain)
{
    /* The records are up to date: the kick-drift writes the free spheres' and
     * the group members' in touch, as does a neighbour-list rebuild. */
    const bond_pass_fn vec = vector_pass(d);
    double *scratch = d->scratch + (size_t)t * DEM_OUT_STRIDE * DEM_BOND_BLOCK;
    size_t b0, b1;
    thread_blocks(d, t, nt, &b0, &b1);
    if (b1 > b0) { /* the members its slabs own, before their bonds add to them */
        const size_t sb = d->slab_blocks;
        dem_force_clear_members(d, slab_share(d, b0 / sb, (b1 + sb - 1) / sb).groups);
    }
    for (size_t q = b0; q < b1; q++)
        bond_block(d, q, scratch, vec, strain);
    /* What the others read of these blocks after the barrier, in this
     * thread's slot: which slabs spilled beyond its share (the others look
     * at no other block of its), whether a bond broke. */
    dem_thread_slot_t *slot = &d->tslot[t];
    slot->spill_out = 0;
    slot->broke = false;
    const dem_share_t own = nt > 1 ? dem_force_thread_share(d, t, nt)
                                   : (dem_share_t){ 0U, (uint32_t)d->nfree, ~0U };
    for (size_t q = b0; q < b1; q++) {
        const dem_bond_block_t *blk = &d->blocks[q];
        const bool local = blk->spill_lo >= own.lo && blk->spill_hi <= own.lo + own.span;
        if (blk->nspill > 0 && !local)
            slot->spill_out |= 1U << (q / d->slab_blocks);
        slot->broke = slot->broke || blk->nbrk > 0;
    }
}

void dem_force_bonds_gather(dem_t *d, int t, int nt, const dem_share_t *own)
{
    for (int u = 0; u < nt; u++) {
        size_t b0, b1;
        thread_blocks(d, u, nt, &b0, &b1);
        if (u == t) {
            add_spills(d, b0, b1, own);
            continue;
        }
        const uint32_t out = d->tslot[u].spill_out, sb = (uint32_t)d->slab_blocks;
        for (size_t s = b0 / sb; out != 0U && s * sb < b1; s++) /* in block order */
            if (out >> s & 1U)
                add_spills(d, s * sb, (s + 1) * sb < b1 ? (s + 1) * sb : b1, own);
    }
}

bool dem_force_bonds_broke(const dem_t *d, int nt)
{
    for (int u = 0; u < nt; u++)
        if (d->tslot[u].broke)
            return true;
    return false;
}

double dem_force_bonds_finish(dem_t *d, int nt, bool strain)
{
    /* In block order: the breaks (ascending, as dem_bonds_retire wants them), the
     * strain energy's lane sums. */
    const size_t nblocks = strain || dem_force_bonds_broke(d, nt) ? active_blocks(d) : 0;
    double u2 = 0.0, fs2 = 0.0;
    for (size_t q = 0; q < nblocks; q++) {
        const dem_bond_block_t *blk = &d->blocks[q];
        for (size_t k = 0; k < blk->nbrk; k++)
            note_break(d, blk->brk_idx[k], blk->brk_mode[k]);
        if (strain)
            for (unsigned l = 0; l < 8; l++) {
                u2 += blk->strain[l];
                fs2 += blk->strain[8 + l];
            }
    }
    return strain ? d->cfg.kn_n_per_m * u2 + fs2 / d->cfg.ks_n_per_m : 0.0;
}

__attribute__((noinline)) void dem_force_bonds_parallel(dem_t *d, double *strain2)
{
    double e = strain2 != NULL ? *strain2 : 0.0;
    dem_pairs_t *b = &d->bonds;
    const double kn = d->cfg.kn_n_per_m, ks = d->cfg.ks_n_per_m, mu = d->cfg.friction;
    const double knb = d->cfg.pb_kn_pa_per_m, ksb = d->cfg.pb_ks_pa_per_m;
    const double dt = d->dt, hdt = 0.5 * dt, pi = 3.14159265358979323846;
    for (size_t k = 0; k < b->n; k++) {
        const uint32_t i = b->i[k], j = b->j[k];
        const double ex = d->x[j] - d->x[i], ey = d->y[j] - d->y[i], ez = d->z[j] - d->z[i];
        const double dist = sqrt(ex * ex + ey * ey + ez * ez), inv = 1.0 / dist;
        const double nx = ex * inv, ny = ey * inv, nz = ez * inv;
        const double ai = b->lever[k] * dist, aj = dist - ai;
        const double R = b->pr[k], A = pi * R * R, I = 0.25 * pi * R * R * R * R, J = 2.0 * I;
        const double px = ai * d->wx[i] + aj * d->wx[j], py = ai * d->wy[i] + aj * d->wy[j],
                     pz = ai * d->wz[i] + aj * d->wz[j];
        const double vrx = d->vx[j] - d->vx[i] - (py * nz - pz * ny);
        const double vry = d->vy[j] - d->vy[i] - (pz * nx - px * nz);
        const double vrz = d->vz[j] - d->vz[i] - (px * ny - py * nx);
        const double vn = vrx * nx + vry * ny + vrz * nz;
        const double utx = dt * (vrx - vn * nx), uty = dt * (vry - vn * ny), utz = dt * (vrz - vn * nz);
        const double om = hdt * ((d->wx[i] + d->wx[j]) * nx + (d->wy[i] + d->wy[j]) * ny +
                                 (d->wz[i] + d->wz[j]) * nz);
        /* Relative rotation of the step: twist along n, bend across it. */
        const double rx = dt * (d->wx[j] - d->wx[i]), ry = dt * (d->wy[j] - d->wy[i]),
                     rz = dt * (d->wz[j] - d->wz[i]);
        const double rn = rx * nx + ry * ny + rz * nz;
        const double rbx = rx - rn * nx, rby = ry - rn * ny, rbz = rz - rn * nz;
        /* A vector in the contact plane, carried into the new plane and turned with the spin. */
#define CARRY(vx_, vy_, vz_)                                                                       \
    do {                                                                                           \
        double c_n = vx_ * nx + vy_ * ny + vz_ * nz;                                               \
        vx_ -= c_n * nx;                                                                           \
        vy_ -= c_n * ny;                                                                           \
        vz_ -= c_n * nz;                                                                           \
        double c_x = ny * vz_ - nz * vy_, c_y = nz * vx_ - nx * vz_, c_z = nx * vy_ - ny * vx_;    \
        vx_ += om * c_x;                                                                           \
        vy_ += om * c_y;                                                                           \
        vz_ += om * c_z;                                                                           \
    } while (0)
        /* The bond. */
        const double u = dist - b->rest[k];
        double fnb = knb * A * u;
        double pfx = b->pfx[k], pfy = b->pfy[k], pfz = b->pfz[k];
        CARRY(pfx, pfy, pfz);
        pfx += ksb * A * utx;
        pfy += ksb * A * uty;
        pfz += ksb * A * utz;
        double mbx = b->mbx[k], mby = b->mby[k], mbz = b->mbz[k];
        CARRY(mbx, mby, mbz);
        mbx += knb * I * rbx;
        mby += knb * I * rby;
        mbz += knb * I * rbz;
        double mt = b->mt[k] + ksb * J * rn;
        /* The contact beside it: compression only, with friction. */
        double fnc = 0.0, fcx = 0.0, fcy = 0.0, fcz = 0.0;
        if (dist < b->rest[k]) {
            fnc = kn * (dist - b->rest[k]);
            fcx = b->fsx[k];
            fcy = b->fsy[k];
            fcz = b->fsz[k];
            CARRY(fcx, fcy, fcz);
            fcx += ks * utx;
            fcy += ks * uty;
            fcz += ks * utz;
            unbonded(mu, &fnc, &fcx, &fcy, &fcz);
        }
#undef CARRY
        double pf2 = pfx * pfx + pfy * pfy + pfz * pfz, mb2 = mbx * mbx + mby * mby + mbz * mbz;
        double sigma = fnb / A + sqrt(mb2) * R / I, tau = sqrt(pf2) / A + fabs(mt) * R / J;
        const double fc2 = fcx * fcx + fcy * fcy + fcz * fcz;
        if (sigma >= b->sn[k] || tau >= b->ss[k]) {
            note_break(d, k, sigma >= b->sn[k] ? 1 : 2);
            fnb = pfx = pfy = pfz = mbx = mby = mbz = mt = 0.0;
            if (strain2 != NULL && u < 0.0) /* a contact now */
                e += kn * u * u + fc2 / ks;
        } else if (strain2 != NULL) {
            e += knb * A * u * u + pf2 / (ksb * A) + mb2 / (knb * I) + mt * mt / (ksb * J);
            if (u < 0.0)
                e += kn * u * u + fc2 / ks;
        }
        b->pfx[k] = pfx;
        b->pfy[k] = pfy;
        b->pfz[k] = pfz;
        b->mbx[k] = mbx;
        b->mby[k] = mby;
        b->mbz[k] = mbz;
        b->mt[k] = mt;
        b->fsx[k] = fcx;
        b->fsy[k] = fcy;
        b->fsz[k] = fcz;
        const double fn = fnb + fnc, sx = pfx + fcx, sy = pfy + fcy, sz = pfz + fcz;
        const double Fx = fn * nx + sx, Fy = fn * ny + sy, Fz = fn * nz + sz;
        double *fi = dem_force_rec(d, i), *fj = dem_force_rec(d, j);
        fi[DEM_F] += Fx;
        fi[DEM_F + 1] += Fy;
        fi[DEM_F + 2] += Fz;
        fj[DEM_F] -= Fx;
        fj[DEM_F + 1] -= Fy;
        fj[DEM_F + 2] -= Fz;
        const double qx = ny * sz - nz * sy, qy = nz * sx - nx * sz, qz = nx * sy - ny * sx;
        const double Mx = mbx + mt * nx, My = mby + mt * ny, Mz = mbz + mt * nz;
        fi[DEM_T] += ai * qx + Mx;
        fi[DEM_T + 1] += ai * qy + My;
        fi[DEM_T + 2] += ai * qz + Mz;
        fj[DEM_T] += aj * qx - Mx;
        fj[DEM_T + 1] += aj * qy - My;
        fj[DEM_T + 2] += aj * qz - Mz;
    }
    if (strain2 != NULL)
        *strain2 = e;
}

/* The contacts [k0, k1) of a list at the present positions: each pair's law,
 * its shear history carried on, its result left in the pair's output fields
 * for dem_force_contacts_add. Each pair alone: any split gives the same bits.
 * Returns how many touch. */
__attribute__((noinline)) size_t dem_force_contacts(dem_t *d, dem_pairs_t *p, size_t k0, size_t k1)
{
    const double kn = d->cfg.kn_n_per_m, ks = d->cfg.ks_n_per_m, mu = d->cfg.friction;
    const double dt = d->dt, ksdt = ks * dt, hdt = 0.5 * dt;
    const double *restrict x = d->x, *restrict y = d->y, *restrict z = d->z;
    size_t touching = 0;
    for (size_t k = k0; k < k1; k++) {
        const uint32_t i = p->i[k], j = p->j[k];
        const double ex = x[j] - x[i], ey = y[j] - y[i], ez = z[j] - z[i];
        const double d2 = ex * ex + ey * ey + ez * ez, rest = p->rest[k];
        if (d2 >= rest * rest) {
            /* Apart: the contact and its shear history are gone. */
            p->fsx[k] = p->fsy[k] = p->fsz[k] = 0.0;
            p->touch[k] = 0;
            continue;
        }
        touching++;
        const double dist = sqrt(d2), inv = 1.0 / dist;
        const double nx = ex * inv, ny = ey * inv, nz = ez * inv;
        const double ai = p->lever[k] * dist, aj = dist - ai;
        double fn = kn * (dist - rest);
        const double px = ai * d->wx[i] + aj * d->wx[j], py = ai * d->wy[i] + aj * d->wy[j],
                     pz = ai * d->wz[i] + aj * d->wz[j];
        const double vrx = d->vx[j] - d->vx[i] - (py * nz - pz * ny);
        const double vry = d->vy[j] - d->vy[i] - (pz * nx - px * nz);
        const double vrz = d->vz[j] - d->vz[i] - (px * ny - py * nx);
        const double vn = vrx * nx + vry * ny + vrz * nz;
        double fsx = p->fsx[k], fsy = p->fsy[k], fsz = p->fsz[k];
        const double fsn = fsx * nx + fsy * ny + fsz * nz;
        fsx -= fsn * nx;
        fsy -= fsn * ny;
        fsz -= fsn * nz;
        const double om = hdt * ((d->wx[i] + d->wx[j]) * nx + (d->wy[i] + d->wy[j]) * ny +
                                 (d->wz[i] + d->wz[j]) * nz);
        const double cx = ny * fsz - nz * fsy, cy = nz * fsx - nx * fsz, cz = nx * fsy - ny * fsx;
        fsx += om * cx + ksdt * (vrx - vn * nx);
        fsy += om * cy + ksdt * (vry - vn * ny);
        fsz += om * cz + ksdt * (vrz - vn * nz);
        unbonded(mu, &fn, &fsx, &fsy, &fsz);
        const double u = dist - rest;
        p->touch[k] = u < 0.0 ? 2 : 1;
        p->oe[k] = kn * u * u + (fsx * fsx + fsy * fsy + fsz * fsz) / ks;
        p->fsx[k] = fsx;
        p->fsy[k] = fsy;
        p->fsz[k] = fsz;
        PAIR_RESULT(p, k, fn, nx, ny, nz, fsx, fsy, fsz);
        p->oai[k] = ai;
        p->oaj[k] = aj;
    }
    return touching;
}

void dem_force_contacts_add(dem_t *d, const dem_pairs_t *p, const dem_share_t *own)
{
    for (size_t k = 0; k < p->n; k++) {
        if (p->touch[k] == 0)
            continue;
        const uint32_t i = p->i[k], j = p->j[k];
        if (dem_share_owns(d, own, i)) {
            double *fi = dem_force_rec(d, i);
            fi[DEM_F] += p->ofx[k];
            fi[DEM_F + 1] += p->ofy[k];
            fi[DEM_F + 2] += p->ofz[k];
            fi[DEM_T] += p->oai[k] * p->oqx[k];
            fi[DEM_T + 1] += p->oai[k] * p->oqy[k];
            fi[DEM_T + 2] += p->oai[k] * p->oqz[k];
        }
        if (dem_share_owns(d, own, j)) {
            double *fj = dem_force_rec(d, j);
            fj[DEM_F] -= p->ofx[k];
            fj[DEM_F + 1] -= p->ofy[k];
            fj[DEM_F + 2] -= p->ofz[k];
            fj[DEM_T] += p->oaj[k] * p->oqx[k];
            fj[DEM_T + 1] += p->oaj[k] * p->oqy[k];
            fj[DEM_T + 2] += p->oaj[k] * p->oqz[k];
        }
    }
}

double dem_force_contacts_strain(const dem_pairs_t *p, double e)
{
    for (size_t k = 0; k < p->n; k++)
        if (p->touch[k] == 2)
            e += p->oe[k];
    return e;
}

/* Elastic energy of every bond and contact at the present positions:
 * 1/2 F^2 / k for each spring (normal from the distance, shear and moments from
 * their stored state). A pass of its own, for a dem_step of one step; longer
 * ones have the force pass before the last step sum the same terms. */
double dem_force_strain_energy(const dem_t *d)
{
    const dem_config_t *c = &d->cfg;
    const double kn = c->kn_n_per_m, ks = c->ks_n_per_m, pi = 3.14159265358979323846;
    double e = 0.0;
    const dem_pairs_t *b = &d->bonds;
    for (size_t k = 0; k < b->n; k++) {
        uint32_t i = b->i[k], j = b->j[k];
        double ex = d->x[j] - d->x[i], ey = d->y[j] - d->y[i], ez = d->z[j] - d->z[i];
        double u = sqrt(ex * ex + ey * ey + ez * ez) - b->rest[k];
        double fs2 = b->fsx[k] * b->fsx[k] + b->fsy[k] * b->fsy[k] + b->fsz[k] * b->fsz[k];
        if (c->bond_model == DEM_BOND_PARALLEL) {
            double R = b->pr[k], A = pi * R * R, I = 0.25 * pi * R * R * R * R, J = 2.0 * I;
            double knb = c->pb_kn_pa_per_m * A, ksb = c->pb_ks_pa_per_m * A;
            double pf2 = b->pfx[k] * b->pfx[k] + b->pfy[k] * b->pfy[k] + b->pfz[k] * b->pfz[k];
            double mb2 = b->mbx[k] * b->mbx[k] + b->mby[k] * b->mby[k] + b->mbz[k] * b->mbz[k];
            e += knb * u * u + pf2 / ksb + mb2 / (c->pb_kn_pa_per_m * I) +
                 b->mt[k] * b->mt[k] / (c->pb_ks_pa_per_m * J);
            if (u < 0.0)
                e += kn * u * u + fs2 / ks;
        } else {
            e += kn * u * u + fs2 / ks;
        }
    }
    const dem_pairs_t *lists[2] = { &d->broken, &d->nbr };
    for (int l = 0; l < 2; l++) {
        const dem_pairs_t *p = lists[l];
        for (size_t k = 0; k < p->n; k++) {
            uint32_t i = p->i[k], j = p->j[k];
            double ex = d->x[j] - d->x[i], ey = d->y[j] - d->y[i], ez = d->z[j] - d->z[i];
            double u = sqrt(ex * ex + ey * ey + ez * ez) - p->rest[k];
            if (u < 0.0)
                e += kn * u * u + (p->fsx[k] * p->fsx[k] + p->fsy[k] * p->fsy[k] +
                                   p->fsz[k] * p->fsz[k]) / ks;
        }
    }
    return 0.5 * e;
}
