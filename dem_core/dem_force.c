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
#include <string.h>         /* memcpy */
#include "dem_internal.h"   /* struct dem, dem_pairs_t */
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>      /* AVX-512 intrinsics for the bond pass */
#define DEM_AVX512 1
#else
#define DEM_AVX512 0
#endif

/* Records a bond that broke in this step (handled by dem.c after the loop). */
static void note_break(dem_t *d, size_t k, uint8_t mode)
{
    if (d->nbrk < d->brk_cap) {
        d->brk_idx[d->nbrk] = (uint32_t)k;
        d->brk_mode[d->nbrk] = mode;
        d->nbrk++;
    }
}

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
 *  1. per bond (vectorisable: gathers of the two spheres' state): the normal and
 *     the updated shear force, written back, and the pair's force F on i, n x fs
 *     and the two lever arms into scratch; a bond at or past a strength is only
 *     flagged;
 *  2. the flagged bonds get the unbonded law instead (rare, scalar), then every
 *     bond's force and moments are added to its two spheres (scalar scatter).
 * The AVX-512 and the plain C pass do the same operations in the same order
 * (separate multiplies and adds, correctly rounded sqrt and division), so they
 * give the same bits; test_dem_kernel checks that. */
typedef struct {
    const uint32_t *restrict bi, *restrict bj;
    const double *restrict x, *restrict y, *restrict z;
    const double *restrict vx, *restrict vy, *restrict vz;
    const double *restrict wx, *restrict wy, *restrict wz;
    const double *restrict rest, *restrict lever, *restrict sn, *restrict ss;
    double *restrict sx, *restrict sy, *restrict sz;
    double *restrict ofx, *restrict ofy, *restrict ofz, *restrict oqx, *restrict oqy, *restrict oqz;
    double *restrict oai, *restrict oaj;
    /* The strain energy's sums of u^2 (u = dist - rest) and fs^2, bond k in lane
     * k % 8, so that the AVX-512 and the C pass add the same terms in the same
     * order; bonds at a strength are left to unbond_flagged. NULL: not wanted. */
    double *restrict su2, *restrict sfs2;
    double kn, ksdt, hdt;
} bond_pass_t;

/* Pass 1 for bonds [k0, k1), plain C; flags go to the break list. */
static void bond_pass_c(dem_t *d, const bond_pass_t *a, size_t k0, size_t k1)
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
            note_break(d, k, fn >= a->sn[k] ? 1 : 2);
        } else if (a->su2 != NULL) {
            a->su2[k & 7U] += u * u;
            a->sfs2[k & 7U] += fs2;
        }
        a->sx[k] = fsx;
        a->sy[k] = fsy;
        a->sz[k] = fsz;
        a->ofx[k] = fn * nx + fsx;
        a->ofy[k] = fn * ny + fsy;
        a->ofz[k] = fn * nz + fsz;
        a->oqx[k] = ny * fsz - nz * fsy;
        a->oqy[k] = nz * fsx - nx * fsz;
        a->oqz[k] = nx * fsy - ny * fsx;
        a->oai[k] = ai;
        a->oaj[k] = aj;
    }
}

#if DEM_AVX512
/* The vector pass reads each sphere's position, velocity and two of its spin
 * components from one cache line (d->ps: x y z vx vy vz wx wy), and wz from
 * its array: eight lines loaded and transposed cost far less than the sixteen
 * gathers they replace (the pass was bound by gathers; 22 % off a step). The
 * kick-drift writes the free spheres' records as it goes, the bond pass those
 * of the group members in touch. */

