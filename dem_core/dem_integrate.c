/* dem_integrate.c - the kick-drift: velocity Verlet in its leapfrog form, with
 * spins and Cundall's local damping, one copy of its loop per instruction set;
 * the group members follow their groups. The forces it kicks with are
 * dem_force.c's. */
#include <math.h>           /* sqrt */
#include <stdbool.h>        /* bool */
#include <string.h>         /* memcpy */
#include "dem_internal.h"   /* struct dem, dem_member_follow, dem_force_records */
#include "dem_vec.h"        /* vd4_transpose: the force records to lanes */

/* One velocity component's kick with Cundall's damping, -alpha |F| sign(v),
 * where v is the full-step estimate v(n-1/2) + dt/2 a(n): F (1 - alpha sign(F v)). */
static inline double kick(double f, double v, double inv, double dt, double alpha)
{
    double s = f * (v + 0.5 * dt * f * inv);
    double sg = (double)((s > 0.0) - (s < 0.0));
    return v + dt * f * (1.0 - alpha * sg) * inv;
}

/* The particle arrays of kick_drift, as parameters (GCC takes restrict from
 * those); the forces are a chunk's, as lanes (force_lanes). */
#define KICK_PARAMS                                                                                \
    double *restrict x, double *restrict y, double *restrict z, double *restrict vx,               \
        double *restrict vy, double *restrict vz, double *restrict wx, double *restrict wy,        \
        double *restrict wz, const double *restrict fx, const double *restrict fy,                 \
        const double *restrict fz, const double *restrict tx, const double *restrict ty,           \
        const double *restrict tz, const double *restrict im, const double *restrict ii,           \
        const double *restrict rw
#define KICK_ARGS x, y, z, vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz, im, ii, rw

/* Spheres per kick-drift chunk: its arrays are still in the first-level cache
 * when the bond pass's records are written from them. */
#define KICK_CHUNK 256

/* The force records of spheres [i0, i1) (at most a chunk) as six arrays of
 * lanes, lane[c][i - i0]: fx fy fz tx ty tz; the records are cleared for the
 * next step's sums as they are read. The records suit the scatter, the arrays
 * the kick-drift's vectoriser. wide: four records at a time through a
 * transpose (AVX2, AVX-512); else one by one (SSE2 and aarch64's copy, where
 * GCC builds the four-lane transpose through memory). */
VEC_INLINE void force_lanes(double *restrict f, size_t i0, size_t i1, double lane[6][KICK_CHUNK],
                            const bool wide)
{
    const vd4 zero = { 0.0, 0.0, 0.0, 0.0 };
    size_t i = i0;
    for (; wide && i + 4 <= i1; i += 4) {
        vd4 rec[4], col[4];
#pragma GCC unroll 2
        for (int half = 0; half < 2; half++) {
#pragma GCC unroll 4
            for (int l = 0; l < 4; l++) {
                double *r = f + DEM_F_STRIDE * (i + (size_t)l) + 4 * half;
                memcpy(&rec[l], r, sizeof rec[l]);
                memcpy(r, &zero, sizeof zero);
            }
            vd4_transpose(rec, col);
#pragma GCC unroll 3
            for (int c = 0; c < 3; c++)
                memcpy(&lane[3 * half + c][i - i0], &col[c], sizeof col[c]);
        }
    }
    for (; i < i1; i++) {
        for (int c = 0; c < 3; c++) {
            lane[c][i - i0] = f[DEM_F_STRIDE * i + DEM_F + (size_t)c];
            lane[3 + c][i - i0] = f[DEM_F_STRIDE * i + DEM_T + (size_t)c];
        }
        for (int c = 0; c < DEM_F_STRIDE; c++)
            f[DEM_F_STRIDE * i + (size_t)c] = 0.0;
    }
}

/* Kick and drift of the free particles [i0, i1) with local damping about the
 * reference velocity ra + w rd. Returns the largest speed squared.
 * With energy, each particle's m v(n-1/2).v(n+1/2) (translation and rotation)
 * goes to ke[i]: the kinetic energy's terms, from the one pass. */
