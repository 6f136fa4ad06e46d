/* analysis.c - peak, break, modulus, toe, yield and strain results (see analysis.h). */
#include "analysis.h"
#include "acquire.h" /* ACQ_FILTER_LEN: the filtered force's delay */
#include "fixed.h"   /* fx_div_round_sat, fx_sat_i32 */

/* The filtered force is the mean of the last ACQ_FILTER_LEN samples, so it
 * belongs to the instant (ACQ_FILTER_LEN - 1) / 2 samples back: the mean of
 * the extensions ACQ_FILTER_LEN / 2 and ACQ_FILTER_LEN / 2 - 1 back. */
_Static_assert(ACQ_FILTER_LEN % 2 == 0 && ACQ_FILTER_LEN / 2 < ANALYSIS_HISTORY, "filter delay within the history");
_Static_assert((ANALYSIS_HISTORY & (ANALYSIS_HISTORY - 1)) == 0, "history a power of two");

void analysis_init(analysis_t *a, const analysis_cfg_t *cfg)
{
    *a = (analysis_t){ 0 };
    a->cfg = *cfg;
}

void analysis_configure(analysis_t *a, const analysis_cfg_t *cfg)
{
    a->cfg = *cfg;
}

analysis_cfg_status_t analysis_window_check(int32_t strain_lo_ppm, int32_t strain_hi_ppm, int32_t force_lo_mN,
                                            int32_t force_hi_mN)
{
    if (strain_lo_ppm >= strain_hi_ppm)
        return ANALYSIS_CFG_STRAIN_WINDOW;
    if (force_lo_mN >= force_hi_mN)
        return ANALYSIS_CFG_FORCE_WINDOW;
    return ANALYSIS_CFG_OK;
}

analysis_cfg_status_t analysis_cfg_check(const analysis_cfg_t *cfg)
{
    if (cfg->modulus_method < ANALYSIS_MODULUS_CHORD || cfg->modulus_method > ANALYSIS_MODULUS_FORCE_WINDOW)
        return ANALYSIS_CFG_METHOD;
    return analysis_window_check(cfg->strain_lo_ppm, cfg->strain_hi_ppm, cfg->force_lo_mN, cfg->force_hi_mN);
}

bool analysis_cfg_equal(const analysis_cfg_t *a, const analysis_cfg_t *b)
{
    return a->neck_width_um == b->neck_width_um && a->thickness_um == b->thickness_um &&
           a->gauge_length_um == b->gauge_length_um && a->capacity_N == b->capacity_N &&
           a->verified_min_pct_x100 == b->verified_min_pct_x100 &&
           a->compliance_nm_per_kN == b->compliance_nm_per_kN && a->activation_mN == b->activation_mN &&
           a->modulus_method == b->modulus_method && a->strain_lo_ppm == b->strain_lo_ppm &&
           a->strain_hi_ppm == b->strain_hi_ppm && a->force_lo_mN == b->force_lo_mN &&
           a->force_hi_mN == b->force_hi_mN && a->toe_compensation == b->toe_compensation &&
           a->yield_dip_pct_x100 == b->yield_dip_pct_x100 && a->yield_offset_ppm == b->yield_offset_ppm;
}

/* um * ppm / 1000 = nm; int64, any int32 inputs */
static int32_t strain_to_nm(int32_t gauge_length_um, int32_t ppm)
{
    return fx_div_round_sat((int64_t)gauge_length_um * ppm, 1000);
}

void analysis_begin(analysis_t *a, uint32_t tick)
{
    analysis_cfg_t cfg = a->cfg;
    analysis_init(a, &cfg);
    a->running = true;
    a->start_tick = tick;
    rec_init(&a->rec, strain_to_nm(cfg.gauge_length_um, fx_sat_i32((int64_t)cfg.strain_hi_ppm + ANALYSIS_HEAD_EXTRA_PPM)),
             (int64_t)cfg.capacity_N * 1000);
}