/* out[c][l] = in[l][c]: an 8 x 8 transpose of doubles. */
__attribute__((target("avx512f"), always_inline)) static inline void transpose8(const __m512d r[8],
                                                                               __m512d out[8])
{
    const __m512d t0 = _mm512_unpacklo_pd(r[0], r[1]), t1 = _mm512_unpackhi_pd(r[0], r[1]);
    const __m512d t2 = _mm512_unpacklo_pd(r[2], r[3]), t3 = _mm512_unpackhi_pd(r[2], r[3]);
    const __m512d t4 = _mm512_unpacklo_pd(r[4], r[5]), t5 = _mm512_unpackhi_pd(r[4], r[5]);
    const __m512d t6 = _mm512_unpacklo_pd(r[6], r[7]), t7 = _mm512_unpackhi_pd(r[6], r[7]);
    const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
    const __m512i hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    const __m512d u0 = _mm512_permutex2var_pd(t0, lo, t2), u2 = _mm512_permutex2var_pd(t0, hi, t2);
    const __m512d u1 = _mm512_permutex2var_pd(t1, lo, t3), u3 = _mm512_permutex2var_pd(t1, hi, t3);
    const __m512d v0 = _mm512_permutex2var_pd(t4, lo, t6), v2 = _mm512_permutex2var_pd(t4, hi, t6);
    const __m512d v1 = _mm512_permutex2var_pd(t5, lo, t7), v3 = _mm512_permutex2var_pd(t5, hi, t7);
    const __m512i a = _mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0);
    const __m512i b = _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4);
    out[0] = _mm512_permutex2var_pd(u0, a, v0);
    out[4] = _mm512_permutex2var_pd(u0, b, v0);
    out[1] = _mm512_permutex2var_pd(u1, a, v1);
    out[5] = _mm512_permutex2var_pd(u1, b, v1);
    out[2] = _mm512_permutex2var_pd(u2, a, v2);
    out[6] = _mm512_permutex2var_pd(u2, b, v2);
    out[3] = _mm512_permutex2var_pd(u3, a, v3);
    out[7] = _mm512_permutex2var_pd(u3, b, v3);
}

/* Lane l of out[0..7] from the first eight doubles of record idx[l]. */
__attribute__((target("avx512f"), always_inline)) static inline void
records_to_lanes(const double *ps, const uint32_t *idx, __m512d out[8])
{
    __m512d r[8];
    for (int l = 0; l < 8; l++)
        r[l] = _mm512_load_pd(ps + DEM_PS_STRIDE * (size_t)idx[l]);
    transpose8(r, out);
}

/* Records [i0, i1) from the arrays: eight spheres at a time through the same
 * transpose, the rest one by one. */
__attribute__((target("avx512f"))) static void records_from_arrays(dem_t *d, size_t i0, size_t i1)
{
    double *restrict ps = d->ps;
    const double *const src[8] = { d->x, d->y, d->z, d->vx, d->vy, d->vz, d->wx, d->wy };
    size_t i = i0;
    for (; i + 8 <= i1; i += 8) {
        __m512d lanes[8], rec[8];
        for (int c = 0; c < 8; c++)
            lanes[c] = _mm512_loadu_pd(src[c] + i);
        transpose8(lanes, rec);
        for (int l = 0; l < 8; l++)
            _mm512_store_pd(ps + DEM_PS_STRIDE * (i + l), rec[l]);
    }
    for (; i < i1; i++)
        for (int c = 0; c < 8; c++)
            ps[DEM_PS_STRIDE * i + c] = src[c][i];
}

