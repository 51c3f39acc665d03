/* The version-independent part of adaug's FMUs: variables, sampled step, state copy.
 *
 * A model is two CasADi-generated functions (named in adaug_fmu_config.h)
 *
 *     ADAUG_EVAL(s[ADAUG_NS], inp[ADAUG_NI]) -> (s_next[ADAUG_NS], out[ADAUG_NY])
 *     ADAUG_BETWEEN(s, inp, tau) -> out[ADAUG_NY]
 *     ADAUG_INIT(inp) -> s0[ADAUG_NS]   (at the end of the initialization mode)
 *
 * The first advances the state s by one sample of ADAUG_T seconds with the inputs held, and
 * gives the outputs of that sample, inp = (inputs, adaptive, real parameters); the second
 * gives the outputs tau seconds (0 <= tau < T) after the sample instant of s, with the
 * inputs latched at that instant. The FMI wrappers (fmi2_wrapper.c, fmi3_wrapper.c)
 * translate FMI calls into the functions below.
 *
 * Any communication step: the state d.s is the one at the sample instant t0 + k T. A step
 * runs every sample whose end it reaches; the controller samples the inputs at each instant
 * (the value set at the last communication point at or before it). A step that ends between
 * two instants latches the inputs of the instant before it (inside = 1) and leaves s there:
 * the outputs then come from ADAUG_BETWEEN, so the results at the instants do not depend on
 * the master's step sizes.
 *
 * Every function here is ADAUG_INTERNAL (static in the unity build of the FMU).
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
#define ADAUG_STATE_MAGIC 0x61646175674d3032ULL /* "adaugM02" */

#ifndef ADAUG_INTERNAL
#define ADAUG_INTERNAL
#endif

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
    double s[ADAUG_NS];           /* the state at the sample instant t0 + k T */
    double v[ADAUG_NR];
    double inp_k[ADAUG_NI];       /* the inputs latched at that instant (inside = 1) */
    double time;                  /* the communication time */
    double t0;                    /* the start time */
    long long k;                  /* samples run since the start */
    int inside;                   /* time is after the instant of s, inputs latched */
    int adaptive;
    int phase;
} adaug_data;

typedef struct adaug_core adaug_core;
typedef void (*adaug_log_fn)(adaug_core *core, int is_error, const char *message);

struct adaug_core {
    adaug_data d;
    double out[ADAUG_NY];
    int out_valid;               /* out holds the outputs of the current data */
    int next_valid;              /* ... and s_tmp the state after the sample at this instant */
    adaug_log_fn log;
    void *owner;
    /* CasADi work arrays */
    const double *arg[ADAUG_SZ_ARG];
    double *res[ADAUG_SZ_RES];
    long long int iw[ADAUG_SZ_IW];
    double w[ADAUG_SZ_W];
    double s_tmp[ADAUG_NS];
};

ADAUG_INTERNAL void adaug_core_init(adaug_core *core);
ADAUG_INTERNAL void adaug_core_start(adaug_core *core, double start_time);
ADAUG_INTERNAL int adaug_core_enter_step(adaug_core *core);
ADAUG_INTERNAL int adaug_core_get_real(adaug_core *core, unsigned vr, double *value);
ADAUG_INTERNAL int adaug_core_set_real(adaug_core *core, unsigned vr, double value);
ADAUG_INTERNAL int adaug_core_get_boolean(adaug_core *core, unsigned vr, int *value);
ADAUG_INTERNAL int adaug_core_set_boolean(adaug_core *core, unsigned vr, int value);
ADAUG_INTERNAL int adaug_core_do_step(adaug_core *core, double t, double h);
ADAUG_INTERNAL int adaug_core_check_state(adaug_core *core, const adaug_data *d);
ADAUG_INTERNAL void adaug_core_logf(adaug_core *core, int is_error, const char *fmt, ...);

#endif
