/* results_out.c - results.csv and the report (see results_out.h). */
#include "results_out.h"
#include <string.h>            /* strchr, strlen */
#include "busload.h"           /* busload_machine, busload_ppm */
#include "host/common/csvio.h" /* csv_out_* */
#include "host/common/method.h" /* method_write_echo */
#include "host/common/version.h" /* TENSILE_VERSION */
#include "proto/proto_text.h"  /* proto_*_name */

double result_value(const proto_result_t *r, const char **unit, int *decimals)
{
    const proto_message_t *m = proto_message_find(PROTO_ID_RESULT);
    const proto_signal_text_t *sig = NULL;
    for (uint8_t i = 0; i < m->signal_count; i++)
        if (m->signals[i].mux == (int8_t)r->index)
            sig = proto_signal_text(m, i);
    if (!sig) {
        *unit = "";
        *decimals = 0;
        return r->value;
    }
    const char *dot = strchr(sig->factor_text, '.');
    *decimals = dot ? (int)strlen(dot + 1) : 0;
    *unit = sig->unit;
    return r->value * sig->factor;
}

static void add_note(char *buf, size_t n, const char *what)
{
    size_t len = strlen(buf);
    snprintf(buf + len, n - len, "%s%s", len ? "; " : "", what);
}

/* The result i of the set, where it came valid with all of the bits q. */
static bool has_bits(const console_t *c, uint8_t i, uint8_t q)
{
    q |= PROTO_QUALITY_VALID;
    return c->have_result[i] && (c->results[i].quality & q) == q;
}

/* TOE on toe_offset: a toe reaches into the modulus strain window (the
 * straight run starts after its lower end); TOE on the strains: they count
 * from the toe-compensated zero. */
static bool toe_detected(const console_t *c)
{
    return has_bits(c, PROTO_RES_TOE_OFFSET, PROTO_QUALITY_TOE);
}

static bool toe_compensated(const console_t *c)
{
    return has_bits(c, PROTO_RES_ELONGATION_AT_BREAK, PROTO_QUALITY_TOE);
}

double results_strain_zero_mm(const console_t *c)
{
    if (!toe_compensated(c) || !has_bits(c, PROTO_RES_TOE_OFFSET, 0))
        return 0.0;
    return c->results[PROTO_RES_TOE_OFFSET].value * 1e-6; /* ToeOffset: nm, the DBC's factor 0.000001 mm */
}

/* A modulus read in the strain window: inside a detected toe unless compensated. */
static bool reads_strain_window(const proto_result_t *r)
{
    return r->method == PROTO_METHOD_CHORD || r->method == PROTO_METHOD_REGRESSION;
}

/* The quality bits in words (docs/tensile.dbc, Quality). */
static void note_of(const console_t *c, const proto_result_t *r, char *buf, size_t n)
{
    buf[0] = '\0';
    if (!(r->quality & PROTO_QUALITY_VALID)) {
        if (r->method == PROTO_METHOD_NONE)
            add_note(buf, n, "not computed");
        else if (r->quality & PROTO_QUALITY_FEW_POINTS)
            add_note(buf, n, "not valid: too few points in the method's window");
        else if (r->method == PROTO_METHOD_LOCAL_MAXIMUM || r->method == PROTO_METHOD_OFFSET)
            add_note(buf, n, "not valid: no yield before the break");
        else
            add_note(buf, n, "not valid: the window is not on the curve");
        return;
    }
    if (r->quality & PROTO_QUALITY_BELOW_RANGE)
        add_note(buf, n, "force below the verified range");
    if (r->quality & PROTO_QUALITY_CROSSHEAD)
        add_note(buf, n, (r->quality & PROTO_QUALITY_COMPLIANCE) ? "from crosshead travel less the frame's compliance"
                                                                 : "from crosshead travel");
    if (r->index == PROTO_RES_TOE_OFFSET) {
        if (toe_detected(c))
            add_note(buf, n, toe_compensated(c) ? "a toe in the modulus window: compensated, the zero of every strain"
                                                : "a toe in the modulus window: not compensated (toe_compensation=0)");
        else if (toe_compensated(c))
            add_note(buf, n, "toe compensated: the zero of every strain");
    } else if (r->quality & PROTO_QUALITY_TOE) {
        add_note(buf, n, "toe compensated: from the corrected zero");
    } else if (toe_detected(c) && reads_strain_window(r)) {
        add_note(buf, n, "inside the toe: not compensated (toe_compensation=0)");
    }
}

