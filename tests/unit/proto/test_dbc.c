/* test_dbc.c - docs/tensile.dbc and the codec table describe the same bus.
 *
 * The DBC is parsed here by a parser of the test's own (not the codec's), then
 * every message and signal is checked against proto_messages[] field by field,
 * and values are carried both ways: codec-encoded frames decoded with the DBC's
 * layout, and DBC-laid-out frames decoded with the codec. */
#include <stdarg.h>           /* cmocka */
#include <stddef.h>           /* cmocka */
#include <setjmp.h>           /* cmocka */
#include <cmocka.h>
#include <stdint.h>           /* uint64_t */
#include <stdio.h>            /* fopen, fgets, sscanf */
#include <stdlib.h>           /* strtod, getenv */
#include <string.h>           /* strcmp, strchr */
#include <math.h>             /* llround, fabs */
#include "proto/proto.h"      /* proto_messages, codec */
#include "proto/proto_text.h" /* the table's names, factors, units */
#include "firmware/params.h"  /* param_table: the SDO objects */
#include "tests/test_util.h"  /* assert_near */

#define MAX_MSG 32
#define MAX_SIG 64

typedef struct {
    char name[48];
    int start, length, is_signed, mux; /* mux: -1 plain, -2 switch, else value */
    double factor, offset, min, max;
    char unit[16];
} dbc_signal_t;

typedef struct {
    unsigned id;
    char name[48], sender[24];
    int dlc, signal_count;
    dbc_signal_t signals[MAX_SIG];
} dbc_message_t;

static dbc_message_t dbc[MAX_MSG];
static int dbc_count;

static const char *dbc_path(void)
{
    const char *p = getenv("TENSILE_DBC");
    return p ? p : "docs/tensile.dbc";
}

static int parse_dbc(void)
{
    FILE *f = fopen(dbc_path(), "r");
    if (!f)
        return -1;
    char line[4096];
    dbc_message_t *cur = NULL;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "BO_ ", 4) == 0) {
            assert_true(dbc_count < MAX_MSG);
            cur = &dbc[dbc_count++];
            memset(cur, 0, sizeof *cur);
            int n = sscanf(line, "BO_ %u %47[^:]: %d %23s", &cur->id, cur->name, &cur->dlc, cur->sender);
            assert_int_equal(n, 4);
        } else if (strncmp(line, " SG_ ", 5) == 0) {
            assert_non_null(cur);
            assert_true(cur->signal_count < MAX_SIG);
            dbc_signal_t *s = &cur->signals[cur->signal_count++];
            char muxtok[8] = "";
            char sign;
            /* " SG_ Name [M|mN] : start|len@1+ (factor,offset) [min|max] "unit" receivers" */
            char *colon = strchr(line, ':');
            assert_non_null(colon);
            int n = sscanf(line, " SG_ %47s %7s", s->name, muxtok);
            assert_true(n >= 1);
            s->mux = -1;
            if (muxtok[0] == 'M')
                s->mux = -2;
            else if (muxtok[0] == 'm')
                s->mux = atoi(muxtok + 1);
            n = sscanf(colon + 1, " %d|%d@1%c (%lf,%lf) [%lf|%lf] \"%15[^\"]\"", &s->start, &s->length,
                       &sign, &s->factor, &s->offset, &s->min, &s->max, s->unit);
            if (n == 7) /* empty unit */
                s->unit[0] = '\0';
            else
                assert_int_equal(n, 8);
            s->is_signed = sign == '-';
        } else if (line[0] != ' ') {
            cur = NULL;
        }
    }
    fclose(f);
    return 0;
}

static int setup(void **state)
{
    (void)state;
    dbc_count = 0;
    return parse_dbc();
}

static const dbc_message_t *dbc_find(unsigned id)
{
    for (int i = 0; i < dbc_count; i++)
        if (dbc[i].id == id)
            return &dbc[i];
    return NULL;
}

/* Every table message is in the DBC with the same signals, and nothing more;
 * a PROTO_MUX_OBJECT signal (SDO data) is, in the DBC, one signal per object
 * of the controller's dictionary (test_sdo_parameters_in_the_dbc checks them). */