/* Pass 1, eight bonds at a time; returns where it stopped (the rest is the C pass's). */
__attribute__((target("avx512f"), always_inline)) static inline size_t
bond_pass_avx512_body(dem_t *d, const bond_pass_t *a, size_t k0, size_t n, const bool strain)
{
    const __m512d kn = _mm512_set1_pd(a->kn), ksdt = _mm512_set1_pd(a->ksdt);
    const __m512d hdt = _mm512_set1_pd(a->hdt), one = _mm512_set1_pd(1.0);
#define LD(p) _mm512_loadu_pd((p) + k)
#define ST(p, v) _mm512_storeu_pd((p) + k, (v))
#define G(arr, idx) _mm512_i32gather_pd((idx), (arr), 8)
#define ADD _mm512_add_pd
#define SUB _mm512_sub_pd
#define MUL _mm512_mul_pd
    __m512d acc_u2 = _mm512_setzero_pd(), acc_fs2 = _mm512_setzero_pd();
    if (strain) {
        acc_u2 = _mm512_loadu_pd(a->su2);
        acc_fs2 = _mm512_loadu_pd(a->sfs2);
    }
    size_t k = k0;
    for (; k + 8 <= n; k += 8) {
        const __m256i I = _mm256_loadu_si256((const __m256i *)(a->bi + k));
        const __m256i J = _mm256_loadu_si256((const __m256i *)(a->bj + k));
        __m512d pi[9], pj[9]; /* x y z vx vy vz wx wy wz of each bond's i and j */
        records_to_lanes(d->ps, a->bi + k, pi);
        records_to_lanes(d->ps, a->bj + k, pj);
        pi[8] = G(a->wz, I);
        pj[8] = G(a->wz, J);
        const __m512d ex = SUB(pj[0], pi[0]), ey = SUB(pj[1], pi[1]), ez = SUB(pj[2], pi[2]);
        const __m512d dist = _mm512_sqrt_pd(ADD(ADD(MUL(ex, ex), MUL(ey, ey)), MUL(ez, ez)));
        const __m512d inv = _mm512_div_pd(one, dist);
        const __m512d nx = MUL(ex, inv), ny = MUL(ey, inv), nz = MUL(ez, inv);
        const __m512d ai = MUL(LD(a->lever), dist), aj = SUB(dist, ai);
        const __m512d u = SUB(dist, LD(a->rest)), fn = MUL(kn, u);
        const __m512d wxi = pi[6], wyi = pi[7], wzi = pi[8];
        const __m512d wxj = pj[6], wyj = pj[7], wzj = pj[8];
        const __m512d px = ADD(MUL(ai, wxi), MUL(aj, wxj)), py = ADD(MUL(ai, wyi), MUL(aj, wyj)),
                      pz = ADD(MUL(ai, wzi), MUL(aj, wzj));
        const __m512d vrx = SUB(SUB(pj[3], pi[3]), SUB(MUL(py, nz), MUL(pz, ny)));
        const __m512d vry = SUB(SUB(pj[4], pi[4]), SUB(MUL(pz, nx), MUL(px, nz)));
        const __m512d vrz = SUB(SUB(pj[5], pi[5]), SUB(MUL(px, ny), MUL(py, nx)));
        const __m512d vn = ADD(ADD(MUL(vrx, nx), MUL(vry, ny)), MUL(vrz, nz));
        __m512d fsx = LD(a->sx), fsy = LD(a->sy), fsz = LD(a->sz);
        const __m512d fsn = ADD(ADD(MUL(fsx, nx), MUL(fsy, ny)), MUL(fsz, nz));
        fsx = SUB(fsx, MUL(fsn, nx));
        fsy = SUB(fsy, MUL(fsn, ny));
        fsz = SUB(fsz, MUL(fsn, nz));
        const __m512d om = MUL(hdt, ADD(ADD(MUL(ADD(wxi, wxj), nx), MUL(ADD(wyi, wyj), ny)),
                                        MUL(ADD(wzi, wzj), nz)));
        const __m512d cx = SUB(MUL(ny, fsz), MUL(nz, fsy)), cy = SUB(MUL(nz, fsx), MUL(nx, fsz)),
                      cz = SUB(MUL(nx, fsy), MUL(ny, fsx));
        fsx = ADD(fsx, ADD(MUL(om, cx), MUL(ksdt, SUB(vrx, MUL(vn, nx)))));
        fsy = ADD(fsy, ADD(MUL(om, cy), MUL(ksdt, SUB(vry, MUL(vn, ny)))));
        fsz = ADD(fsz, ADD(MUL(om, cz), MUL(ksdt, SUB(vrz, MUL(vn, nz)))));
        const __m512d fs2 = ADD(ADD(MUL(fsx, fsx), MUL(fsy, fsy)), MUL(fsz, fsz));
        const __m512d sn = LD(a->sn), ss = LD(a->ss);
        const __mmask8 tension = _mm512_cmp_pd_mask(fn, sn, _CMP_GE_OQ);
        const __mmask8 shear = _mm512_cmp_pd_mask(fs2, MUL(ss, ss), _CMP_GE_OQ);
        if ((tension | shear) != 0) {
            for (unsigned l = 0; l < 8; l++)
                if (((tension | shear) >> l) & 1U)
                    note_break(d, k + l, ((tension >> l) & 1U) ? 1 : 2);
        }
        if (strain) {
            const __mmask8 intact = (__mmask8)~(tension | shear);
            acc_u2 = _mm512_mask_add_pd(acc_u2, intact, acc_u2, MUL(u, u));
            acc_fs2 = _mm512_mask_add_pd(acc_fs2, intact, acc_fs2, fs2);
        }
        ST(a->sx, fsx);
        ST(a->sy, fsy);
        ST(a->sz, fsz);
        ST(a->ofx, ADD(MUL(fn, nx), fsx));
        ST(a->ofy, ADD(MUL(fn, ny), fsy));
        ST(a->ofz, ADD(MUL(fn, nz), fsz));
        ST(a->oqx, SUB(MUL(ny, fsz), MUL(nz, fsy)));
        ST(a->oqy, SUB(MUL(nz, fsx), MUL(nx, fsz)));
        ST(a->oqz, SUB(MUL(nx, fsy), MUL(ny, fsx)));
        ST(a->oai, ai);
        ST(a->oaj, aj);
    }
#undef LD
#undef ST
#undef G
#undef ADD
#undef SUB
#undef MUL
    if (strain) {
        _mm512_storeu_pd(a->su2, acc_u2);
        _mm512_storeu_pd(a->sfs2, acc_fs2);
    }
    return k;
}