/* The yield search: the running maximum of the filtered force once it has
 * passed the activation level, until it is followed by a dip of
 * YIELD_DIP_PCT_X100 of it (max - f >= max * pct_x100 / 10^4; both sides
 * below 2^32 * 10^4 < 2^46) that is also ANALYSIS_YIELD_NOISE_FACTOR times
 * the mean |second difference| of the raw force: the running maximum of a
 * noisy force sits a few sigma high, and on a 10 kN cell at 1 N a 2 % dip is
 * only 3.4 sigma of the filtered noise. For white noise of sigma,
 * E|F[i] - 2 F[i-1] + F[i-2]| = 1.95 sigma and the 8-sample mean has 0.354
 * sigma, so the factor 2 asks for 11 sigma of the filtered force; a straight
 * rise adds nothing to a second difference. Compared without a division:
 * dip * n >= 2 * sum, dip < 2^32, n < 2^24, sum < 2^24 * 2^34. */
static void yield_track(analysis_t *a, const analysis_sample_t *s)
{
    int32_t f = s->force_filt_mN;
    if (a->yield_found)
        return;
    if (a->hist_next >= 2 && a->noise_n < ANALYSIS_NOISE_SAMPLES_MAX) {
        int64_t f1 = a->hist[(a->hist_next - 1U) % ANALYSIS_HISTORY].force_mN;
        int64_t f2 = a->hist[(a->hist_next - 2U) % ANALYSIS_HISTORY].force_mN;
        int64_t d2 = (int64_t)s->force_mN - 2 * f1 + f2;
        a->noise_sum_mN += d2 < 0 ? -d2 : d2;
        a->noise_n++;
    }
    if (!a->yield_armed) {
        if (f <= a->cfg.activation_mN)
            return;
        a->yield_armed = true;
        a->ymax_mN = INT32_MIN;
    }
    if (f > a->ymax_mN) {
        a->ymax_mN = f;
        a->ymax_tick = s->tick;
        a->ymax_ext_nm = s->extension_nm;
        if (a->hist_next >= ACQ_FILTER_LEN / 2) {
            const analysis_sample_t *p = &a->hist[(a->hist_next - ACQ_FILTER_LEN / 2) % ANALYSIS_HISTORY];
            const analysis_sample_t *q = &a->hist[(a->hist_next - ACQ_FILTER_LEN / 2 + 1U) % ANALYSIS_HISTORY];
            a->ymax_ext_nm = (int32_t)(((int64_t)p->extension_nm + q->extension_nm) / 2);
        }
        return;
    }
    int64_t dip = (int64_t)a->ymax_mN - f;
    if (dip * 10000 >= (int64_t)a->ymax_mN * a->cfg.yield_dip_pct_x100 &&
        dip * a->noise_n >= ANALYSIS_YIELD_NOISE_FACTOR * a->noise_sum_mN) {
        a->yield_found = true;
        a->yield_tick = s->tick;
    }
}

/* The fall in progress: readings in a row in which the filtered force falls by
 * more than its noise. The filtered force is the mean of ACQ_FILTER_LEN raw
 * readings, so from one reading to the next it changes by (F[i] - F[i-8]) / 8:
 * sigma sqrt(2) / 8 for white noise of sigma = mean |second difference| / 1.95
 * (yield_track). A reading falls when the filtered force drops by more than
 * ANALYSIS_FALL_MIN_MN and by more than 4 of those sigmas, 0.362 mean |second
 * difference|: d * n * 11 >= 4 * sum (4.02 sigma), without a division; d <
 * 2^32, n < 2^24: both sides below 2^60. Per tick: one comparison, and the
 * sample before the fall copied when one starts. A box-car's difference is
 * over 8 raw readings, so one noisy reading does not end a fall. */
_Static_assert(ACQ_FILTER_LEN == 8, "the fall's noise factor 4 / 11 is for an 8-sample filter");
static void fall_track(analysis_t *a, const analysis_sample_t *s)
{
    if (a->hist_next == 0)
        return;
    uint32_t ip = a->hist_next - 1U;
    const analysis_sample_t *p = &a->hist[ip % ANALYSIS_HISTORY];
    int64_t d = (int64_t)p->force_filt_mN - s->force_filt_mN;
    bool falls = d > ANALYSIS_FALL_MIN_MN && d * a->noise_n * 11 >= 4 * a->noise_sum_mN;
    if (falls && !a->falling) {
        a->fall_index = ip;
        a->fall_from = *p;
    }
    a->falling = falls;
}