static void test_table_matches_dbc(void **state)
{
    (void)state;
    assert_int_equal(dbc_count, (int)proto_message_count);
    for (uint32_t m = 0; m < proto_message_count; m++) {
        const proto_message_t *pm = &proto_messages[m];
        const proto_message_text_t *pt = proto_message_text(pm);
        const dbc_message_t *dm = dbc_find(pm->id);
        assert_non_null(dm);
        assert_non_null(pt);
        assert_string_equal(dm->name, pt->name);
        assert_int_equal(dm->dlc, pm->dlc);
        assert_string_equal(dm->sender, pt->sender);
        int d = 0; /* the DBC's signal */
        for (int i = 0; i < pm->signal_count; i++) {
            const proto_signal_t *ps = &pm->signals[i];
            const proto_signal_text_t *pst = &pt->signals[i];
            if (ps->mux == PROTO_MUX_OBJECT) {
                for (int p = 0; p < PARAM_COUNT; p++, d++) {
                    assert_true(d < dm->signal_count);
                    assert_int_equal(dm->signals[d].mux, param_table[p].od_index);
                    assert_int_equal(dm->signals[d].start, ps->start_bit);
                    assert_int_equal(dm->signals[d].length, ps->length);
                }
                continue;
            }
            assert_true(d < dm->signal_count);
            const dbc_signal_t *ds = &dm->signals[d++];
            assert_string_equal(ds->name, pst->name);
            assert_int_equal(ds->start, ps->start_bit);
            assert_int_equal(ds->length, ps->length);
            assert_int_equal(ds->is_signed, ps->is_signed);
            assert_int_equal(ds->mux, ps->mux);
            /* the factor's text is the DBC's, and the number is that text's */
            assert_near(ds->factor, strtod(pst->factor_text, NULL), 1e-15);
            assert_true(pst->factor == strtod(pst->factor_text, NULL));
            assert_near(ds->offset, 0.0, 0.0);
            assert_string_equal(ds->unit, pst->unit);
            /* the DBC's range is the raw range times the factor */
            double raw_min = ps->is_signed ? -(double)(1ULL << (ps->length - 1)) : 0.0;
            double raw_max = ps->is_signed ? (double)((1ULL << (ps->length - 1)) - 1)
                                           : (double)((1ULL << ps->length) - 1);
            assert_true(ds->min >= raw_min * ds->factor - 1e-9);
            assert_true(ds->max <= raw_max * ds->factor + 1e-9);
            /* signals stay inside the frame */
            assert_true(ps->start_bit + ps->length <= 8 * pm->dlc);
        }
        assert_int_equal(d, dm->signal_count);
    }
}

/* The DBC's own reading of a frame: Intel bit order, sign extension, factor. */
static double dbc_decode(const dbc_signal_t *s, const struct can_frame *f)
{
    uint64_t payload = 0;
    for (int b = 0; b < f->can_dlc; b++)
        payload |= (uint64_t)f->data[b] << (8 * b);
    uint64_t raw = (payload >> s->start) & ((s->length == 64) ? ~0ULL : ((1ULL << s->length) - 1));
    int64_t value = (int64_t)raw;
    if (s->is_signed && (raw >> (s->length - 1)) & 1)
        value -= (int64_t)1 << s->length;
    return (double)value * s->factor + s->offset;
}

static void dbc_encode(const dbc_signal_t *s, double physical, uint8_t *data)
{
    int64_t raw = llround((physical - s->offset) / s->factor);
    uint64_t bits = (uint64_t)raw & ((1ULL << s->length) - 1);
    for (int i = 0; i < s->length; i++)
        if (bits >> i & 1)
            data[(s->start + i) / 8] |= (uint8_t)(1U << ((s->start + i) % 8));
}

static const dbc_signal_t *dbc_sig(const dbc_message_t *m, const char *name, int mux)
{
    for (int i = 0; i < m->signal_count; i++)
        if (strcmp(m->signals[i].name, name) == 0 && (mux < 0 || m->signals[i].mux == mux))
            return &m->signals[i];
    fail_msg("signal %s not in DBC message %s", name, m->name);
    return NULL;
}

