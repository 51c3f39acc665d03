/* The version-independent part of adaug's FMUs: variables, sampled step, state copy.
 *
 * A model is one CasADi-generated function (named ADAUG_EVAL in adaug_fmu_config.h)
 *
 *     eval(s[ADAUG_NS], inp[ADAUG_NI]) -> (s_next[ADAUG_NS], out[ADAUG_NY])
 *
 * that advances the state s by one sample of ADAUG_T seconds with the inputs held, and gives
 * the outputs of that sample, inp = (inputs, adaptive, real parameters). The FMI wrappers
 * (fmi2_wrapper.c, fmi3_wrapper.c) translate FMI calls into the functions below.
 *
 * Value references: 0 = time, 1 .. ADAUG_NR = the Real variables in the order inputs,
 * parameters, outputs, ADAUG_NR + 1 = the Boolean parameter "adaptive".
 *
 * No heap allocation here: every array has a size fixed at generation time.
 */
#ifndef ADAUG_FMU_CORE_H
#define ADAUG_FMU_CORE_H

#include <stddef.h>
#include "adaug_fmu_config.h"

#define ADAUG_NR (ADAUG_NU + ADAUG_NP + ADAUG_NY)
#define ADAUG_NI (ADAUG_NU + 1 + ADAUG_NP)
#define ADAUG_VR_TIME 0u
#define ADAUG_VR_ADAPTIVE ((unsigned)(ADAUG_NR + 1))
#define ADAUG_STATE_MAGIC 0x61646175674d3031ULL /* "adaugM01" */

typedef enum {
    ADAUG_INSTANTIATED = 0,
    ADAUG_INITIALIZATION,
    ADAUG_STEP,
    ADAUG_TERMINATED
} adaug_phase;

/* Everything that makes up the FMU state (copied by get/set/serialize FMU state). */
typedef struct {
    unsigned long long magic;
    unsigned long long size;
    double s[ADAUG_NS];
    double v[ADAUG_NR];
    double time;
    int adaptive;
    int phase;
} adaug_data;

typedef struct adaug_core adaug_core;
typedef void (*adaug_log_fn)(adaug_core *core, int is_error, const char *message);

struct adaug_core {
    adaug_data d;
    double out[ADAUG_NY];
    int out_valid;
    adaug_log_fn log;
    void *owner;
    /* CasADi work arrays */
    const double *arg[ADAUG_SZ_ARG];
    double *res[ADAUG_SZ_RES];
    long long int iw[ADAUG_SZ_IW];
    double w[ADAUG_SZ_W];
    double s_tmp[ADAUG_NS];
};

void adaug_core_init(adaug_core *core);
int adaug_core_get_real(adaug_core *core, unsigned vr, double *value);
int adaug_core_set_real(adaug_core *core, unsigned vr, double value);
int adaug_core_get_boolean(adaug_core *core, unsigned vr, int *value);
int adaug_core_set_boolean(adaug_core *core, unsigned vr, int value);
int adaug_core_do_step(adaug_core *core, double t, double h);
int adaug_core_check_state(adaug_core *core, const adaug_data *d);
void adaug_core_logf(adaug_core *core, int is_error, const char *fmt, ...);

#endif