void analysis_sample(analysis_t *a, const analysis_sample_t *s)
{
    if (!a->running)
        return;
    if (a->samples == 0 || s->force_filt_mN > a->peak.force_filt_mN)
        a->peak = *s;
    analysis_sample_t *slot = &a->hist[a->hist_next % ANALYSIS_HISTORY];
    if (a->hist_next >= ANALYSIS_HISTORY) /* the oldest sample leaves the history for the record */
        rec_add(&a->rec, slot->extension_nm, slot->force_mN);
    yield_track(a, s);
    fall_track(a, s);
    *slot = *s;
    a->hist_next++;
    a->samples++;
}

void analysis_abort(analysis_t *a)
{
    a->running = false;
}

/* capacity N * pct_x100 / 10^4 of it, in mN: N * 1000 * pct_x100 / 10000. */
bool analysis_below_range(const analysis_cfg_t *cfg, int32_t force_mN)
{
    int64_t min_mN = (int64_t)cfg->capacity_N * cfg->verified_min_pct_x100 / 10;
    return (int64_t)force_mN < min_mN;
}

/* The running index (samples since the test began) of the sample before the largest one-reading fall of
 * the raw force in the history (the newest sample if there is no fall). */
static uint32_t break_index(const analysis_t *a)
{
    uint32_t n = a->hist_next < ANALYSIS_HISTORY ? a->hist_next : ANALYSIS_HISTORY;
    uint32_t best = a->hist_next - 1U;
    int64_t best_fall = 0;
    for (uint32_t i = a->hist_next - n; i + 1U < a->hist_next; i++) {
        const analysis_sample_t *p = &a->hist[i % ANALYSIS_HISTORY];
        const analysis_sample_t *q = &a->hist[(i + 1U) % ANALYSIS_HISTORY];
        int64_t fall = (int64_t)p->force_mN - q->force_mN;
        if (fall > best_fall) {
            best_fall = fall;
            best = i;
        }
    }
    return best;
}

static void put(analysis_t *a, proto_result_index_t i, int32_t value, uint8_t method, uint8_t quality)
{
    a->res[i] = (analysis_result_t){ value, method, (uint8_t)(quality | PROTO_QUALITY_VALID) };
}

/* Not valid: the method tried, and why not (quality without VALID). */
static void put_none(analysis_t *a, proto_result_index_t i, uint8_t method, uint8_t quality)
{
    a->res[i] = (analysis_result_t){ 0, method, (uint8_t)(quality & ~PROTO_QUALITY_VALID) };
}

static uint8_t force_quality(const analysis_t *a, int32_t force_mN)
{
    return analysis_below_range(&a->cfg, force_mN) ? PROTO_QUALITY_BELOW_RANGE : 0;
}

static int64_t area_um2(const analysis_cfg_t *c)
{
    return (int64_t)c->neck_width_um * c->thickness_um;
}

static void put_modulus(analysis_t *a, proto_result_index_t i, const mod_result_t *m, uint8_t method,
                        uint8_t quality)
{
    if (m->status != MOD_OK) {
        put_none(a, i, method, (uint8_t)(quality | (m->status == MOD_FEW_POINTS ? PROTO_QUALITY_FEW_POINTS : 0)));
        return;
    }
    put(a, i, fit_modulus_kPa(m->line.k_q40, a->rec.f_shift, a->cfg.gauge_length_um, area_um2(&a->cfg)), method,
        (uint8_t)(quality | force_quality(a, rec_force_to_mN(&a->rec, m->f_low))));
}

/* mN / (um * um) = 10^-3 N / 10^-12 m^2 = 10^9 Pa; force * 10^9 < 2^62. */
static int32_t stress_Pa(const analysis_t *a, int32_t force_mN)
{
    return fx_div_round_sat((int64_t)force_mN * 1000000000, area_um2(&a->cfg));
}

/* nm / (um * 1000) * 10^6 ppm = nm * 1000 / um */
static int32_t strain_ppm(const analysis_t *a, int32_t elongation_nm)
{
    return fx_div_round_sat((int64_t)elongation_nm * 1000, a->cfg.gauge_length_um);
}