static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state >> 16);
}

/* codec -> DBC: typed encoders, read back with the DBC's layout. */
static void test_codec_to_dbc(void **state)
{
    (void)state;
    for (int round = 0; round < 200; round++) {
        struct can_frame f;
        proto_telem_force_t tf = { (int32_t)rnd(), (uint16_t)rnd(), (uint8_t)rnd(), (uint8_t)(rnd() % 10) };
        proto_encode_telem_force(&f, &tf);
        const dbc_message_t *m = dbc_find(f.can_id);
        assert_near(dbc_decode(dbc_sig(m, "Force", -1), &f), tf.force_mN * 0.001, 1e-9);
        assert_near(dbc_decode(dbc_sig(m, "SampleTime", -1), &f), tf.time_ms * 0.001, 1e-9);
        assert_near(dbc_decode(dbc_sig(m, "TelemetrySeq", -1), &f), tf.seq, 0);
        assert_near(dbc_decode(dbc_sig(m, "State", -1), &f), tf.state, 0);

        proto_telem_motion_t tm = { (int32_t)rnd(), (int32_t)rnd() };
        proto_encode_telem_motion(&f, &tm);
        m = dbc_find(f.can_id);
        assert_near(dbc_decode(dbc_sig(m, "Position", -1), &f), tm.position_nm * 1e-6, 1e-9);
        assert_near(dbc_decode(dbc_sig(m, "Extension", -1), &f), tm.extension_nm * 1e-6, 1e-9);

        proto_sensor_t se = { (int32_t)rnd(), (int32_t)(rnd() % 16777216) - 8388608, (uint8_t)(rnd() & 15),
                              (uint8_t)(rnd() & 15) };
        proto_encode_sensor(&f, &se);
        m = dbc_find(f.can_id);
        assert_near(dbc_decode(dbc_sig(m, "EncoderCounts", -1), &f), se.encoder_counts, 0);
        assert_near(dbc_decode(dbc_sig(m, "AdcCounts", -1), &f), se.adc_counts, 0);
        assert_near(dbc_decode(dbc_sig(m, "Inputs", -1), &f), se.inputs, 0);
        assert_near(dbc_decode(dbc_sig(m, "SensorSeq", -1), &f), se.seq, 0);

        proto_drive_cmd_t dc = { (int32_t)rnd(), rnd() & 1, (uint8_t)rnd() };
        proto_encode_drive_cmd(&f, &dc);
        m = dbc_find(f.can_id);
        assert_near(dbc_decode(dbc_sig(m, "Velocity", -1), &f), dc.velocity_nm_per_s * 1e-6, 1e-9);
        assert_near(dbc_decode(dbc_sig(m, "Enable", -1), &f), dc.enable, 0);
        assert_near(dbc_decode(dbc_sig(m, "DriveSeq", -1), &f), dc.seq, 0);

        proto_status_t st = { (uint8_t)(rnd() % 10), (uint8_t)rnd(), (uint16_t)rnd(), rnd() };
        proto_encode_status(&f, &st);
        m = dbc_find(f.can_id);
        assert_near(dbc_decode(dbc_sig(m, "State", -1), &f), st.state, 0);
        assert_near(dbc_decode(dbc_sig(m, "Flags", -1), &f), st.flags, 0);
        assert_near(dbc_decode(dbc_sig(m, "FaultCode", -1), &f), st.fault_code, 0);
        assert_near(dbc_decode(dbc_sig(m, "Tick", -1), &f), st.tick * 0.001, 1e-6);

        proto_emcy_t em = { (uint16_t)rnd(), (uint8_t)rnd(), (uint8_t)rnd(), (int32_t)rnd() };
        proto_encode_emcy(&f, PROTO_NODE_CONTROLLER, &em);
        m = dbc_find(f.can_id);
        assert_near(dbc_decode(dbc_sig(m, "ErrorCode", -1), &f), em.code, 0);
        assert_near(dbc_decode(dbc_sig(m, "FaultValue", -1), &f), em.value, 0);

        proto_result_t r = { (uint8_t)(rnd() % PROTO_RES_COUNT), (uint8_t)(rnd() % PROTO_METHOD_COUNT),
                             (uint8_t)(rnd() & PROTO_QUALITY_MASK), (int32_t)rnd(), (uint8_t)rnd(), (uint8_t)rnd() };
        proto_encode_result(&f, &r);
        m = dbc_find(f.can_id);
        assert_near(dbc_decode(dbc_sig(m, "ResultIndex", -1), &f), r.index, 0);
        assert_near(dbc_decode(dbc_sig(m, "Method", -1), &f), r.method, 0);
        assert_near(dbc_decode(dbc_sig(m, "Quality", -1), &f), r.quality, 0);
        assert_near(dbc_decode(dbc_sig(m, "ResultTotal", -1), &f), r.total, 0);
        assert_near(dbc_decode(dbc_sig(m, "ResultSetSeq", -1), &f), r.set_seq, 0);
        /* the value is the signal multiplexed for this index, with its factor */
        const dbc_signal_t *vs = NULL;
        for (int i = 0; i < m->signal_count; i++)
            if (m->signals[i].mux == r.index)
                vs = &m->signals[i];
        assert_non_null(vs);
        assert_string_equal(vs->name,
                            proto_signal_text(proto_message_find(PROTO_ID_RESULT), (uint8_t)(3 + r.index))->name);
        assert_near(dbc_decode(vs, &f), r.value * vs->factor, fabs(vs->factor) * 1e-6);
    }
}

