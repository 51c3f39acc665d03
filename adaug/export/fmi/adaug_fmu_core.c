/* See adaug_fmu_core.h. Return values: 0 = OK, 1 = error (logged). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "adaug_fmu_core.h"
#include ADAUG_CASADI_HEADER

ADAUG_INTERNAL void adaug_core_logf(adaug_core *core, int is_error, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (core->log) core->log(core, is_error, buf);
}

/* 64-bit FNV-1a: the design fingerprint (of the token) and the state checksum. */
static unsigned long long fnv1a(const unsigned char *p, size_t n, unsigned long long h) {
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= (unsigned long long)p[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

#define FNV_OFFSET 0xcbf29ce484222325ULL

static unsigned long long fingerprint(void) {
    return fnv1a((const unsigned char *)ADAUG_TOKEN, strlen(ADAUG_TOKEN), FNV_OFFSET);
}

static unsigned long long checksum(const adaug_data *d) {
    const unsigned char *p = (const unsigned char *)d;
    size_t skip = offsetof(adaug_data, checksum) + sizeof d->checksum;
    return fnv1a(p + skip, sizeof *d - skip, FNV_OFFSET);
}

ADAUG_INTERNAL void adaug_core_stamp(adaug_data *d) { d->checksum = checksum(d); }

ADAUG_INTERNAL void adaug_core_init(adaug_core *core) {
    size_t i;
    memset(&core->d, 0, sizeof core->d);
    core->d.magic = ADAUG_STATE_MAGIC;
    core->d.size = (unsigned long long)sizeof(adaug_data);
    core->d.fmi = ADAUG_FMI_VERSION;
    core->d.fingerprint = fingerprint();
    for (i = 0; i < ADAUG_NS; i++) core->d.s[i] = adaug_s0[i];
    for (i = 0; i < ADAUG_NR; i++) core->d.v[i] = adaug_v0[i];
    core->d.adaptive = ADAUG_ADAPTIVE_START;
    adaug_core_start(core, 0.0);
    core->d.phase = ADAUG_INSTANTIATED;
}

ADAUG_INTERNAL void adaug_core_start(adaug_core *core, double start_time) {
    core->d.time = start_time;
    core->d.t0 = start_time;
    core->d.tau = 0.0;
    core->d.k = 0;
    core->d.inside = 0;
    core->out_valid = 0;
    core->next_valid = 0;
}

/* The inputs of the model as they are set now: inputs, adaptive, real parameters. */
static void inputs_now(const adaug_core *core, double *inp) {
    size_t i;
    for (i = 0; i < ADAUG_NU; i++) inp[i] = core->d.v[i];
    inp[ADAUG_NU] = core->d.adaptive ? 1.0 : 0.0;
    for (i = 0; i < ADAUG_NP; i++) inp[ADAUG_NU + 1 + i] = core->d.v[ADAUG_NU + i];
}

/* The state at the start from the parameters set now (a closed loop's initial plant state
   and the first held measurement): before Step Mode the outputs come from it, so that they
   follow the start values just set. */
static int initial_state(adaug_core *core) {
    double inp[ADAUG_NI];
    inputs_now(core, inp);
    core->arg[0] = inp;
    core->res[0] = core->d.s;
    if (ADAUG_INIT(core->arg, core->res, core->iw, core->w, 0) != 0) {
        adaug_core_logf(core, 1, "computing the initial state failed");
        return 1;
    }
    return 0;
}

/* Leave the initialization mode: the state at the start from the parameters set now. */
ADAUG_INTERNAL int adaug_core_enter_step(adaug_core *core) {
    if (initial_state(core)) return 1;
    core->d.phase = ADAUG_STEP;
    core->out_valid = 0;
    core->next_valid = 0;
    return 0;
}

/* One sample from s with the inputs inp: s_next (may be core->s_tmp) and its outputs. */
static int eval(adaug_core *core, const double *s, const double *inp, double *s_next,
                double *out) {
    core->arg[0] = s;
    core->arg[1] = inp;
    core->res[0] = s_next;
    core->res[1] = out;
    return ADAUG_EVAL(core->arg, core->res, core->iw, core->w, 0);
}

static double instant(const adaug_core *core) {
    return core->d.t0 + (double)core->d.k * ADAUG_T;
}

static int update_outputs(adaug_core *core) {
    int rc;
    double inp[ADAUG_NI], tau;
    if (core->out_valid) return 0;
    if (core->d.phase == ADAUG_INSTANTIATED || core->d.phase == ADAUG_INITIALIZATION) {
        if (initial_state(core)) return 1;
    }
    if (core->d.inside) {
        tau = core->d.tau;
        core->arg[0] = core->d.s;
        core->arg[1] = core->d.inp_k;
        core->arg[2] = &tau;
        core->res[0] = core->out;
        rc = ADAUG_BETWEEN(core->arg, core->res, core->iw, core->w, 0);
    } else {
        inputs_now(core, inp);
        rc = eval(core, core->d.s, inp, core->s_tmp, core->out);
        /* s_tmp is the next sample's state: doStep reuses it (in Step Mode only: before, the
           state is recomputed from the parameters at the exit of the initialization) */
        core->next_valid = rc == 0 && core->d.phase == ADAUG_STEP;
    }
    if (rc != 0) {
        adaug_core_logf(core, 1, "evaluating the outputs failed");
        return 1;
    }
    core->out_valid = 1;
    return 0;
}

static int bad_vr(adaug_core *core, unsigned vr, const char *type) {
    adaug_core_logf(core, 1, "value reference %u is not a %s variable of this FMU (Real: 0.."
                    "%u, Boolean: %u)", vr, type, (unsigned)ADAUG_NR, ADAUG_VR_ADAPTIVE);
    return 1;
}

/* 0 when value may be stored in the Real variable i (0-based), else 1; logs why not. */
static int check_value(adaug_core *core, size_t i, double value) {
    if (!isfinite(value)) {
        adaug_core_logf(core, 1, "%s = %g rejected: inputs and parameters must be finite "
                        "numbers", adaug_real_names[i], value);
        return 1;
    }
    if ((adaug_lo_kind[i] == 1 && !(value >= adaug_lo[i]))
        || (adaug_lo_kind[i] == 2 && !(value > adaug_lo[i]))) {
        adaug_core_logf(core, 1, "%s = %.17g rejected: it must be %s %g (%s); set a value in "
                        "that range", adaug_real_names[i], value,
                        adaug_lo_kind[i] == 1 ? ">=" : ">", adaug_lo[i], adaug_range_why[i]);
        return 1;
    }
    return 0;
}

ADAUG_INTERNAL int adaug_core_get_real(adaug_core *core, unsigned vr, double *value) {
    if (vr == ADAUG_VR_TIME) {
        *value = core->d.time;
        return 0;
    }
    if (vr < 1 || vr > ADAUG_NR) return bad_vr(core, vr, "Real");
    if (vr > ADAUG_NU + ADAUG_NP) {
        if (update_outputs(core)) return 1;
        *value = core->out[vr - 1 - ADAUG_NU - ADAUG_NP];
        return 0;
    }
    *value = core->d.v[vr - 1];
    return 0;
}

ADAUG_INTERNAL int adaug_core_set_real(adaug_core *core, unsigned vr, double value) {
    if (vr == ADAUG_VR_TIME || vr > ADAUG_NR) {
        if (vr == ADAUG_VR_TIME) {
            adaug_core_logf(core, 1, "time (value reference 0) cannot be set");
            return 1;
        }
        return bad_vr(core, vr, "Real");
    }
    if (vr > ADAUG_NU + ADAUG_NP) {
        adaug_core_logf(core, 1, "%s (value reference %u) is an output and cannot be set",
                        adaug_real_names[vr - 1], vr);
        return 1;
    }
    if (check_value(core, vr - 1, value)) return 1;
    if (core->d.phase == ADAUG_TERMINATED) {
        adaug_core_logf(core, 1, "%s cannot be set after fmiTerminate", adaug_real_names[vr - 1]);
        return 1;
    }
    if (adaug_fixed[vr - 1] && core->d.phase == ADAUG_STEP) {
        adaug_core_logf(core, 1, "%s is fixed once the initialization mode is left; set it "
                        "before (or reset the FMU)", adaug_real_names[vr - 1]);
        return 1;
    }
    core->d.v[vr - 1] = value;
    core->out_valid = 0;
    return 0;
}

ADAUG_INTERNAL int adaug_core_get_boolean(adaug_core *core, unsigned vr, int *value) {
    if (vr != ADAUG_VR_ADAPTIVE) return bad_vr(core, vr, "Boolean");
    *value = core->d.adaptive ? 1 : 0;
    return 0;
}

ADAUG_INTERNAL int adaug_core_set_boolean(adaug_core *core, unsigned vr, int value) {
    if (vr != ADAUG_VR_ADAPTIVE) return bad_vr(core, vr, "Boolean");
    if (core->d.phase == ADAUG_TERMINATED) {
        adaug_core_logf(core, 1, "adaptive cannot be set after fmiTerminate");
        return 1;
    }
    core->d.adaptive = value ? 1 : 0;
    core->out_valid = 0;
    return 0;
}

/* One unit in the last place of |x|. */
static double ulp(double x) {
    x = fabs(x);
    return nextafter(x, INFINITY) - x;
}

/* The tolerance (s) within which two communication times are the same instant: 1e-6 T, or
   four units in the last place of the larger when that is more (epoch start times). */
static double time_tolerance(double a, double b) {
    double u = 4.0 * ulp(fabs(a) > fabs(b) ? a : b);
    double r = ADAUG_INSTANT_TOL * ADAUG_T;
    return u > r ? u : r;
}

ADAUG_INTERNAL int adaug_core_do_step(adaug_core *core, double t, double h) {
    adaug_data saved;
    int cached;
    double q, n_f, frac, tol, tau_end, inp[ADAUG_NI];
    const double *use;
    long long n, j;
    size_t i;
    if (core->d.phase != ADAUG_STEP) {
        adaug_core_logf(core, 1, "doStep called outside Step Mode (before the initialization "
                        "mode was left, or after terminate)");
        return 1;
    }
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
        adaug_core_logf(core, 1, "communication step size %.17g s at t = %.17g s: it must be a "
                        "positive, finite number of seconds", h, t);
        return 1;
    }
    /* the master's communication point must be the FMU's own time: a jump would silently
       skip samples (ahead) or leave the state where it is (back) */
    if (fabs(t - core->d.time) > time_tolerance(t, core->d.time)) {
        adaug_core_logf(core, 1, "currentCommunicationPoint = %.17g s, but the FMU is at "
                        "%.17g s (the end of its last step; a jump of %+.6g s): step on from "
                        "%.17g s, or restore an FMU state saved at %.17g s to go back",
                        t, core->d.time, t - core->d.time, core->d.time, t);
        return 1;
    }
    /* the samples this step runs: tau + h in samples, an instant when within the tolerance
       of a whole number (the larger of 1e-6 and the rounding of the communication time) */
    q = (core->d.tau + h) / ADAUG_T;
    tol = time_tolerance(t + h, t + h) / ADAUG_T;
    n_f = floor(q);
    frac = q - n_f;
    if (frac >= 1.0 - tol) {
        n_f += 1.0;
        tau_end = 0.0;
    } else if (frac <= tol) {
        tau_end = 0.0;
    } else {
        tau_end = (core->d.tau + h) - n_f * ADAUG_T;
        if (tau_end < 0.0) tau_end = 0.0;
    }
    if (n_f > ADAUG_MAX_STEP_SAMPLES) {
        adaug_core_logf(core, 1, "a communication step of %.17g s runs %.0f samples of %g s, "
                        "more than %.0f in one call: take smaller steps", h, n_f, ADAUG_T,
                        ADAUG_MAX_STEP_SAMPLES);
        return 1;
    }
    n = (long long)n_f;
    saved = core->d;  /* a failed step leaves the FMU as it was */
    /* s_tmp holds the sample of this instant with the inputs set now when the outputs were
       read here and nothing changed since (any set or step clears out_valid) */
    cached = core->out_valid && core->next_valid && !core->d.inside;
    core->next_valid = 0;
    for (j = 0; j < n; j++) {
        if (core->d.inside) {
            use = core->d.inp_k;  /* the sample started at its instant, with those inputs */
        } else {
            inputs_now(core, inp);
            use = inp;
        }
        if (cached) {
            cached = 0;  /* the outputs read at this instant already ran this sample */
        } else if (eval(core, core->d.s, use, core->s_tmp, core->out) != 0) {
            adaug_core_logf(core, 1, "evaluating the sample at t = %.9g s failed",
                            instant(core));
            core->d = saved;
            core->out_valid = 0;
            return 1;
        }
        for (i = 0; i < ADAUG_NS; i++) {
            if (!isfinite(core->s_tmp[i])) {
                adaug_core_logf(core, 1, "state %u is not finite after the sample at t = %.9g "
                                "s; the step is rejected and the state kept (lower the gains "
                                "or the inputs)", (unsigned)i, instant(core));
                core->d = saved;
                core->out_valid = 0;
                return 1;
            }
        }
        memcpy(core->d.s, core->s_tmp, sizeof core->d.s);
        core->d.k += 1;
        core->d.inside = 0;
    }
    if (tau_end > 0.0) {
        if (!core->d.inside) inputs_now(core, core->d.inp_k);  /* sampled at the instant */
        core->d.inside = 1;
    } else {
        core->d.inside = 0;
    }
    core->d.tau = tau_end;
    core->d.time = t + h;
    core->out_valid = 0;
    return 0;
}

static int all_finite(const double *x, size_t n) {
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* 0 when d is a state this FMU wrote and may continue from, else 1 (logged). */
ADAUG_INTERNAL int adaug_core_check_state(adaug_core *core, const adaug_data *d) {
    size_t i;
    const char *bad = NULL;
    if (d->magic != ADAUG_STATE_MAGIC || d->size != (unsigned long long)sizeof(adaug_data)) {
        adaug_core_logf(core, 1, "the FMU state is not one of an adaug FMU of this layout "
                        "(wrong size or tag); restore a state this FMU saved");
        return 1;
    }
    if (d->fmi != ADAUG_FMI_VERSION) {
        adaug_core_logf(core, 1, "the FMU state was saved by the FMI %llu interface of an "
                        "FMU; this is its FMI %d interface: restore a state saved by this one",
                        d->fmi, ADAUG_FMI_VERSION);
        return 1;
    }
    if (d->fingerprint != fingerprint()) {
        adaug_core_logf(core, 1, "the FMU state belongs to another design (its fingerprint "
                        "%016llx is not this FMU's %016llx, from instantiation token %s)",
                        d->fingerprint, fingerprint(), ADAUG_TOKEN);
        return 1;
    }
    if (d->checksum != checksum(d)) {
        adaug_core_logf(core, 1, "the FMU state is corrupted (checksum %016llx, its contents "
                        "give %016llx); restore an unmodified copy", d->checksum, checksum(d));
        return 1;
    }
    if (d->k < 0 || (double)d->k > 9007199254740992.0) bad = "the sample count k";
    else if (!(d->tau >= 0.0 && d->tau < ADAUG_T)) bad = "the time since the last instant";
    else if ((d->inside != 0) != (d->tau > 0.0)) bad = "the between-instants flag";
    else if (d->adaptive != 0 && d->adaptive != 1) bad = "adaptive";
    else if (d->phase < ADAUG_INSTANTIATED || d->phase > ADAUG_TERMINATED) bad = "the mode";
    else if (!isfinite(d->t0) || !isfinite(d->time)) bad = "the start or communication time";
    else if (!all_finite(d->s, ADAUG_NS) || !all_finite(d->inp_k, ADAUG_NI)) bad = "the state";
    if (bad) {
        adaug_core_logf(core, 1, "the FMU state is out of range (%s: k = %lld, tau = %g s); "
                        "restore a state this FMU saved", bad, d->k, d->tau);
        return 1;
    }
    for (i = 0; i < ADAUG_NU + ADAUG_NP; i++)
        if (check_value(core, i, d->v[i])) {
            adaug_core_logf(core, 1, "the FMU state is out of range (%s); restore a state this "
                            "FMU saved", adaug_real_names[i]);
            return 1;
        }
    return 0;
}

/* 0 when the current mode is one of modes (ADAUG_IN bits), else 1: the call is logged
   with the mode it came in and the modes that allow it (names of the wrapper's standard). */
ADAUG_INTERNAL int adaug_core_allowed(adaug_core *core, unsigned modes, const char *function,
                                      const char *const mode_names[4]) {
    char list[160];
    size_t len = 0;
    int p;
    if (core->d.phase >= 0 && core->d.phase <= 3 && (modes & ADAUG_IN(core->d.phase))) return 0;
    list[0] = '\0';
    for (p = 0; p < 4; p++) {
        if (!(modes & ADAUG_IN(p))) continue;
        len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", len ? ", " : "",
                                mode_names[p]);
        if (len >= sizeof list) break;
    }
    adaug_core_logf(core, 1, "%s is not allowed in %s (the standard's state machine allows it "
                    "in: %s)", function,
                    core->d.phase >= 0 && core->d.phase <= 3 ? mode_names[core->d.phase]
                                                             : "an unknown mode",
                    len ? list : "no mode of this FMU");
    return 1;
}
