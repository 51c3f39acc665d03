/* FMI 2.0 Co-Simulation interface of an adaug FMU (see adaug_fmu_core.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "adaug_fmu_core.h"

typedef struct {
    adaug_core core; /* first member: the core's owner is the instance */
    fmi2CallbackFunctions cb;
    char name[256];
    int logging;
} Instance;

/* The logger takes a printf format; many environments print it unformatted, so the message
 * is passed as the format itself with '%' doubled. */
static void log_fmi2(adaug_core *core, int is_error, const char *message) {
    Instance *inst = (Instance *)core;
    char buf[1024];
    size_t i = 0;
    if (!inst->cb.logger) return;
    if (!is_error && !inst->logging) return;
    for (; *message && i + 2 < sizeof buf; message++) {
        if (*message == '%') buf[i++] = '%';
        buf[i++] = *message;
    }
    buf[i] = '\0';
    inst->cb.logger(inst->cb.componentEnvironment, inst->name, is_error ? fmi2Error : fmi2OK,
                    is_error ? "logStatusError" : "logAll", buf);
}

static fmi2Status status(int rc) { return rc ? fmi2Error : fmi2OK; }

/* The FMI 2.0 Co-Simulation state machine (the standard's table of allowed calls; Step
 * Complete is the only step state this FMU reaches: doStep never returns fmi2Pending, and a
 * failed step leaves the instance as it was, in Step Complete). */
static const char *const MODES[4] = {"Instantiated", "Initialization Mode", "Step Complete",
                                     "Terminated"};
#define ANY (ADAUG_IN(ADAUG_INSTANTIATED) | ADAUG_IN(ADAUG_INITIALIZATION) \
             | ADAUG_IN(ADAUG_STEP) | ADAUG_IN(ADAUG_TERMINATED))
#define M_INST ADAUG_IN(ADAUG_INSTANTIATED)
#define M_INIT ADAUG_IN(ADAUG_INITIALIZATION)
#define M_STEP ADAUG_IN(ADAUG_STEP)
#define M_TERM ADAUG_IN(ADAUG_TERMINATED)
#define CORE(c) (&((Instance *)(c))->core)
/* a call in a mode the state machine does not allow is an error, logged, and changes nothing */
#define BEGIN(c, modes, name)                                                     \
    do {                                                                          \
        if (!(c)) return fmi2Error;                                               \
        if (adaug_core_allowed(CORE(c), (modes), (name), MODES)) return fmi2Error; \
    } while (0)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    (void)nCategories;
    (void)categories;
    BEGIN(c, ANY, "fmi2SetDebugLogging");
    ((Instance *)c)->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance *inst;
    (void)fmuResourceLocation;
    (void)visible;
    if (fmuType != fmi2CoSimulation) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError", "this FMU supports Co-Simulation only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, ADAUG_TOKEN) != 0) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError", "GUID %s does not match this FMU (%s)",
                              fmuGUID ? fmuGUID : "(null)", ADAUG_TOKEN);
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    if (functions) inst->cb = *functions;
    strncpy(inst->name, instanceName ? instanceName : ADAUG_MODEL_IDENTIFIER,
            sizeof inst->name - 1);
    inst->logging = loggingOn ? 1 : 0;
    inst->core.log = log_fmi2;
    inst->core.owner = inst;
    adaug_core_init(&inst->core);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    BEGIN(c, M_INST, "fmi2SetupExperiment");
    if (!isfinite(startTime)) {
        adaug_core_logf(CORE(c), 1, "fmi2SetupExperiment: startTime = %g s is not a finite "
                        "number", startTime);
        return fmi2Error;
    }
    adaug_core_start(CORE(c), startTime);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN(c, M_INST, "fmi2EnterInitializationMode");
    ((Instance *)c)->core.d.phase = ADAUG_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    BEGIN(c, M_INIT, "fmi2ExitInitializationMode");
    return status(adaug_core_enter_step(&((Instance *)c)->core));
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN(c, M_STEP, "fmi2Terminate");
    ((Instance *)c)->core.d.phase = ADAUG_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN(c, ANY, "fmi2Reset");
    adaug_core_init(&((Instance *)c)->core);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    size_t i;
    BEGIN(c, M_INIT | M_STEP | M_TERM, "fmi2GetReal");
    for (i = 0; i < nvr; i++)
        if (adaug_core_get_real(&((Instance *)c)->core, vr[i], &value[i])) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    size_t i;
    BEGIN(c, M_INST | M_INIT | M_STEP, "fmi2SetReal");
    for (i = 0; i < nvr; i++)
        if (adaug_core_set_real(&((Instance *)c)->core, vr[i], value[i])) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    size_t i;
    int b;
    BEGIN(c, M_INIT | M_STEP | M_TERM, "fmi2GetBoolean");
    for (i = 0; i < nvr; i++) {
        if (adaug_core_get_boolean(&((Instance *)c)->core, vr[i], &b)) return fmi2Error;
        value[i] = b ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    size_t i;
    BEGIN(c, M_INST | M_INIT | M_STEP, "fmi2SetBoolean");
    for (i = 0; i < nvr; i++)
        if (adaug_core_set_boolean(&((Instance *)c)->core, vr[i], value[i])) return fmi2Error;
    return fmi2OK;
}