/* DBC -> codec: frames laid out by the DBC, decoded by the typed decoders. */
static void test_dbc_to_codec(void **state)
{
    (void)state;
    for (int round = 0; round < 200; round++) {
        struct can_frame f = { 0 };
        const dbc_message_t *m = dbc_find(PROTO_ID_SENSOR);
        f.can_id = m->id;
        f.can_dlc = (uint8_t)m->dlc;
        int32_t enc = (int32_t)rnd(), adc = (int32_t)(rnd() % 16777216) - 8388608;
        uint8_t in = rnd() & 15, seq = rnd() & 15;
        dbc_encode(dbc_sig(m, "EncoderCounts", -1), enc, f.data);
        dbc_encode(dbc_sig(m, "AdcCounts", -1), adc, f.data);
        dbc_encode(dbc_sig(m, "Inputs", -1), in, f.data);
        dbc_encode(dbc_sig(m, "SensorSeq", -1), seq, f.data);
        proto_sensor_t se;
        assert_int_equal(proto_decode_sensor(&f, &se), PROTO_OK);
        assert_int_equal(se.encoder_counts, enc);
        assert_int_equal(se.adc_counts, adc);
        assert_int_equal(se.inputs, in);
        assert_int_equal(se.seq, seq);

        memset(&f, 0, sizeof f);
        m = dbc_find(PROTO_ID_DRIVE_CMD);
        f.can_id = m->id;
        f.can_dlc = (uint8_t)m->dlc;
        int32_t v_nm_per_s = (int32_t)rnd() / 4;
        dbc_encode(dbc_sig(m, "Velocity", -1), v_nm_per_s * 1e-6, f.data);
        dbc_encode(dbc_sig(m, "Enable", -1), 1, f.data);
        dbc_encode(dbc_sig(m, "DriveSeq", -1), 77, f.data);
        proto_drive_cmd_t dc;
        assert_int_equal(proto_decode_drive_cmd(&f, &dc), PROTO_OK);
        assert_int_equal(dc.velocity_nm_per_s, v_nm_per_s);
        assert_true(dc.enable);
        assert_int_equal(dc.seq, 77);

        memset(&f, 0, sizeof f);
        m = dbc_find(PROTO_ID_HOST_CMD);
        f.can_id = m->id;
        f.can_dlc = (uint8_t)m->dlc;
        uint8_t cmd = (uint8_t)(1 + rnd() % 7);
        int32_t arg = (int32_t)rnd();
        dbc_encode(dbc_sig(m, "Command", -1), cmd, f.data);
        dbc_encode(dbc_sig(m, "Argument", -1), arg, f.data);
        proto_host_cmd_t hc;
        assert_int_equal(proto_decode_host_cmd(&f, &hc), PROTO_OK);
        assert_int_equal(hc.command, cmd);
        assert_int_equal(hc.argument, arg);

        memset(&f, 0, sizeof f);
        m = dbc_find(PROTO_ID_RESULT);
        f.can_id = m->id;
        f.can_dlc = (uint8_t)m->dlc;
        uint8_t index = (uint8_t)(rnd() % PROTO_RES_COUNT);
        const dbc_signal_t *vs = NULL;
        for (int i = 0; i < m->signal_count; i++)
            if (m->signals[i].mux == index)
                vs = &m->signals[i];
        assert_non_null(vs); /* the DBC has a value signal for every result index */
        int32_t raw = (int32_t)rnd() / 2;
        uint8_t method = (uint8_t)(rnd() % PROTO_METHOD_COUNT), quality = (uint8_t)(rnd() & PROTO_QUALITY_MASK);
        dbc_encode(dbc_sig(m, "ResultIndex", -1), index, f.data);
        dbc_encode(dbc_sig(m, "Method", -1), method, f.data);
        dbc_encode(dbc_sig(m, "Quality", -1), quality, f.data);
        dbc_encode(vs, raw * vs->factor, f.data);
        dbc_encode(dbc_sig(m, "ResultTotal", -1), PROTO_RES_COUNT, f.data);
        proto_result_t r;
        assert_int_equal(proto_decode_result(&f, &r), PROTO_OK);
        assert_int_equal(r.index, index);
        assert_int_equal(r.method, method);
        assert_int_equal(r.quality, quality);
        assert_int_equal(r.value, raw);
        assert_int_equal(r.total, PROTO_RES_COUNT);
    }
}