/* Two copies, so that the pass without the strain energy has no test in its loop. */
__attribute__((target("avx512f"))) static size_t bond_pass_avx512(dem_t *d, const bond_pass_t *a,
                                                                  size_t k0, size_t n)
{
    return a->su2 != NULL ? bond_pass_avx512_body(d, a, k0, n, true)
                          : bond_pass_avx512_body(d, a, k0, n, false);
}
#endif

/* Which pass 1 runs: AVX-512 where the processor has it, unless told otherwise. */
static int use_avx512(const dem_t *d)
{
#if DEM_AVX512
    static int have = -1;
    if (have < 0)
        have = __builtin_cpu_supports("avx512f") ? 1 : 0;
    return have && d->simd;
#else
    (void)d;
    return 0;
#endif
}

void dem_force_records(dem_t *d, size_t i0, size_t i1)
{
#if DEM_AVX512
    if (use_avx512(d))
        records_from_arrays(d, i0, i1);
#else
    (void)d;
    (void)i0;
    (void)i1;
#endif
}

int dem_force_simd_available(void)
{
    dem_t probe = { .simd = true };
    return use_avx512(&probe);
}

/* The flagged bonds of [k0, k1) get the unbonded law on the same state (a
 * bond at its strength leaves a contact), written over their pass-1 output. */
static void unbond_flagged(dem_t *d, const bond_pass_t *a, size_t q0)
{
    dem_pairs_t *b = &d->bonds;
    for (size_t q = q0; q < d->nbrk; q++) {
        size_t m = d->brk_idx[q];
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
        a->ofx[m] = fn * nx + fsx;
        a->ofy[m] = fn * ny + fsy;
        a->ofz[m] = fn * nz + fsz;
        a->oqx[m] = ny * fsz - nz * fsy;
        a->oqy[m] = nz * fsx - nx * fsz;
        a->oqz[m] = nx * fsy - ny * fsx;
    }
}

/* Bonds go through both passes a block at a time, so that pass 1's output is
 * still in the first-level cache when pass 2 reads it. */
#define BOND_BLOCK 512

/* Applies perm (new position -> old, within [k0, k0 + n)) to one array. */
static void permute_f64(double *a, size_t k0, const uint16_t *perm, size_t n)
{
    double t[BOND_BLOCK];
    for (size_t q = 0; q < n; q++)
        t[q] = a[k0 + perm[q]];
    memcpy(a + k0, t, n * sizeof *t);
}

static void permute_u32(uint32_t *a, size_t k0, const uint16_t *perm, size_t n)
{
    uint32_t t[BOND_BLOCK];
    for (size_t q = 0; q < n; q++)
        t[q] = a[k0 + perm[q]];
    memcpy(a + k0, t, n * sizeof *t);
}

/* Pass 2 asks at each bond whether it starts a new i. Sorted by i, the answers
 * follow the packing: the branch predictor learns their whole pattern for a
 * model of a few thousand spheres (it repeats every step) but not for fifty
 * thousand, which then mispredicts about one run in three. Grouped by run
 * length, the answers repeat with the run's length as period, which it follows
 * at any size (docs/dem.md, "Cost against size"). */
