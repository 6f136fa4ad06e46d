/* dem_bond_vec.inc - the contact-bond pass 1 over VW lanes, for dem_force.c.
 *
 * Included once per vector width with VW (4 or 8), V (the vector type), VM
 * (its lane mask type), VN(name) (a name with the width in it) and
 * RECORDS_TO_LANES (dem_vec.h's loader of that width) defined; the C
 * template, so that one source gives every width. Eight bonds per iteration
 * whatever the width: bond k's strain terms go to lane k % 8, as in
 * bond_pass_c, so every width adds the same terms in the same order. */

VEC_INLINE V VN(load)(const double *p)
{
    V v;
    memcpy(&v, p, sizeof v); /* unaligned */
    return v;
}

VEC_INLINE void VN(store)(double *p, V v)
{
    memcpy(p, &v, sizeof v);
}

VEC_INLINE V VN(splat)(double x)
{
    V v;
#pragma GCC unroll 8
    for (int l = 0; l < VW; l++)
        v[l] = x;
    return v;
}

/* Lane by lane; the vectoriser makes it one sqrt instruction per register
 * (with -fno-math-errno, which the DEM flags set). */
VEC_INLINE V VN(sqrt)(V a)
{
    V r;
#pragma GCC unroll 8
    for (int l = 0; l < VW; l++)
        r[l] = __builtin_sqrt(a[l]);
    return r;
}

VEC_INLINE V VN(gather)(const double *a, const uint32_t *idx)
{
    V v;
#pragma GCC unroll 8
    for (int l = 0; l < VW; l++)
        v[l] = a[idx[l]];
    return v;
}

/* a where m is set, else +0. */
VEC_INLINE V VN(and)(V a, VM m)
{
    return (V)((VM)a & m);
}

VEC_INLINE int VN(any)(VM m)
{
    int64_t o = 0;
#pragma GCC unroll 8
    for (int l = 0; l < VW; l++)
        o |= m[l];
    return o != 0;
}

/* rec[DEM_OUT_STRIDE * l + c] = lanes[c][l]: VW bonds' records from eight
 * vectors of lanes (the transposes of the record loader, the other way). */
VEC_INLINE void VN(lanes_to_records)(const V lanes[8], double *rec)
{
#if VW == 4
    vd4 lo[4], hi[4];
    vd4_transpose(lanes, lo);
    vd4_transpose(lanes + 4, hi);
#pragma GCC unroll 4
    for (int l = 0; l < 4; l++) {
        VN(store)(rec + DEM_OUT_STRIDE * l, lo[l]);
        VN(store)(rec + DEM_OUT_STRIDE * l + 4, hi[l]);
    }
#else
    vd8 r[8];
    vd8_transpose(lanes, r);
#pragma GCC unroll 8
    for (int l = 0; l < 8; l++)
        VN(store)(rec + DEM_OUT_STRIDE * l, r[l]);
#endif
}

/* Pass 1 for bonds [k0, n), eight at a time; returns where it stopped (the
 * rest is the C pass's). */