/* The DBC's value table of a signal: "VAL_ id Name v "text" v "text" ... ;".
 * Returns how many pairs; names[v - base] gets each text (base <= v < base + max). */
static int dbc_values_wide(unsigned id, const char *signal, int base, char names[][32], int max)
{
    FILE *f = fopen(dbc_path(), "r");
    assert_non_null(f);
    char line[4096], head[64];
    int pairs = 0;
    snprintf(head, sizeof head, "VAL_ %u %s ", id, signal);
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, head, strlen(head)) != 0)
            continue;
        const char *p = line + strlen(head);
        int v, used;
        char text[32];
        while (sscanf(p, "%d \"%31[^\"]\"%n", &v, text, &used) == 2) {
            assert_true(v >= base && v < base + max);
            snprintf(names[v - base], sizeof names[v - base], "%s", text);
            pairs++;
            p += used;
        }
    }
    fclose(f);
    return pairs;
}

static int dbc_values(unsigned id, const char *signal, char names[][32], int max)
{
    return dbc_values_wide(id, signal, 0, names, max);
}

/* Result indices and methods: the DBC names every value the codec has, with
 * the codec's names, and its ranges end at the last one. */
static void test_result_names_and_ranges(void **state)
{
    (void)state;
    char names[64][32];
    assert_int_equal(dbc_values(PROTO_ID_RESULT, "ResultIndex", names, 64), PROTO_RES_COUNT);
    for (int i = 0; i < PROTO_RES_COUNT; i++)
        assert_string_equal(names[i], proto_result_name((uint8_t)i));
    assert_int_equal(dbc_values(PROTO_ID_RESULT, "Method", names, 64), PROTO_METHOD_COUNT);
    for (int i = 0; i < PROTO_METHOD_COUNT; i++)
        assert_string_equal(names[i], proto_method_name((uint8_t)i));
    const dbc_message_t *m = dbc_find(PROTO_ID_RESULT);
    assert_near(dbc_sig(m, "ResultIndex", -1)->max, PROTO_RES_COUNT - 1, 0);
    assert_near(dbc_sig(m, "Method", -1)->max, PROTO_METHOD_COUNT - 1, 0);
    assert_near(dbc_sig(m, "Quality", -1)->max, PROTO_QUALITY_MASK, 0);
    /* every index has its own value signal, named in the codec's table */
    for (int i = 0; i < PROTO_RES_COUNT; i++) {
        int found = 0;
        for (int k = 0; k < m->signal_count; k++)
            found += m->signals[k].mux == i;
        assert_int_equal(found, 1);
    }
}