/* How far a record point of 2^k samples may lie off a straight line: its
 * noise, ANALYSIS_BAND_SIGMAS sigma, plus 2 units of rounding. The raw
 * force's sigma is the mean |second difference| / 1.95 (yield_track); a
 * point's is that / sqrt(2^k), with 1/sqrt(2) = 181/256 for odd k. Products:
 * sum < 2^58 times 800 * 181 (128-bit in fit_scale); n * 195 * 256 < 2^40. */
static int32_t noise_band(const analysis_t *a, uint8_t k)
{
    if (a->noise_n == 0)
        return 2;
    int64_t num = ANALYSIS_BAND_SIGMAS * 100, den = 195;
    if (k & 1U) {
        num *= 181;
        den *= 256;
    }
    return fx_sat_i32(fit_scale(a->noise_sum_mN, num, a->rec.f_shift, (int64_t)a->noise_n * den, (uint8_t)(k / 2U)) + 2);
}

/* The end (exclusive) of the rise among the curve's points [0, count): just
 * past its largest force, or past the local-maximum yield when that came first. */
static uint16_t rise_end(const analysis_t *a, uint16_t count, bool local_yield)
{
    const rec_t *r = &a->rec;
    uint16_t end = 0;
    for (uint16_t i = 1; i < count; i++)
        if (r->pt[i].force > r->pt[end].force)
            end = i;
    end = (uint16_t)(end + 1U);
    if (local_yield) {
        uint16_t n = 0;
        while (n < count && r->pt[n].ext_nm <= a->ymax_ext_nm)
            n++;
        if (n < end)
            end = n;
    }
    return end;
}

/* The job's steps, in order; each but the methods' runs in a call of its own. */
enum {
    JOB_NONE,
    JOB_BREAK,          /* 1. the break point, the record completed */
    JOB_CURVE,          /* the curve, its noise bands, the rise */
    JOB_AUTO,           /* 2. the auto segment, a few units a tick */
    JOB_TOE,            /*    its toe; 3. the chord */
    JOB_REGRESSION,
    JOB_FORCE_WINDOW,
    JOB_MODULI,         /*    the four moduli, the selected one */
    JOB_YIELD,          /* 4. the offset yield, a few units a tick */
    JOB_PUT,            /* 4., 5. yield, peak and break results */
};

void analysis_finish_begin(analysis_t *a, uint8_t break_method)
{
    if (!a->running)
        return;
    a->running = false;
    a->final = false;
    for (uint32_t i = 0; i < PROTO_RES_COUNT; i++)
        a->res[i] = (analysis_result_t){ 0, PROTO_METHOD_NONE, 0 };
    a->job = (analysis_job_t){ .phase = JOB_BREAK, .break_method = break_method };
}

bool analysis_finishing(const analysis_t *a)
{
    return a->job.phase != JOB_NONE;
}

/* 1. the break point: the sample before the fall in progress, else before
 * the largest one-reading fall in the history; the history up to it
 * completes the record, and the curve ends with the last point that holds
 * no later sample (a fall longer than the history is in the record) */
static void job_break(analysis_t *a)
{
    analysis_job_t *j = &a->job;
    j->bi = a->falling ? a->fall_index : break_index(a);
    j->br = a->falling ? a->fall_from : a->hist[j->bi % ANALYSIS_HISTORY];
    uint32_t kept = a->hist_next < ANALYSIS_HISTORY ? a->hist_next : ANALYSIS_HISTORY;
    for (uint32_t i = a->hist_next - kept; i <= j->bi; i++)
        rec_add(&a->rec, a->hist[i % ANALYSIS_HISTORY].extension_nm, a->hist[i % ANALYSIS_HISTORY].force_mN);
    rec_flush(&a->rec);
    a->break_tick = j->br.tick;
    j->local_yield = a->yield_found && a->yield_tick <= j->br.tick;
}

/* 2. the steepest straight segment on the raw curve (its zero-force point
 * next), in windows of at most twice the ISO strain window (0.4 % at the
 * defaults) */