VEC_INLINE size_t VN(bond_pass)(dem_bond_block_t *blk, const bond_pass_t *a, size_t k0, size_t n,
                                const bool strain)
{
    enum { GROUPS = 8 / VW };
    const V kn = VN(splat)(a->kn), ksdt = VN(splat)(a->ksdt), hdt = VN(splat)(a->hdt);
    const V one = VN(splat)(1.0);
    V acc_u2[GROUPS], acc_fs2[GROUPS];
    for (int g = 0; g < GROUPS; g++) {
        acc_u2[g] = strain ? VN(load)(a->su2 + VW * g) : VN(splat)(0.0);
        acc_fs2[g] = strain ? VN(load)(a->sfs2 + VW * g) : VN(splat)(0.0);
    }
    size_t k8 = k0;
    for (; k8 + 8 <= n; k8 += 8) {
#pragma GCC unroll 2
        for (int g = 0; g < GROUPS; g++) {
            const size_t k = k8 + (size_t)(VW * g);
            V pi[8], pj[8]; /* x y z vx vy vz wx wy of each bond's i and j */
            RECORDS_TO_LANES(a->ps, a->bi + k, pi);
            RECORDS_TO_LANES(a->ps, a->bj + k, pj);
            const V wzi = VN(gather)(a->wz, a->bi + k), wzj = VN(gather)(a->wz, a->bj + k);
            const V ex = pj[0] - pi[0], ey = pj[1] - pi[1], ez = pj[2] - pi[2];
            const V dist = VN(sqrt)(ex * ex + ey * ey + ez * ez), inv = one / dist;
            const V nx = ex * inv, ny = ey * inv, nz = ez * inv;
            const V ai = VN(load)(a->lever + k) * dist, aj = dist - ai;
            const V u = dist - VN(load)(a->rest + k), fn = kn * u;
            const V wxi = pi[6], wyi = pi[7], wxj = pj[6], wyj = pj[7];
            const V px = ai * wxi + aj * wxj, py = ai * wyi + aj * wyj, pz = ai * wzi + aj * wzj;
            const V vrx = (pj[3] - pi[3]) - (py * nz - pz * ny);
            const V vry = (pj[4] - pi[4]) - (pz * nx - px * nz);
            const V vrz = (pj[5] - pi[5]) - (px * ny - py * nx);
            const V vn = vrx * nx + vry * ny + vrz * nz;
            V fsx = VN(load)(a->sx + k), fsy = VN(load)(a->sy + k), fsz = VN(load)(a->sz + k);
            const V fsn = fsx * nx + fsy * ny + fsz * nz;
            fsx = fsx - fsn * nx;
            fsy = fsy - fsn * ny;
            fsz = fsz - fsn * nz;
            const V om = hdt * ((wxi + wxj) * nx + (wyi + wyj) * ny + (wzi + wzj) * nz);
            const V cx = ny * fsz - nz * fsy, cy = nz * fsx - nx * fsz, cz = nx * fsy - ny * fsx;
            fsx = fsx + (om * cx + ksdt * (vrx - vn * nx));
            fsy = fsy + (om * cy + ksdt * (vry - vn * ny));
            fsz = fsz + (om * cz + ksdt * (vrz - vn * nz));
            const V fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
            const V sn = VN(load)(a->sn + k), ss = VN(load)(a->ss + k);
            const VM tension = fn >= sn, flagged = tension | (fs2 >= ss * ss);
            if (VN(any)(flagged)) {
                for (unsigned l = 0; l < VW; l++)
                    if (flagged[l])
                        note_block_break(blk, k + l, tension[l] ? 1 : 2);
            }
            if (strain) { /* + 0 in the flagged lanes: the sums stay those of the C pass */
                acc_u2[g] = acc_u2[g] + VN(and)(u * u, ~flagged);
                acc_fs2[g] = acc_fs2[g] + VN(and)(fs2, ~flagged);
            }
            VN(store)(a->sx + k, fsx);
            VN(store)(a->sy + k, fsy);
            VN(store)(a->sz + k, fsz);
            /* The lanes turned into the bonds' records, Fx Fy Fz ai qx qy qz aj. */
            const V out[8] = { fn * nx + fsx,       fn * ny + fsy,       fn * nz + fsz,
                               ai,                  ny * fsz - nz * fsy, nz * fsx - nx * fsz,
                               nx * fsy - ny * fsx, aj };
            VN(lanes_to_records)(out, a->out + DEM_OUT_STRIDE * k);
        }
    }
    if (strain) {
        for (int g = 0; g < GROUPS; g++) {
            VN(store)(a->su2 + VW * g, acc_u2[g]);
            VN(store)(a->sfs2 + VW * g, acc_fs2[g]);
        }
    }
    return k8;
}

/* Records [i0, i1) from the arrays, VW spheres at a time through the same
 * transposes, the rest one by one. */
VEC_INLINE void VN(records)(dem_t *d, size_t i0, size_t i1)
{
    double *restrict ps = d->ps;
    const double *const src[8] = { d->x, d->y, d->z, d->vx, d->vy, d->vz, d->wx, d->wy };
    size_t i = i0;
    for (; i + 4 <= i1; i += 4) {
#pragma GCC unroll 2
        for (int half = 0; half < 2; half++) {
            vd4 lanes[4], rec[4];
#pragma GCC unroll 4
            for (int c = 0; c < 4; c++)
                memcpy(&lanes[c], src[4 * half + c] + i, sizeof lanes[c]);
            vd4_transpose(lanes, rec);
#pragma GCC unroll 4
            for (int l = 0; l < 4; l++) /* records are 64-byte aligned */
                *(vd4 *)__builtin_assume_aligned(ps + DEM_PS_STRIDE * (i + (size_t)l) + 4 * half,
                                                 32) = rec[l];
        }
    }
    for (; i < i1; i++)
        for (int c = 0; c < 8; c++)
            ps[DEM_PS_STRIDE * i + c] = src[c][i];
}