/* The DBC's reading of a multiplexed frame: the multiplexor's raw value picks
 * the one signal multiplexed for it (NULL when none is). */
static const dbc_signal_t *dbc_muxed(const dbc_message_t *m, const struct can_frame *f)
{
    const dbc_signal_t *sw = NULL;
    for (int i = 0; i < m->signal_count; i++)
        if (m->signals[i].mux == -2)
            sw = &m->signals[i];
    if (sw == NULL)
        return NULL;
    int value = (int)dbc_decode(sw, f);
    for (int i = 0; i < m->signal_count; i++)
        if (m->signals[i].mux == value && m->signals[i].mux >= 0)
            return &m->signals[i];
    return NULL;
}

/* The SDO messages, multiplexed by SdoIndex: one signal per object of the
 * controller's dictionary (firmware/params.def), its key as its name, signed
 * (every object is an INTEGER32, docs/firmware.md), factor 1/scale, the key's
 * unit, the table's range. So a DBC-only reader decodes a negative parameter
 * (travel_min_mm, -20 mm by default) as the negative number it is. */
static void test_sdo_parameters_in_the_dbc(void **state)
{
    (void)state;
    const uint32_t ids[] = { PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER), PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER) };
    static char names[256][32];
    for (int k = 0; k < 2; k++) {
        const dbc_message_t *m = dbc_find(ids[k]);
        assert_non_null(m);
        assert_int_equal(dbc_sig(m, "SdoIndex", -1)->mux, -2);
        int muxed = 0;
        for (int i = 0; i < m->signal_count; i++)
            muxed += m->signals[i].mux >= 0;
        assert_int_equal(muxed, PARAM_COUNT);
        for (int p = 0; p < PARAM_COUNT; p++) {
            const param_desc_t *d = &param_table[p];
            const dbc_signal_t *s = NULL;
            for (int i = 0; i < m->signal_count; i++)
                if (m->signals[i].mux == d->od_index)
                    s = &m->signals[i];
            if (s == NULL)
                fail_msg("%s: no signal multiplexed for object 0x%04X (%s)", m->name, d->od_index, d->key);
            assert_string_equal(s->name, d->key);
            assert_int_equal(s->start, 32);
            assert_int_equal(s->length, 32);
            assert_true(s->is_signed);
            assert_near(s->factor * d->scale, 1.0, 1e-12);
            assert_string_equal(s->unit, d->unit);
            assert_near(s->min, (double)d->min / d->scale, 1e-9 * (1 + fabs(s->min)));
            assert_near(s->max, (double)d->max / d->scale, 1e-9 * (1 + fabs(s->max)));
            /* the codec's frames, read by the DBC: the default, both limits */
            const int32_t values[] = { d->def, d->min, d->max };
            for (int v = 0; v < 3; v++) {
                struct can_frame f;
                proto_sdo_t sdo = { k == 0 ? PROTO_SDO_SCS_UPLOAD : PROTO_SDO_CCS_DOWNLOAD, d->od_index, 0,
                                    (uint32_t)values[v] };
                proto_encode_sdo(&f, ids[k], &sdo);
                const dbc_signal_t *got = dbc_muxed(m, &f);
                assert_ptr_equal(got, s);
                assert_near(dbc_decode(got, &f), (double)values[v] / d->scale, 1e-9 * (1 + fabs(s->max)));
            }
        }
        /* the case: -20 mm, not 4274967296 */
        struct can_frame f;
        proto_sdo_t sdo = { PROTO_SDO_SCS_UPLOAD, param_table[PARAM_TRAVEL_MIN_NM].od_index, 0, (uint32_t)-20000000 };
        proto_encode_sdo(&f, ids[k], &sdo);
        assert_near(dbc_decode(dbc_muxed(m, &f), &f), -20.0, 1e-12);
        /* SdoIndex names every object by its key */
        memset(names, 0, sizeof names);
        assert_int_equal(dbc_values_wide(ids[k], "SdoIndex", 0x2000, names, 256), PARAM_COUNT);
        for (int p = 0; p < PARAM_COUNT; p++)
            assert_string_equal(names[param_table[p].od_index - 0x2000], param_table[p].key);
    }
    /* the command specifiers are named, the abort included */
    static char cs[256][32];
    memset(cs, 0, sizeof cs);
    dbc_values_wide(ids[0], "SdoCommand", 0, cs, 256);
    assert_string_equal(cs[PROTO_SDO_SCS_UPLOAD], "upload_reply");
    assert_string_equal(cs[PROTO_SDO_SCS_DOWNLOAD], "download_reply");
    assert_string_equal(cs[PROTO_SDO_ABORT], "abort");
    memset(cs, 0, sizeof cs);
    dbc_values_wide(ids[1], "SdoCommand", 0, cs, 256);
    assert_string_equal(cs[PROTO_SDO_CCS_DOWNLOAD], "download");
    assert_string_equal(cs[PROTO_SDO_CCS_UPLOAD], "upload");
}