static void job_curve(analysis_t *a)
{
    analysis_job_t *j = &a->job;
    const analysis_cfg_t *c = &a->cfg;
    j->curve = (mod_curve_t){ .rec = &a->rec, .end = rec_points_through(&a->rec, j->bi + 1U),
                              .band_head = noise_band(a, a->rec.head_shift), .band_tail = noise_band(a, a->rec.shift) };
    int32_t auto_max_nm = strain_to_nm(c->gauge_length_um, fx_sat_i32(2 * ((int64_t)c->strain_hi_ppm - c->strain_lo_ppm)));
    mod_auto_begin(&j->m.seg, rise_end(a, j->curve.end, j->local_yield), auto_max_nm);
}

/* the toe offset and the toe compensation; 3. the chord, and the regression next */
static void job_toe(analysis_t *a)
{
    analysis_job_t *j = &a->job;
    const analysis_cfg_t *c = &a->cfg;
    const int32_t L0 = c->gauge_length_um;
    a->auto_seg = j->m.seg.result;
    j->xq = PROTO_QUALITY_CROSSHEAD | (c->compliance_nm_per_kN > 0 ? PROTO_QUALITY_COMPLIANCE : 0);
    a->zero_nm = 0;
    a->toe_detected = false;
    if (a->auto_seg.status == MOD_OK) {
        int32_t toe_nm = fit_x_at(&a->auto_seg.line, 0);
        /* a toe in the window: the straight run starts after its lower end,
         * and its line meets zero force after the preload's end (a curve
         * straight from the preload meets it before, by the preload's own
         * elongation) */
        a->toe_detected = a->auto_seg.x_start_nm > strain_to_nm(L0, c->strain_lo_ppm) && toe_nm > 0;
        put(a, PROTO_RES_TOE_OFFSET, toe_nm, PROTO_METHOD_TOE,
            (uint8_t)(j->xq | force_quality(a, rec_force_to_mN(&a->rec, a->auto_seg.f_low)) |
                      (a->toe_detected ? PROTO_QUALITY_TOE : 0)));
        if (c->toe_compensation == ANALYSIS_TOE_ALWAYS ||
            (c->toe_compensation == ANALYSIS_TOE_DETECTED && a->toe_detected)) {
            j->curve.toe = true;
            j->curve.toe_line = a->auto_seg.line;
            j->curve.x_join_nm = a->auto_seg.x_start_nm;
            a->zero_nm = toe_nm;
        }
    } else {
        put_none(a, PROTO_RES_TOE_OFFSET, PROTO_METHOD_TOE,
                 a->auto_seg.status == MOD_FEW_POINTS ? PROTO_QUALITY_FEW_POINTS : 0);
    }
    j->zq = (uint8_t)(j->xq | (j->curve.toe ? PROTO_QUALITY_TOE : 0)); /* measured from the zero */
    int32_t x1 = fx_sat_i32((int64_t)a->zero_nm + strain_to_nm(L0, c->strain_lo_ppm));
    int32_t x2 = fx_sat_i32((int64_t)a->zero_nm + strain_to_nm(L0, c->strain_hi_ppm));
    a->chord = mod_chord(&j->curve, x1, x2);
    mod_regression_begin(&j->m.fit, x1, x2);
}

/* the result of the method MODULUS_METHOD selects (job.sel_index) */
static const mod_result_t *selected(const analysis_t *a)
{
    switch (a->job.sel_index) {
    case PROTO_RES_MODULUS_REGRESSION: return &a->regression;
    case PROTO_RES_MODULUS_AUTO_SEGMENT: return &a->auto_seg;
    case PROTO_RES_MODULUS_FORCE_WINDOW: return &a->force_window;
    default: return &a->chord;
    }
}

/* the modulus by each method and the selected one; the offset yield next
 * where it is needed */