void dem_force_order_bonds(dem_t *d)
{
    dem_pairs_t *b = &d->bonds;
    for (size_t k0 = 0; k0 < b->n; k0 += BOND_BLOCK) {
        const size_t n = b->n - k0 < BOND_BLOCK ? b->n - k0 : BOND_BLOCK;
        /* The block's runs of one i (the bonds come sorted by i), then their
         * bonds run by run, shortest runs first, in i order within a length. */
        uint16_t start[BOND_BLOCK], len[BOND_BLOCK], perm[BOND_BLOCK];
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
                        perm[w++] = (uint16_t)(start[r] + q);
        double *const f64[] = { b->rest, b->lever, b->fsx, b->fsy, b->fsz, b->sn, b->ss };
        for (size_t a = 0; a < sizeof f64 / sizeof f64[0]; a++)
            permute_f64(f64[a], k0, perm, n);
        permute_u32(b->i, k0, perm, n);
        permute_u32(b->j, k0, perm, n);
        permute_u32(b->id, k0, perm, n);
    }
}

__attribute__((noinline)) void dem_force_bonds_contact(dem_t *d, double *strain2)
{
#if DEM_AVX512
    if (use_avx512(d)) {
        /* The free spheres' records are written by each kick-drift (chunk by
         * chunk, while the arrays are in cache) and at creation; the group
         * members in touch move outside it. */
        for (size_t q = 0; q < d->nkin_live; q++)
            records_from_arrays(d, d->kin_live[q], d->kin_live[q] + 1);
    }
#endif
    dem_pairs_t *b = &d->bonds;
    double *o = d->scratch;
    const double kn = d->cfg.kn_n_per_m, ks = d->cfg.ks_n_per_m;
    double *su2 = d->strain_lanes, *sfs2 = d->strain_lanes + 8; /* the strain energy's sums */
    if (strain2 != NULL)
        for (unsigned l = 0; l < 16; l++)
            d->strain_lanes[l] = 0.0;
    /* Scratch indexed by the bond number: offset so block [k0, k1) lands at 0. */
    for (size_t k0 = 0; k0 < b->n; k0 += BOND_BLOCK) {
        const size_t k1 = k0 + BOND_BLOCK < b->n ? k0 + BOND_BLOCK : b->n;
        const bond_pass_t a = {
            .bi = b->i, .bj = b->j, .x = d->x, .y = d->y, .z = d->z,
            .vx = d->vx, .vy = d->vy, .vz = d->vz, .wx = d->wx, .wy = d->wy, .wz = d->wz,
            .rest = b->rest, .lever = b->lever, .sn = b->sn, .ss = b->ss,
            .sx = b->fsx, .sy = b->fsy, .sz = b->fsz,
            .ofx = o - k0, .ofy = o + BOND_BLOCK - k0, .ofz = o + 2 * BOND_BLOCK - k0,
            .oqx = o + 3 * BOND_BLOCK - k0, .oqy = o + 4 * BOND_BLOCK - k0,
            .oqz = o + 5 * BOND_BLOCK - k0, .oai = o + 6 * BOND_BLOCK - k0,
            .oaj = o + 7 * BOND_BLOCK - k0,
            .su2 = strain2 != NULL ? su2 : NULL, .sfs2 = strain2 != NULL ? sfs2 : NULL,
            .kn = d->cfg.kn_n_per_m, .ksdt = d->cfg.ks_n_per_m * d->dt, .hdt = 0.5 * d->dt,
        };
        const size_t q0 = d->nbrk;
        size_t k = k0;
#if DEM_AVX512
        if (use_avx512(d))
            k = bond_pass_avx512(d, &a, k0, k1);
#endif
        bond_pass_c(d, &a, k, k1);
        if (d->nbrk > q0)
            unbond_flagged(d, &a, q0);
        /* Pass 2: F on i, -F on j; n x fs times each side's lever arm on both.
         * Bonds come in runs of one i (dem_force_order_bonds), so i's share is
         * summed in registers over its run and stored once (j > i, so no j of
         * the run is this i). A bond moved by a break's swap-remove is a run of
         * its own: any order gives the right sums. */
        double *restrict fx = d->fx, *restrict fy = d->fy, *restrict fz = d->fz;
        double *restrict tx = d->tx, *restrict ty = d->ty, *restrict tz = d->tz;
        uint32_t cur = b->i[k0];
        double sfx = 0.0, sfy = 0.0, sfz = 0.0, stx = 0.0, sty = 0.0, stz = 0.0;
        for (size_t m = k0; m < k1; m++) {
            const uint32_t i = b->i[m], j = b->j[m];
            if (i != cur) {
                fx[cur] += sfx;
                fy[cur] += sfy;
                fz[cur] += sfz;
                tx[cur] += stx;
                ty[cur] += sty;
                tz[cur] += stz;
                sfx = sfy = sfz = stx = sty = stz = 0.0;
                cur = i;
            }
            const double Fx = a.ofx[m], Fy = a.ofy[m], Fz = a.ofz[m];
            const double qx = a.oqx[m], qy = a.oqy[m], qz = a.oqz[m], ai = a.oai[m], aj = a.oaj[m];
            sfx += Fx;
            sfy += Fy;
            sfz += Fz;
            stx += ai * qx;
            sty += ai * qy;
            stz += ai * qz;
            fx[j] -= Fx;
            fy[j] -= Fy;
            fz[j] -= Fz;
            tx[j] += aj * qx;
            ty[j] += aj * qy;
            tz[j] += aj * qz;
        }
        if (k1 > k0) {
            fx[cur] += sfx;
            fy[cur] += sfy;
            fz[cur] += sfz;
            tx[cur] += stx;
            ty[cur] += sty;
            tz[cur] += stz;
        }
    }
    if (strain2 != NULL) {
        double u2 = 0.0, fs2 = 0.0;
        for (unsigned l = 0; l < 8; l++) {
            u2 += su2[l];
            fs2 += sfs2[l];
        }
        *strain2 += kn * u2 + fs2 / ks;
    }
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
            pf2 = mb2 = 0.0;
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
        d->fx[i] += Fx;
        d->fy[i] += Fy;
        d->fz[i] += Fz;
        d->fx[j] -= Fx;
        d->fy[j] -= Fy;
        d->fz[j] -= Fz;
        const double qx = ny * sz - nz * sy, qy = nz * sx - nx * sz, qz = nx * sy - ny * sx;
        const double Mx = mbx + mt * nx, My = mby + mt * ny, Mz = mbz + mt * nz;
        d->tx[i] += ai * qx + Mx;
        d->ty[i] += ai * qy + My;
        d->tz[i] += ai * qz + Mz;
        d->tx[j] += aj * qx - Mx;
        d->ty[j] += aj * qy - My;
        d->tz[j] += aj * qz - Mz;
    }
    if (strain2 != NULL)
        *strain2 = e;
}