static fmi2Status no_such(fmi2Component c, size_t nvr, const char *type, unsigned modes,
                          const char *name) {
    BEGIN(c, modes, name);
    if (nvr == 0) return fmi2OK;
    adaug_core_logf(CORE(c), 1, "this FMU has no %s variables", type);
    return fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    (void)vr;
    (void)value;
    return no_such(c, nvr, "Integer", M_INIT | M_STEP | M_TERM, "fmi2GetInteger");
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    (void)vr;
    (void)value;
    return no_such(c, nvr, "Integer", M_INST | M_INIT | M_STEP, "fmi2SetInteger");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    (void)vr;
    (void)value;
    return no_such(c, nvr, "String", M_INIT | M_STEP | M_TERM, "fmi2GetString");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    (void)vr;
    (void)value;
    return no_such(c, nvr, "String", M_INST | M_INIT | M_STEP, "fmi2SetString");
}

/* ---------------------------------------------------------------- FMU state */
/* A copy of the instance's data stamped with its checksum; restoring or deserializing one
 * checks its tag, FMI version, design fingerprint, checksum and ranges first. */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    adaug_data *d;
    BEGIN(c, ANY, "fmi2GetFMUstate");
    if (!FMUstate) return fmi2Error;
    d = (adaug_data *)(*FMUstate ? *FMUstate : malloc(sizeof(adaug_data)));
    if (!d) return fmi2Error;
    *d = CORE(c)->d;
    adaug_core_stamp(d);
    *FMUstate = d;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    long long phase;
    BEGIN(c, ANY, "fmi2SetFMUstate");
    if (!FMUstate) return fmi2Error;
    if (adaug_core_check_state(CORE(c), (const adaug_data *)FMUstate)) return fmi2Error;
    phase = CORE(c)->d.phase;  /* restoring a state does not change the mode */
    CORE(c)->d = *(const adaug_data *)FMUstate;
    CORE(c)->d.phase = phase;
    CORE(c)->out_valid = 0;
    CORE(c)->next_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN(c, ANY, "fmi2FreeFMUstate");
    if (FMUstate) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    (void)FMUstate;
    BEGIN(c, ANY, "fmi2SerializedFMUstateSize");
    if (!size) return fmi2Error;
    *size = sizeof(adaug_data);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serialized[],
                                 size_t size) {
    BEGIN(c, ANY, "fmi2SerializeFMUstate");
    if (!FMUstate) return fmi2Error;
    if (size < sizeof(adaug_data)) {
        adaug_core_logf(CORE(c), 1, "serialization buffer of %u bytes is too small (%u "
                        "needed)", (unsigned)size, (unsigned)sizeof(adaug_data));
        return fmi2Error;
    }
    if (adaug_core_check_state(CORE(c), (const adaug_data *)FMUstate)) return fmi2Error;
    memcpy(serialized, FMUstate, sizeof(adaug_data));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serialized[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    adaug_data tmp;
    BEGIN(c, ANY, "fmi2DeSerializeFMUstate");
    if (!FMUstate || !serialized) return fmi2Error;
    if (size != sizeof(adaug_data)) {
        adaug_core_logf(CORE(c), 1, "serialized FMU state has %u bytes, expected %u: it is not "
                        "a state of this FMU", (unsigned)size, (unsigned)sizeof(adaug_data));
        return fmi2Error;
    }
    memcpy(&tmp, serialized, sizeof tmp);
    if (adaug_core_check_state(CORE(c), &tmp)) return fmi2Error;
    if (!*FMUstate) *FMUstate = malloc(sizeof(adaug_data));
    if (!*FMUstate) return fmi2Error;
    memcpy(*FMUstate, &tmp, sizeof tmp);
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown[],
                                        size_t nUnknown, const fmi2ValueReference vKnown[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    (void)vUnknown;
    (void)nUnknown;
    (void)vKnown;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    BEGIN(c, M_INIT | M_STEP | M_TERM, "fmi2GetDirectionalDerivative");
    adaug_core_logf(&((Instance *)c)->core, 1, "directional derivatives are not provided"
                           " (providesDirectionalDerivative = false)");
    return fmi2Error;
}

/* ---------------------------------------------------------------- co-simulation */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    BEGIN(c, M_INST | M_INIT | M_STEP, "fmi2SetRealInputDerivatives");
    if (nvr == 0) return fmi2OK;
    adaug_core_logf(&((Instance *)c)->core, 1, "input derivatives are not used: the inputs are "
                    "held over each sample (canInterpolateInputs = false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    BEGIN(c, M_STEP | M_TERM, "fmi2GetRealOutputDerivatives");
    if (nvr == 0) return fmi2OK;
    adaug_core_logf(&((Instance *)c)->core, 1, "output derivatives are not provided "
                    "(maxOutputDerivativeOrder = 0)");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    BEGIN(c, M_STEP, "fmi2DoStep");
    return status(adaug_core_do_step(CORE(c), currentCommunicationPoint,
                                     communicationStepSize));
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    /* allowed in Step In Progress only, which this FMU never enters */
    BEGIN(c, 0u, "fmi2CancelStep");
    return fmi2Error;
}

static fmi2Status no_status(fmi2Component c) {
    BEGIN(c, M_STEP | M_TERM, "fmi2GetStatus");
    adaug_core_logf(&((Instance *)c)->core, 1, "doStep never returns fmi2Pending; no "
                           "status to report");
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s;
    (void)value;
    return no_status(c);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (c && s == fmi2LastSuccessfulTime && value) {
        BEGIN(c, M_STEP | M_TERM, "fmi2GetRealStatus");
        *value = CORE(c)->d.time;
        return fmi2OK;
    }
    return no_status(c);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s;
    (void)value;
    return no_status(c);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    if (c && s == fmi2Terminated && value) {
        BEGIN(c, M_STEP | M_TERM, "fmi2GetBooleanStatus");
        *value = fmi2False;
        return fmi2OK;
    }
    return no_status(c);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    (void)value;
    return no_status(c);
}