static bool job_moduli(analysis_t *a)
{
    analysis_job_t *j = &a->job;
    const analysis_cfg_t *c = &a->cfg;
    put_modulus(a, PROTO_RES_MODULUS_CHORD, &a->chord, PROTO_METHOD_CHORD, j->zq);
    put_modulus(a, PROTO_RES_MODULUS_REGRESSION, &a->regression, PROTO_METHOD_REGRESSION, j->zq);
    put_modulus(a, PROTO_RES_MODULUS_AUTO_SEGMENT, &a->auto_seg, PROTO_METHOD_AUTO_SEGMENT, j->xq);
    put_modulus(a, PROTO_RES_MODULUS_FORCE_WINDOW, &a->force_window, PROTO_METHOD_FORCE_WINDOW, j->zq);
    j->sel_index = PROTO_RES_MODULUS_CHORD;
    switch (c->modulus_method) {
    case ANALYSIS_MODULUS_REGRESSION: j->sel_index = PROTO_RES_MODULUS_REGRESSION; break;
    case ANALYSIS_MODULUS_AUTO_SEGMENT: j->sel_index = PROTO_RES_MODULUS_AUTO_SEGMENT; break;
    case ANALYSIS_MODULUS_FORCE_WINDOW: j->sel_index = PROTO_RES_MODULUS_FORCE_WINDOW; break;
    default: break;
    }
    a->res[PROTO_RES_MODULUS] = a->res[j->sel_index];
    /* 4. yield: the local maximum, else the offset line */
    const mod_result_t *sel = selected(a);
    if (j->local_yield || sel->status != MOD_OK)
        return false;
    mod_offset_begin(&j->m.off, &sel->line, strain_to_nm(c->gauge_length_um, c->yield_offset_ppm), sel->x_start_nm);
    return true;
}

/* 4. the yield results, 5. peak and break */
static void job_put(analysis_t *a)
{
    const analysis_job_t *j = &a->job;
    const mod_result_t *sel = selected(a);
    const bool local_yield = j->local_yield;
    const uint8_t zq = j->zq;
    bool have_yield = false;
    int32_t y_nm = 0, y_mN = 0;
    uint8_t y_method = local_yield ? PROTO_METHOD_LOCAL_MAXIMUM : PROTO_METHOD_OFFSET;
    uint8_t yq = zq; /* the offset yield depends on strain too */
    if (local_yield) {
        have_yield = true;
        y_nm = a->ymax_ext_nm;
        y_mN = a->ymax_mN;
        yq = 0;
    } else if (j->m.off.found) { /* where the offset ran: JOB_MODULI cleared it otherwise */
        have_yield = true;
        y_nm = j->m.off.x_nm;
        y_mN = rec_force_to_mN(&a->rec, j->m.off.f);
    }
    if (have_yield) {
        put(a, PROTO_RES_YIELD_STRESS, stress_Pa(a, y_mN), y_method, (uint8_t)(yq | force_quality(a, y_mN)));
        put(a, PROTO_RES_FORCE_AT_YIELD, y_mN, y_method, force_quality(a, y_mN));
        put(a, PROTO_RES_STRAIN_AT_YIELD, strain_ppm(a, y_nm - a->zero_nm), y_method, zq);
        put(a, PROTO_RES_ELONGATION_AT_YIELD, y_nm - a->zero_nm, y_method, zq);
    } else {
        uint8_t why = (!local_yield && sel->status == MOD_FEW_POINTS) ? PROTO_QUALITY_FEW_POINTS : 0;
        put_none(a, PROTO_RES_YIELD_STRESS, y_method, why);
        put_none(a, PROTO_RES_FORCE_AT_YIELD, y_method, why);
        put_none(a, PROTO_RES_STRAIN_AT_YIELD, y_method, why);
        put_none(a, PROTO_RES_ELONGATION_AT_YIELD, y_method, why);
    }

    const analysis_sample_t *pk = &a->peak;
    const analysis_sample_t *br = &j->br;
    uint8_t fq = force_quality(a, pk->force_filt_mN);
    put(a, PROTO_RES_PEAK_FORCE, pk->force_filt_mN, PROTO_METHOD_MAXIMUM, fq);
    put(a, PROTO_RES_TENSILE_STRENGTH, stress_Pa(a, pk->force_filt_mN), PROTO_METHOD_PEAK_OVER_AREA, fq);
    put(a, PROTO_RES_POSITION_AT_PEAK, pk->position_nm, PROTO_METHOD_MAXIMUM, 0);
    put(a, PROTO_RES_ELONGATION_AT_PEAK, fx_sub_sat(pk->extension_nm, a->zero_nm), PROTO_METHOD_MAXIMUM, zq);
    /* the filtered force of the break point: on the same footing as the peak,
     * so never above it (the raw one carries +/-20 mN of noise) */
    put(a, PROTO_RES_FORCE_AT_BREAK, br->force_filt_mN, j->break_method, fq);
    int32_t elong_nm = fx_sub_sat(br->extension_nm, a->zero_nm);
    put(a, PROTO_RES_ELONGATION_AT_BREAK, elong_nm, PROTO_METHOD_AT_BREAK, zq);
    put(a, PROTO_RES_STRAIN_AT_BREAK, strain_ppm(a, elong_nm), PROTO_METHOD_AT_BREAK, zq);
    put(a, PROTO_RES_TEST_TIME, (int32_t)(br->tick - a->start_tick), PROTO_METHOD_CLOCK, 0);
}