__attribute__((noinline)) void dem_force_contacts(dem_t *d, dem_pairs_t *p, double *strain2)
{
    double e = strain2 != NULL ? *strain2 : 0.0;
    const double kn = d->cfg.kn_n_per_m, ks = d->cfg.ks_n_per_m, mu = d->cfg.friction;
    const double dt = d->dt, ksdt = ks * dt, hdt = 0.5 * dt;
    const double *restrict x = d->x, *restrict y = d->y, *restrict z = d->z;
    size_t touching = 0;
    for (size_t k = 0; k < p->n; k++) {
        const uint32_t i = p->i[k], j = p->j[k];
        const double ex = x[j] - x[i], ey = y[j] - y[i], ez = z[j] - z[i];
        const double d2 = ex * ex + ey * ey + ez * ez, rest = p->rest[k];
        if (d2 >= rest * rest) {
            /* Apart: the contact and its shear history are gone. */
            p->fsx[k] = p->fsy[k] = p->fsz[k] = 0.0;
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
        if (strain2 != NULL && u < 0.0)
            e += kn * u * u + (fsx * fsx + fsy * fsy + fsz * fsz) / ks;
        p->fsx[k] = fsx;
        p->fsy[k] = fsy;
        p->fsz[k] = fsz;
        const double Fx = fn * nx + fsx, Fy = fn * ny + fsy, Fz = fn * nz + fsz;
        d->fx[i] += Fx;
        d->fy[i] += Fy;
        d->fz[i] += Fz;
        d->fx[j] -= Fx;
        d->fy[j] -= Fy;
        d->fz[j] -= Fz;
        const double qx = ny * fsz - nz * fsy, qy = nz * fsx - nx * fsz, qz = nx * fsy - ny * fsx;
        d->tx[i] += ai * qx;
        d->ty[i] += ai * qy;
        d->tz[i] += ai * qz;
        d->tx[j] += aj * qx;
        d->ty[j] += aj * qy;
        d->tz[j] += aj * qz;
    }
    d->contacts += touching;
    if (strain2 != NULL)
        *strain2 = e;
}