__attribute__((always_inline)) static inline double
kick_drift_body(size_t i0, size_t i1, double dt, double alpha, KICK_PARAMS, const double ra[3],
                const double rd[3], double *restrict ke, const bool energy)
{
    const double ra0 = ra[0], ra1 = ra[1], ra2 = ra[2], rd0 = rd[0], rd1 = rd[1], rd2 = rd[2];
    /* The largest v^2 as the largest bit pattern: for doubles >= 0 the order is the
     * same, and an integer maximum is a reduction the vectoriser takes. */
    uint64_t vmax2_bits = 0;
    for (size_t i = i0; i < i1; i++) {
        const double w = rw[i];
        const double rx = ra0 + w * rd0, ry = ra1 + w * rd1, rz = ra2 + w * rd2;
        const double nvx = rx + kick(fx[i], vx[i] - rx, im[i], dt, alpha);
        const double nvy = ry + kick(fy[i], vy[i] - ry, im[i], dt, alpha);
        const double nvz = rz + kick(fz[i], vz[i] - rz, im[i], dt, alpha);
        const double nwx = kick(tx[i], wx[i], ii[i], dt, alpha);
        const double nwy = kick(ty[i], wy[i], ii[i], dt, alpha);
        const double nwz = kick(tz[i], wz[i], ii[i], dt, alpha);
        if (energy)
            ke[i] = (vx[i] * nvx + vy[i] * nvy + vz[i] * nvz) / im[i] +
                    (wx[i] * nwx + wy[i] * nwy + wz[i] * nwz) / ii[i];
        wx[i] = nwx;
        wy[i] = nwy;
        wz[i] = nwz;
        vx[i] = nvx;
        vy[i] = nvy;
        vz[i] = nvz;
        x[i] += dt * nvx;
        y[i] += dt * nvy;
        z[i] += dt * nvz;
        const double v2 = nvx * nvx + nvy * nvy + nvz * nvz;
        uint64_t bits;
        memcpy(&bits, &v2, sizeof bits);
        vmax2_bits = bits > vmax2_bits ? bits : vmax2_bits;
    }
    double vmax2;
    memcpy(&vmax2, &vmax2_bits, sizeof vmax2);
    return vmax2;
}

/* The kick-drift loop is plain arithmetic that the vectoriser takes: one copy
 * per instruction set of dem_simd.h, as for the bond pass, two of each so
 * that the steps without the energy have no test in their loop. Each particle
 * is computed alone, so every copy gives the same bits. A chunk [i0, i1) at a
 * time: its force records to lanes (and cleared), then the kick-drift. */
#define STATE_PARAMS                                                                               \
    double *restrict x, double *restrict y, double *restrict z, double *restrict vx,               \
        double *restrict vy, double *restrict vz, double *restrict wx, double *restrict wy,        \
        double *restrict wz, double *restrict f, const double *restrict im,                        \
        const double *restrict ii, const double *restrict rw
#define KICK_DRIFT(name, wide, attrs)                                                              \
    attrs static double name(size_t i0, size_t i1, double dt, double alpha, STATE_PARAMS,         \
                             const double ra[3], const double rd[3], double *restrict ke)         \
    {                                                                                              \
        double lane[6][KICK_CHUNK];                                                                \
        force_lanes(f, i0, i1, lane, wide);                                                        \
        /* indexed by the sphere number, as the other arrays */                                    \
        const double *fx = lane[0] - i0, *fy = lane[1] - i0, *fz = lane[2] - i0;                   \
        const double *tx = lane[3] - i0, *ty = lane[4] - i0, *tz = lane[5] - i0;                   \
        return ke != NULL ? kick_drift_body(i0, i1, dt, alpha, KICK_ARGS, ra, rd, ke, true)        \
                          : kick_drift_body(i0, i1, dt, alpha, KICK_ARGS, ra, rd, NULL, false);    \
    }
KICK_DRIFT(kick_drift_scalar, false, )
#if defined(__x86_64__) && defined(__GNUC__)
KICK_DRIFT(kick_drift_avx2, true, __attribute__((target("arch=x86-64-v3"))))
KICK_DRIFT(kick_drift_avx512, true, __attribute__((target("arch=x86-64-v4"))))
#endif

typedef double (*kick_drift_fn)(size_t, size_t, double, double, STATE_PARAMS, const double[3],
                                const double[3], double *restrict);

