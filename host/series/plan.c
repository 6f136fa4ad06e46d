/* plan.c - the plan file reader and the designs' groups (see plan.h). */
#include "plan.h"
#include <errno.h>                /* errno */
#include <math.h>                 /* isfinite */
#include <stdio.h>                /* fopen, snprintf */
#include <stdlib.h>               /* strtod, strtoull */
#include <string.h>               /* strcmp, strchr, strspn */
#include "host/common/settings.h" /* settings_assign: every key checked as --set checks it */

#define PLAN_LINE_MAX 4096
#define PLAN_FILE_MAX (1 << 20)

/* The orthogonal arrays, levels counted from 0 (Taguchi's standard tables). */
static const int array_l4[4][3] = { { 0, 0, 0 }, { 0, 1, 1 }, { 1, 0, 1 }, { 1, 1, 0 } };
static const int array_l9[9][4] = { { 0, 0, 0, 0 }, { 0, 1, 1, 1 }, { 0, 2, 2, 2 }, { 1, 0, 1, 2 }, { 1, 1, 2, 0 },
                                    { 1, 2, 0, 1 }, { 2, 0, 2, 1 }, { 2, 1, 0, 2 }, { 2, 2, 1, 0 } };

const char *plan_design_name(plan_design_t d)
{
    return d == PLAN_DESIGN_L4 ? "L4" : d == PLAN_DESIGN_L9 ? "L9" : "full";
}

size_t plan_groups(const plan_t *p)
{
    if (p->design == PLAN_DESIGN_L4)
        return 4;
    if (p->design == PLAN_DESIGN_L9)
        return 9;
    size_t g = 1;
    for (int f = 0; f < p->factors; f++)
        g *= (size_t)p->factor[f].levels;
    return g;
}

void plan_group_levels(const plan_t *p, size_t g, int *level)
{
    for (int f = 0; f < p->factors; f++) {
        if (p->design == PLAN_DESIGN_L4)
            level[f] = array_l4[g][f];
        else if (p->design == PLAN_DESIGN_L9)
            level[f] = array_l9[g][f];
    }
    if (p->design != PLAN_DESIGN_FULL)
        return;
    /* the last factor changes fastest */
    for (int f = p->factors - 1; f >= 0; f--) {
        level[f] = (int)(g % (size_t)p->factor[f].levels);
        g /= (size_t)p->factor[f].levels;
    }
}

static char *trim(char *t)
{
    while (*t == ' ' || *t == '\t')
        t++;
    char *end = t + strlen(t);
    while (end > t && (end[-1] == ' ' || end[-1] == '\t' || end[-1] == '\r' || end[-1] == '\n'))
        *--end = '\0';
    return t;
}

/* A name of a factor or level: letters, digits, '_', '-', '.'; it names
 * directories' groups and columns, so nothing a shell or CSV would read. */