/* EMCY codes: the DBC names every code the codec names, with the codec's
 * name, the refusals of commands included (one code per reason); STATUS's
 * FaultCode names every code but the refusals, which are never a fault. */
static void test_emcy_codes_and_refusals_named(void **state)
{
    (void)state;
    static char names[65536][32];
    memset(names, 0, sizeof names);
    int pairs = dbc_values_wide(PROTO_ID_EMCY(PROTO_NODE_CONTROLLER), "ErrorCode", 0, names, 65536);
    int known = 0, refusals = 0;
    for (uint32_t code = 0; code <= 0xFFFF; code++) {
        const char *name = proto_emcy_name((uint16_t)code);
        if (strcmp(name, "unknown") == 0) {
            if (names[code][0] != '\0')
                fail_msg("DBC names EMCY 0x%04X '%s', the codec does not", code, names[code]);
            continue;
        }
        known++;
        if (strcmp(names[code], name) != 0)
            fail_msg("EMCY 0x%04X: DBC '%s', codec '%s'", code, names[code], name);
        refusals += proto_emcy_refusal((uint16_t)code) != 0;
    }
    assert_int_equal(pairs, known);
    assert_int_equal(refusals, PROTO_REFUSED_COUNT - 1);
    for (int r = 1; r < PROTO_REFUSED_COUNT; r++)
        assert_true(strncmp(names[PROTO_EMCY_REFUSED(r)], "refused_", 8) == 0);
    /* the command a refusal names in its value: HOST_CMD's names */
    char cmds[16][32];
    memset(cmds, 0, sizeof cmds);
    assert_int_equal(dbc_values(PROTO_ID_HOST_CMD, "Command", cmds, 16), PROTO_CMD_CLEAR_FAULT);
    for (int c = PROTO_CMD_START; c <= PROTO_CMD_CLEAR_FAULT; c++)
        assert_string_equal(cmds[c], proto_cmd_name((uint8_t)c));
    memset(names, 0, sizeof names);
    pairs = dbc_values_wide(PROTO_ID_STATUS, "FaultCode", 0, names, 65536);
    assert_int_equal(pairs, known - refusals);
    for (uint32_t code = 0; code <= 0xFFFF; code++)
        if (names[code][0] != '\0') {
            assert_string_equal(names[code], proto_emcy_name((uint16_t)code));
            assert_int_equal(proto_emcy_refusal((uint16_t)code), 0);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_matches_dbc),
        cmocka_unit_test(test_result_names_and_ranges),
        cmocka_unit_test(test_codec_to_dbc),
        cmocka_unit_test(test_dbc_to_codec),
        cmocka_unit_test(test_sdo_parameters_in_the_dbc),
        cmocka_unit_test(test_emcy_codes_and_refusals_named),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