/* Each path's copy (scalar, and NEON: aarch64's baseline build is its NEON copy). */
static kick_drift_fn kick_drift_of(dem_simd_t path)
{
    static const kick_drift_fn copies[DEM_SIMD_PATHS] = {
#if defined(__x86_64__) && defined(__GNUC__)
        [DEM_SIMD_AVX2] = kick_drift_avx2,
        [DEM_SIMD_AVX512] = kick_drift_avx512,
#endif
    };
    return copies[path] != NULL ? copies[path] : kick_drift_scalar;
}

/* The reference velocity of the damping (ra + w rd, from the groups
 * dem_set_damping_reference named), and the largest speed squared of a group
 * with members. */
static void groups_now(const dem_t *d, double ra[3], double rd[3], double *gvmax2)
{
    for (int k = 0; k < 3; k++)
        ra[k] = rd[k] = 0.0;
    if (d->dref_w != NULL) {
        for (int k = 0; k < 3; k++) {
            ra[k] = d->gv[d->dref_a][k];
            rd[k] = d->gv[d->dref_b][k] - ra[k];
        }
    }
    *gvmax2 = 0.0;
    for (int g = 0; g < DEM_MAX_GROUPS; g++) {
        double v2 = 0.0;
        for (int k = 0; k < 3; k++)
            v2 += d->gv[g][k] * d->gv[g][k];
        if (d->gstart[g + 1] > d->gstart[g] && v2 > *gvmax2)
            *gvmax2 = v2;
    }
}

__attribute__((noinline)) double dem_integrate(dem_t *d, const dem_share_t *own, bool energy)
{
    double ra[3], rd[3], gvmax2;
    groups_now(d, ra, rd, &gvmax2);
#define PARTICLE_ARRAYS                                                                            \
    d->x, d->y, d->z, d->vx, d->vy, d->vz, d->wx, d->wy, d->wz, d->f, d->inv_m, d->inv_i, d->dref_w
    const double dt = d->dt, alpha = d->cfg.damping;
    const kick_drift_fn kd = kick_drift_of(d->path);
    double *ke = energy ? d->ke_term : NULL;
    /* Its groups move first: their members' new state is set below. */
    for (int g = 0; g < DEM_MAX_GROUPS; g++)
        if (own->groups >> g & 1U)
            for (int k = 0; k < 3; k++)
                d->grp[g].gu[k] += dt * d->gv[g][k];
    /* The free spheres chunk by chunk, then the members. */
    double vmax2 = gvmax2; /* a maximum: the same in any order */
    const size_t p0 = own->lo, p1 = (size_t)own->lo + own->span;
    for (size_t c0 = p0; c0 < p1; c0 += KICK_CHUNK) {
        const size_t c1 = p1 - c0 < KICK_CHUNK ? p1 : c0 + KICK_CHUNK;
        const double v2 = kd(c0, c1, dt, alpha, PARTICLE_ARRAYS, ra, rd, ke);
        vmax2 = v2 > vmax2 ? v2 : vmax2;
        dem_force_records(d, c0, c1);
    }
#undef PARTICLE_ARRAYS
    /* The group members in touch follow their groups, each on the thread
     * whose bond blocks own it, so that its state stays in that core's
     * caches. They carry the velocity of the drift they just made: the force
     * laws read it as the motion since the last step, as they do for free
     * ones. */
    for (size_t q = 0; q < d->nkin_live && own->groups != 0U; q++) {
        const size_t i = d->kin_live[q];
        if (!(own->groups >> d->group[i] & 1U))
            continue;
        dem_member_follow(d, i, d->gv[d->group[i]], d->gw[d->group[i]]);
        dem_force_records(d, i, i + 1);
    }
    return vmax2;
}

void dem_integrate_finish(dem_t *d, bool energy)
{
    if (energy) {
        /* 1/2 m v(n-1/2).v(n+1/2): the leapfrog's own kinetic energy at step n,
         * which it conserves exactly for linear springs. */
        double ke_sum = 0.0;
        for (size_t i = 0; i < d->nfree; i++)
            ke_sum += d->ke_term[i];
        d->energy.kinetic_j = 0.5 * ke_sum;
        d->energy.kinetic_real_j = 0.5 * ke_sum / d->cfg.mass_scale;
    }
    memcpy(d->gv_last, d->gv, sizeof d->gv_last);
    memcpy(d->gw_last, d->gw, sizeof d->gw_last);
}