static int check_name(const char *what, const char *name, char *err, size_t err_len)
{
    const size_t n = strlen(name);
    if (n == 0 || n >= PLAN_NAME_MAX ||
        strspn(name, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") != n) {
        snprintf(err, err_len, "%s '%s': use 1-%d letters, digits, '_', '-' or '.'", what, name, PLAN_NAME_MAX - 1);
        return -1;
    }
    return 0;
}

static int check_specimen(const char *v, char *err, size_t err_len)
{
    if (strcmp(v, "dem") == 0 || strcmp(v, "elastic") == 0 || (strncmp(v, "dem:", 4) == 0 && v[4]) ||
        (strncmp(v, "csv:", 4) == 0 && v[4]))
        return strlen(v) < PLAN_VALUE_MAX ? 0 : -1;
    snprintf(err, err_len, "specimen '%s': dem, dem:PRESET, dem:MATERIAL_FILE, elastic or csv:FILE", v);
    return -1;
}

/* KEY=VALUE (no spaces inside) into kv, the key checked on scratch settings. */
static int parse_kv(const char *text, plan_kv_t *kv, bool specimen_allowed, char *err, size_t err_len)
{
    const char *eq = strchr(text, '=');
    if (eq == NULL || eq == text) {
        snprintf(err, err_len, "expected KEY=VALUE, got '%s'", text);
        return -1;
    }
    const size_t klen = (size_t)(eq - text);
    if (klen >= PLAN_NAME_MAX || strlen(eq + 1) >= PLAN_VALUE_MAX || eq[1] == '\0') {
        snprintf(err, err_len, "'%s': a key of at most %d characters and a value", text, PLAN_NAME_MAX - 1);
        return -1;
    }
    memcpy(kv->key, text, klen);
    kv->key[klen] = '\0';
    snprintf(kv->value, sizeof kv->value, "%s", eq + 1);
    if (strcmp(kv->key, "specimen") == 0) {
        if (!specimen_allowed) {
            snprintf(err, err_len, "the base specimen is 'specimen = NAME', not a set");
            return -1;
        }
        return check_specimen(kv->value, err, err_len);
    }
    static settings_t scratch;
    settings_defaults(&scratch);
    char why[512];
    if (settings_assign(&scratch, text, why, sizeof why) != 0) {
        snprintf(err, err_len, "%s", why);
        return -1;
    }
    return 0;
}

static int find_factor(const plan_t *p, const char *name)
{
    for (int f = 0; f < p->factors; f++)
        if (strcmp(p->factor[f].name, name) == 0)
            return f;
    return -1;
}

static int parse_number(const char *key, const char *v, double lo, double hi, double *out, char *err,
                        size_t err_len)
{
    char *end;
    errno = 0;
    const double x = strtod(v, &end);
    if (end == v || *end != '\0' || errno != 0 || !isfinite(x) || x < lo || x > hi) {
        snprintf(err, err_len, "%s: '%s' is not a number in %g..%g", key, v, lo, hi);
        return -1;
    }
    *out = x;
    return 0;
}

/* `factor NAME = L1 L2 ...` */
static int parse_factor(plan_t *p, char *rest, int line, char *err, size_t err_len)
{
    char *eq = strchr(rest, '=');
    if (eq == NULL) {
        snprintf(err, err_len, "expected 'factor NAME = LEVEL LEVEL ...'");
        return -1;
    }
    *eq = '\0';
    char *name = trim(rest);
    if (check_name("factor", name, err, err_len) != 0)
        return -1;
    if (find_factor(p, name) >= 0 || strcmp(name, "group") == 0 || strcmp(name, "replicate") == 0) {
        snprintf(err, err_len, "factor '%s' is %s", name, find_factor(p, name) >= 0 ? "named twice" : "a reserved name");
        return -1;
    }
    if (p->factors == PLAN_MAX_FACTORS) {
        snprintf(err, err_len, "at most %d factors", PLAN_MAX_FACTORS);
        return -1;
    }
    plan_factor_t *f = &p->factor[p->factors];
    memset(f, 0, sizeof *f);
    snprintf(f->name, sizeof f->name, "%s", name);
    f->line = line;
    for (char *save = NULL, *tok = strtok_r(eq + 1, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        if (check_name("level", tok, err, err_len) != 0)
            return -1;
        for (int l = 0; l < f->levels; l++)
            if (strcmp(f->level[l], tok) == 0) {
                snprintf(err, err_len, "factor %s: level '%s' is named twice", name, tok);
                return -1;
            }
        if (f->levels == PLAN_MAX_LEVELS) {
            snprintf(err, err_len, "factor %s: at most %d levels", name, PLAN_MAX_LEVELS);
            return -1;
        }
        snprintf(f->level[f->levels++], PLAN_NAME_MAX, "%s", tok);
    }
    if (f->levels < 2) {
        snprintf(err, err_len, "factor %s needs two levels at least", name);
        return -1;
    }
    p->factors++;
    return 0;
}

/* `level FACTOR LEVEL = KEY=VALUE ...` */
static int parse_level(plan_t *p, char *rest, int line, char *err, size_t err_len)
{
    char *eq = strchr(rest, '=');
    if (eq == NULL) {
        snprintf(err, err_len, "expected 'level FACTOR LEVEL = KEY=VALUE ...'");
        return -1;
    }
    *eq = '\0';
    char *save = NULL;
    char *fname = strtok_r(rest, " \t", &save), *lname = strtok_r(NULL, " \t", &save);
    if (fname == NULL || lname == NULL || strtok_r(NULL, " \t", &save) != NULL) {
        snprintf(err, err_len, "expected 'level FACTOR LEVEL = KEY=VALUE ...'");
        return -1;
    }
    const int fi = find_factor(p, fname);
    if (fi < 0) {
        snprintf(err, err_len, "level of '%s', which is no factor (yet: a factor comes before its levels)", fname);
        return -1;
    }
    plan_factor_t *f = &p->factor[fi];
    int li = -1;
    for (int l = 0; l < f->levels; l++)
        if (strcmp(f->level[l], lname) == 0)
            li = l;
    if (li < 0) {
        snprintf(err, err_len, "factor %s has no level '%s'", fname, lname);
        return -1;
    }
    if (f->level_line[li]) {
        snprintf(err, err_len, "level %s %s is given again (first on line %d)", fname, lname, f->level_line[li]);
        return -1;
    }
    f->level_line[li] = line;
    const char *value = eq + 1;
    char buf[PLAN_LINE_MAX];
    snprintf(buf, sizeof buf, "%s", value);
    for (char *s2 = NULL, *tok = strtok_r(buf, " \t", &s2); tok; tok = strtok_r(NULL, " \t", &s2)) {
        if (f->sets[li] == PLAN_MAX_LEVEL_SETS) {
            snprintf(err, err_len, "level %s %s: at most %d keys", fname, lname, PLAN_MAX_LEVEL_SETS);
            return -1;
        }
        if (parse_kv(tok, &f->set[li][f->sets[li]], true, err, err_len) != 0)
            return -1;
        f->sets[li]++;
    }
    return 0;
}

static int parse_line(plan_t *p, char *line, int line_no, char *err, size_t err_len)
{
    line[strcspn(line, "#")] = '\0';
    char *text = trim(line);
    if (*text == '\0')
        return 0;
    if (strncmp(text, "factor ", 7) == 0 || strncmp(text, "factor\t", 7) == 0)
        return parse_factor(p, text + 7, line_no, err, err_len);
    if (strncmp(text, "level ", 6) == 0 || strncmp(text, "level\t", 6) == 0)
        return parse_level(p, text + 6, line_no, err, err_len);
    if (strncmp(text, "set ", 4) == 0 || strncmp(text, "set\t", 4) == 0) {
        /* set KEY = VALUE: spaces around '=' allowed, as in a method file */
        char *eq = strchr(text + 4, '=');
        if (eq == NULL) {
            snprintf(err, err_len, "expected 'set KEY = VALUE'");
            return -1;
        }
        *eq = '\0';
        char kv[PLAN_LINE_MAX + 2];
        snprintf(kv, sizeof kv, "%s=%s", trim(text + 4), trim(eq + 1));
        if (p->sets == PLAN_MAX_SETS) {
            snprintf(err, err_len, "at most %d set lines", PLAN_MAX_SETS);
            return -1;
        }
        for (int i = 0; i < p->sets; i++)
            if (strncmp(p->set[i].key, kv, strlen(p->set[i].key)) == 0 && kv[strlen(p->set[i].key)] == '=') {
                snprintf(err, err_len, "%s is set twice", p->set[i].key);
                return -1;
            }
        if (parse_kv(kv, &p->set[p->sets], false, err, err_len) != 0)
            return -1;
        p->sets++;
        return 0;
    }
    char *eq = strchr(text, '=');
    if (eq == NULL) {
        snprintf(err, err_len, "expected KEY = VALUE, 'set', 'factor' or 'level', got '%s'", text);
        return -1;
    }
    *eq = '\0';
    char *key = trim(text), *value = trim(eq + 1);
    if (*value == '\0') {
        snprintf(err, err_len, "%s: no value after '='", key);
        return -1;
    }
    double x;
    if (strcmp(key, "specimen") == 0) {
        if (check_specimen(value, err, err_len) != 0)
            return -1;
        snprintf(p->specimen, sizeof p->specimen, "%s", value);
    } else if (strcmp(key, "replicates") == 0) {
        if (parse_number(key, value, 1, 10000, &x, err, err_len) != 0)
            return -1;
        if (x != (int)x) {
            snprintf(err, err_len, "replicates: '%s' is not a whole number", value);
            return -1;
        }
        p->replicates = (int)x;
    } else if (strcmp(key, "seed") == 0) {
        char *end;
        errno = 0;
        const unsigned long long s = strtoull(value, &end, 10);
        if (end == value || *end != '\0' || errno != 0 || value[0] == '-') {
            snprintf(err, err_len, "seed: '%s' is not a whole number >= 0", value);
            return -1;
        }
        p->seed = s;
    } else if (strcmp(key, "variability") == 0) {
        if (parse_number(key, value, 0, 0.3, &x, err, err_len) != 0)
            return -1;
        p->var_modulus = p->var_strength = x;
    } else if (strcmp(key, "variability_modulus") == 0) {
        if (parse_number(key, value, 0, 0.3, &p->var_modulus, err, err_len) != 0)
            return -1;
    } else if (strcmp(key, "variability_strength") == 0) {
        if (parse_number(key, value, 0, 0.3, &p->var_strength, err, err_len) != 0)
            return -1;
    } else if (strcmp(key, "max_time") == 0) {
        if (parse_number(key, value, 0.001, 1e6, &p->max_time_s, err, err_len) != 0)
            return -1;
    } else if (strcmp(key, "design") == 0) {
        if (strcmp(value, "full") == 0)
            p->design = PLAN_DESIGN_FULL;
        else if (strcmp(value, "L4") == 0)
            p->design = PLAN_DESIGN_L4;
        else if (strcmp(value, "L9") == 0)
            p->design = PLAN_DESIGN_L9;
        else {
            snprintf(err, err_len, "design: '%s' is none of full, L4, L9", value);
            return -1;
        }
    } else if (strcmp(key, "response") == 0) {
        p->responses = 0;
        for (char *save = NULL, *tok = strtok_r(value, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
            if (p->responses == PLAN_MAX_RESPONSES || check_name("response", tok, err, err_len) != 0) {
                if (p->responses == PLAN_MAX_RESPONSES)
                    snprintf(err, err_len, "at most %d responses", PLAN_MAX_RESPONSES);
                return -1;
            }
            snprintf(p->response[p->responses++], PLAN_NAME_MAX, "%s", tok);
        }
    } else {
        snprintf(err, err_len, "unknown statement '%s' (specimen, replicates, seed, variability, "
                 "variability_modulus, variability_strength, max_time, design, response, set, factor, level)", key);
        return -1;
    }
    return 0;
}

/* What only the whole file can say: the design fits the factors. */
static int check_whole(const plan_t *p, int *line, char *err, size_t err_len)
{
    *line = 0;
    if (p->design == PLAN_DESIGN_FULL)
        return 0;
    const int cols = p->design == PLAN_DESIGN_L4 ? 3 : 4, levels = p->design == PLAN_DESIGN_L4 ? 2 : 3;
    if (p->factors < 1 || p->factors > cols) {
        snprintf(err, err_len, "design %s takes 1 to %d factors, the plan has %d", plan_design_name(p->design), cols,
                 p->factors);
        return -1;
    }
    for (int f = 0; f < p->factors; f++)
        if (p->factor[f].levels != levels) {
            *line = p->factor[f].line;
            snprintf(err, err_len, "design %s needs %d levels per factor; %s has %d", plan_design_name(p->design),
                     levels, p->factor[f].name, p->factor[f].levels);
            return -1;
        }
    return 0;
}

int plan_load(plan_t *p, const char *path, char *err, size_t err_len)
{
    memset(p, 0, sizeof *p);
    snprintf(p->path, sizeof p->path, "%s", path);
    snprintf(p->specimen, sizeof p->specimen, "dem");
    p->replicates = 1;
    p->seed = 1;
    p->max_time_s = 600;
    FILE *fp = fopen(path, "r");
    if (fp == NULL) {
        snprintf(err, err_len, "%s: %s", path, strerror(errno));
        return -1;
    }
    static char line[PLAN_LINE_MAX + 1];
    char why[1024];
    int line_no = 0, rc = 0;
    size_t total = 0;
    for (int c = 0; rc == 0 && c != EOF;) {
        size_t n = 0;
        while ((c = getc(fp)) != EOF && c != '\n') {
            if (c == '\0' || n == PLAN_LINE_MAX) {
                snprintf(err, err_len, "%s:%d: %s", path, line_no + 1,
                         c == '\0' ? "a NUL byte (not a text file?)" : "longer than 4096 bytes");
                rc = -1;
                break;
            }
            line[n++] = (char)c;
        }
        if (rc != 0 || (n == 0 && c == EOF))
            break;
        line[n] = '\0';
        line_no++;
        total += n + 1;
        if (total > PLAN_FILE_MAX) {
            snprintf(err, err_len, "%s:%d: a plan is at most 1 MiB", path, line_no);
            rc = -1;
        } else if (parse_line(p, line, line_no, why, sizeof why) != 0) {
            snprintf(err, err_len, "%s:%d: %s", path, line_no, why);
            rc = -1;
        }
    }
    if (rc == 0 && ferror(fp)) {
        snprintf(err, err_len, "%s: %s", path, strerror(errno));
        rc = -1;
    }
    fclose(fp);
    int at = 0;
    if (rc == 0 && check_whole(p, &at, why, sizeof why) != 0) {
        if (at > 0)
            snprintf(err, err_len, "%s:%d: %s", path, at, why);
        else
            snprintf(err, err_len, "%s: %s", path, why);
        rc = -1;
    }
    if (rc == 0 && p->responses == 0) {
        snprintf(p->response[0], PLAN_NAME_MAX, "tensile_strength");
        snprintf(p->response[1], PLAN_NAME_MAX, "modulus");
        p->responses = 2;
    }
    return rc;
}