void results_write_csv(FILE *fp, const console_t *c)
{
    csv_out_t w;
    csv_out_init(&w, fp);
    const char *header[] = { "name", "value", "unit", "method", "valid", "note" };
    for (size_t i = 0; i < sizeof header / sizeof header[0]; i++)
        csv_out_text(&w, header[i]);
    csv_out_end_row(&w);
    for (uint8_t i = 0; i < PROTO_RES_COUNT; i++) {
        if (!c->have_result[i])
            continue;
        const proto_result_t *r = &c->results[i];
        const char *unit;
        int decimals;
        double v = result_value(r, &unit, &decimals);
        bool valid = (r->quality & PROTO_QUALITY_VALID) != 0;
        char fmt[16], note[192];
        snprintf(fmt, sizeof fmt, "%%.%df", decimals);
        note_of(c, r, note, sizeof note);
        csv_out_text(&w, proto_result_name(i));
        if (valid)
            csv_out_num(&w, fmt, v);
        else
            csv_out_empty(&w);
        csv_out_text(&w, unit);
        csv_out_text(&w, proto_method_name(r->method));
        csv_out_num(&w, "%.0f", valid ? 1.0 : 0.0);
        csv_out_text(&w, note);
        csv_out_end_row(&w);
    }
}

void results_write_report(FILE *fp, const console_t *c, const settings_t *s, const char *specimen,
                          unsigned long long seed, double machine_time_s, const char *notes)
{
    fprintf(fp, "Tensile test report\n===================\n\n");
    fprintf(fp, "specimen        %s, seed %llu\n", specimen, seed);
    /* What made the numbers: the software, the nodes, the load cell and the
     * drive train (a lab names its machine and load cell in a report). */
    fprintf(fp,
            "machine         tensile %s, a virtual universal testing machine: controller node %u, plant node %u,\n"
            "                console node %u (CANopen); load cell %.0f N (%g mV/V at %g V, %g-bit ADC, gain %g),\n"
            "                frame %g N/mm, leadscrew %g mm/rev, encoder %.0f counts/rev\n",
            TENSILE_VERSION, PROTO_NODE_CONTROLLER, PROTO_NODE_PLANT, PROTO_NODE_HOST,
            settings_fw_user(s, PARAM_CAPACITY_N), s->hp.v[HPARAM_LOAD_CELL_SENSITIVITY_MV_PER_V],
            s->hp.v[HPARAM_EXCITATION_V], s->hp.v[HPARAM_ADC_BITS], s->hp.v[HPARAM_ADC_GAIN],
            s->hp.v[HPARAM_FRAME_STIFFNESS_N_PER_MM], settings_fw_user(s, PARAM_LEAD_NM),
            settings_fw_user(s, PARAM_ENCODER_COUNTS_PER_REV));
    if (strncmp(specimen, "csv:", 4) == 0)
        /* A replayed curve comes back through the machine, not as it was: say
         * what the machine put between the file and these results. */
        fprintf(fp,
                "replayed curve  the file's force against elongation is the specimen's own; the machine adds\n"
                "                the grips' toe (grip_toe_mm %.3f mm of slip before they bite, 0 for none), the\n"
                "                frame's stretch (frame_stiffness_n_per_mm %g, less the %.0f um/kN the controller\n"
                "                subtracts) and the load cell's noise and resolution\n",
                s->hp.v[HPARAM_GRIP_TOE_MM], s->hp.v[HPARAM_FRAME_STIFFNESS_N_PER_MM],
                settings_fw_user(s, PARAM_FRAME_COMPLIANCE_NM_PER_KN));
    fprintf(fp, "cross-section   %.3f mm x %.3f mm (neck), gauge length %.3f mm\n",
            settings_fw_user(s, PARAM_NECK_WIDTH_UM), settings_fw_user(s, PARAM_THICKNESS_UM),
            settings_fw_user(s, PARAM_GAUGE_LENGTH_UM));
    fprintf(fp, "speed           %.3f mm/min, preload %.3f N\n", settings_fw_user(s, PARAM_SPEED_UM_PER_MIN),
            settings_fw_user(s, PARAM_PRELOAD_MN));
    fprintf(fp, "load cell       %.0f N capacity, verified from %.2f %% of it\n",
            settings_fw_user(s, PARAM_CAPACITY_N), settings_fw_user(s, PARAM_VERIFIED_MIN_PCT_X100));
    static const char *const modulus_methods[] = { "?", "chord", "regression", "auto segment", "force window" };
    int32_t mm = s->fw[PARAM_MODULUS_METHOD];
    fprintf(fp, "modulus         %s; chord and regression %.4f..%.4f %% strain, force window %.3f..%.3f N\n",
            modulus_methods[mm >= 1 && mm <= 4 ? mm : 0], settings_fw_user(s, PARAM_MODULUS_STRAIN_LO_PPM),
            settings_fw_user(s, PARAM_MODULUS_STRAIN_HI_PPM), settings_fw_user(s, PARAM_MODULUS_FORCE_LO_MN),
            settings_fw_user(s, PARAM_MODULUS_FORCE_HI_MN));
    static const char *const toe_modes[] = { "off", "always (ASTM D638)",
                                             "where a toe reaches into the modulus window (ASTM D638)" };
    int32_t tm = s->fw[PARAM_TOE_COMPENSATION];
    char toe_outcome[128] = "";
    if (c->have_result[PROTO_RES_TOE_OFFSET]) {
        double zero_mm = c->results[PROTO_RES_TOE_OFFSET].value * 1e-6;
        if (toe_detected(c) && toe_compensated(c))
            snprintf(toe_outcome, sizeof toe_outcome, ": a toe detected, compensated (strains from %.6f mm)", zero_mm);
        else if (toe_detected(c))
            snprintf(toe_outcome, sizeof toe_outcome, ": a toe detected, not compensated (chord and regression read it)");
        else if (toe_compensated(c))
            snprintf(toe_outcome, sizeof toe_outcome, ": compensated (strains from %.6f mm)", zero_mm);
        else
            snprintf(toe_outcome, sizeof toe_outcome, ": no toe in the modulus window");
    }
    fprintf(fp, "toe             toe compensation %s%s\n", toe_modes[tm >= 0 && tm <= 2 ? tm : 0], toe_outcome);
    fprintf(fp, "yield           a dip of %.2f %% after a maximum, else the %.4f %% offset\n",
            settings_fw_user(s, PARAM_YIELD_DIP_PCT_X100), settings_fw_user(s, PARAM_YIELD_OFFSET_PPM));
    fprintf(fp, "break           armed above %.3f N; below %.0f %% of the peak or a fall of %.0f %% of it per reading\n",
            settings_fw_user(s, PARAM_BREAK_ACTIVATION_MN), settings_fw_user(s, PARAM_BREAK_THRESHOLD_PCT),
            settings_fw_user(s, PARAM_BREAK_SHARP_PCT));
    fprintf(fp, "test method     ");
    method_write_echo(fp, s, "                ", 110);
    fprintf(fp, "machine time    %.3f s\n", machine_time_s);
    busload_machine_cfg_t bc;
    busload_t bl;
    busload_machine_defaults(&bc);
    bc.telemetry_period_ms = (uint32_t)s->fw[PARAM_TELEMETRY_PERIOD_MS];
    bc.plant_heartbeat_ms = (uint32_t)s->hp.v[HPARAM_PLANT_HEARTBEAT_MS];
    if (busload_machine(&bl, &bc) == 0) {
        uint32_t ppm = busload_ppm(&bl, 1000000U);
        fprintf(fp, "bus load        %.1f %% of 1 Mbit/s (worst-case bit stuffing)%s\n", ppm * 1e-4,
                ppm > BUSLOAD_LIMIT_PPM ? ": over the 50 % budget, raise telemetry_period_ms" : "");
    }
    fprintf(fp, "outcome         %s\n\n",
            c->phase == CONSOLE_DONE ? "completed: break detected, crosshead returned" : c->error);
    fprintf(fp, "%-22s %14s %-5s %-16s %-5s %s\n", "result", "value", "unit", "method", "valid", "note");
    for (uint8_t i = 0; i < PROTO_RES_COUNT; i++) {
        if (!c->have_result[i])
            continue;
        const proto_result_t *r = &c->results[i];
        const char *unit;
        int decimals;
        double v = result_value(r, &unit, &decimals);
        char note[192], value[32];
        note_of(c, r, note, sizeof note);
        if (r->quality & PROTO_QUALITY_VALID)
            snprintf(value, sizeof value, "%.*f", decimals, v);
        else
            snprintf(value, sizeof value, "-");
        fprintf(fp, "%-22s %14s %-5s %-16s %-5s %s\n", proto_result_name(i), value, unit,
                proto_method_name(r->method), (r->quality & PROTO_QUALITY_VALID) ? "yes" : "no", note);
    }
    fprintf(fp, "\nbus: %u frames seen by the console, %u malformed, %u telemetry samples, %u lost, %u EMCY\n",
            c->stats.frames, c->stats.malformed, c->stats.samples, c->stats.telemetry_lost + c->stats.motion_lost,
            c->stats.emcys);
    if (c->fault_code)
        fprintf(fp, "last fault: %s (EMCY 0x%04X, value %d)\n", proto_emcy_name(c->fault_code), c->fault_code,
                (int)c->fault_emcy.value);
    if (c->stats.refusals)
        fprintf(fp, "commands refused: %u, the last %s: %s (EMCY 0x%04X %s)\n", c->stats.refusals,
                proto_cmd_name((uint8_t)c->last_refusal.value),
                proto_refusal_text(proto_emcy_refusal(c->last_refusal.code)), c->last_refusal.code,
                proto_emcy_name(c->last_refusal.code));
    if (notes && notes[0])
        fprintf(fp, "\n%s", notes);
}