/* The steps between the methods: each at the start of a call only, so that
 * a call does one of them or a budget's worth of a method's units. */
static bool job_fixed_step(uint8_t phase)
{
    return phase != JOB_AUTO && phase != JOB_REGRESSION && phase != JOB_FORCE_WINDOW && phase != JOB_YIELD;
}

/* One step between the methods; true when it finished the job. */
static bool job_fixed(analysis_t *a)
{
    analysis_job_t *j = &a->job;
    switch (j->phase) {
    case JOB_BREAK:
        if (a->samples == 0) /* a break before any sample: nothing measured, all quality 0 */
            break;
        job_break(a);
        j->phase = JOB_CURVE;
        return false;
    case JOB_CURVE:
        job_curve(a);
        j->phase = JOB_AUTO;
        return false;
    case JOB_TOE:
        job_toe(a);
        j->phase = JOB_REGRESSION;
        return false;
    case JOB_MODULI:
        if (job_moduli(a)) {
            j->phase = JOB_YIELD;
        } else {
            j->m.off = (mod_offset_t){ 0 }; /* no offset yield */
            j->phase = JOB_PUT;
        }
        return false;
    default: /* JOB_PUT */
        job_put(a);
        break;
    }
    j->phase = JOB_NONE;
    a->final = true;
    return true;
}

/* A method's units, at most about *budget of them. */
static void job_method(analysis_t *a, uint32_t *budget)
{
    analysis_job_t *j = &a->job;
    switch (j->phase) {
    case JOB_AUTO:
        if (mod_auto_step(&j->m.seg, &j->curve, budget))
            j->phase = JOB_TOE;
        break;
    case JOB_REGRESSION:
        if (mod_fit_step(&j->m.fit, &j->curve, budget)) {
            a->regression = j->m.fit.result;
            mod_force_window_begin(&j->m.fit, rec_force_from_mN(&a->rec, a->cfg.force_lo_mN),
                                   rec_force_from_mN(&a->rec, a->cfg.force_hi_mN));
            j->phase = JOB_FORCE_WINDOW;
        }
        break;
    case JOB_FORCE_WINDOW:
        if (mod_fit_step(&j->m.fit, &j->curve, budget)) {
            a->force_window = j->m.fit.result;
            j->phase = JOB_MODULI;
        }
        break;
    default: /* JOB_YIELD */
        if (mod_offset_step(&j->m.off, &j->curve, budget))
            j->phase = JOB_PUT;
        break;
    }
}

bool analysis_finish_step(analysis_t *a, uint32_t budget)
{
    const uint32_t full = budget;
    a->job.curve.rec = &a->rec;
    while (a->job.phase != JOB_NONE && budget > 0) {
        if (!job_fixed_step(a->job.phase)) {
            job_method(a, &budget);
            continue;
        }
        if (budget != full)
            return false; /* in the next call */
        if (job_fixed(a))
            return true;
        budget = 0;
    }
    return false;
}

void analysis_finish(analysis_t *a, uint8_t break_method)
{
    analysis_finish_begin(a, break_method);
    while (analysis_finishing(a) && !analysis_finish_step(a, UINT32_MAX)) {
    }
}
