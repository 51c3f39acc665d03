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

ADAUG_INTERNAL void adaug_core_init(adaug_core *core) {
    size_t i;
    memset(&core->d, 0, sizeof core->d);
    core->d.magic = ADAUG_STATE_MAGIC;
    core->d.size = (unsigned long long)sizeof(adaug_data);
    for (i = 0; i < ADAUG_NS; i++) core->d.s[i] = adaug_s0[i];
    for (i = 0; i < ADAUG_NR; i++) core->d.v[i] = adaug_v0[i];
    core->d.adaptive = ADAUG_ADAPTIVE_START;
    adaug_core_start(core, 0.0);
    core->d.phase = ADAUG_INSTANTIATED;
}

ADAUG_INTERNAL void adaug_core_start(adaug_core *core, double start_time) {
    core->d.time = start_time;
    core->d.t0 = start_time;
    core->d.k = 0;
    core->d.inside = 0;
    core->out_valid = 0;
}

/* The inputs of the model as they are set now: inputs, adaptive, real parameters. */
static void inputs_now(const adaug_core *core, double *inp) {
    size_t i;
    for (i = 0; i < ADAUG_NU; i++) inp[i] = core->d.v[i];
    inp[ADAUG_NU] = core->d.adaptive ? 1.0 : 0.0;
    for (i = 0; i < ADAUG_NP; i++) inp[ADAUG_NU + 1 + i] = core->d.v[ADAUG_NU + i];
}

/* Leave the initialization mode: the state at the start from the parameters set now (a
   closed loop's initial plant state and the first held measurement). */
ADAUG_INTERNAL int adaug_core_enter_step(adaug_core *core) {
    double inp[ADAUG_NI];
    inputs_now(core, inp);
    core->arg[0] = inp;
    core->res[0] = core->d.s;
    if (ADAUG_INIT(core->arg, core->res, core->iw, core->w, 0) != 0) {
        adaug_core_logf(core, 1, "computing the initial state failed");
        return 1;
    }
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
    if (core->d.inside) {
        tau = core->d.time - instant(core);
        core->arg[0] = core->d.s;
        core->arg[1] = core->d.inp_k;
        core->arg[2] = &tau;
        core->res[0] = core->out;
        rc = ADAUG_BETWEEN(core->arg, core->res, core->iw, core->w, 0);
    } else {
        inputs_now(core, inp);
        rc = eval(core, core->d.s, inp, core->s_tmp, core->out);
        core->next_valid = rc == 0;  /* s_tmp is the next sample's state: doStep reuses it */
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
    if (!isfinite(value)) {
        adaug_core_logf(core, 1, "%s = %g rejected: inputs and parameters must be finite "
                        "numbers", adaug_real_names[vr - 1], value);
        return 1;
    }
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
    *value = core->d.adaptive;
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

ADAUG_INTERNAL int adaug_core_do_step(adaug_core *core, double t, double h) {
    adaug_data saved;
    int cached;
    /* a communication point within 1e-6 T of an instant is that instant: a master that
       adds its step sizes drifts from k T by rounding (1e-12 s after 8000 steps of 1 ms) */
    double target, eps = 1e-6 * ADAUG_T, inp[ADAUG_NI];
    const double *use;
    size_t i;
    if (core->d.phase != ADAUG_STEP) {
        adaug_core_logf(core, 1, "doStep called before the initialization mode was left "
                        "(or after terminate)");
        return 1;
    }
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
        adaug_core_logf(core, 1, "communication step size %.17g s at t = %.17g s: it must be a "
                        "positive, finite number of seconds", h, t);
        return 1;
    }
    target = t + h;
    saved = core->d;  /* a failed step leaves the FMU as it was */
    /* s_tmp holds the sample of this instant with the inputs set now when the outputs were
       read here and nothing changed since (any set or step clears out_valid) */
    cached = core->out_valid && core->next_valid && !core->d.inside;
    core->next_valid = 0;
    while (core->d.t0 + (double)(core->d.k + 1) * ADAUG_T <= target + eps) {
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
    if (!core->d.inside && target > instant(core) + eps) {
        inputs_now(core, core->d.inp_k);  /* the controller sampled them at the instant */
        core->d.inside = 1;
    }
    core->d.time = target;
    core->out_valid = 0;
    return 0;
}

ADAUG_INTERNAL int adaug_core_check_state(adaug_core *core, const adaug_data *d) {
    if (d->magic != ADAUG_STATE_MAGIC || d->size != (unsigned long long)sizeof(adaug_data)) {
        adaug_core_logf(core, 1, "the FMU state is not one of this FMU (wrong size or tag)");
        return 1;
    }
    return 0;
}
