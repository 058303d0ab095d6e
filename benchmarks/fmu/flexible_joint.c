/* The flexible-joint arm of benchmarks/flexible-joint.toml as an FMI 2.0 model-exchange FMU,
 * written against the standard's headers (crates/ppctl-fmi-import/include). In normal form of
 * order 4, the link angle y = x1 and its derivatives:
 *
 *     x1' = x2,  x2' = x3,  x3' = x4,
 *     x4' = f + u + d,  f = a sin(x1) x2^2 - a cos(x1) x3 - (k_j + k_i) x3 - k_j a sin(x1)
 *
 * with a = MgL/I = 10, k_i = k/I = 100, k_j = k/J = 100: the benchmark's
 * f = 10*sin(x1)*x2^2 - 10*cos(x1)*x3 - 200*x3 - 1000*sin(x1). u is the torque after ppctl's
 * actuator (the dead-zone's slope 100 is the gear's input gain), d the disturbance.
 *
 * f is computed with the operations in the order ppctl evaluates the expression (x2^2 first,
 * then left to right), so that with these parameters the two plants agree to the last bit
 * wherever sin and cos do. States x1..x4 (outputs, initial = exact, start [0.4, 0, 0, 0]), their
 * derivatives der(x1)..der(x4); tunable parameters a, k_i, k_j; no event indicators, no time
 * events. Built by build.py. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

/* The GUID modelDescription.xml names; build.py checks that it does. */
#define GUID "{6a0f3c2e-8d41-4b7a-9e15-f1e7b0c40036}"

enum {
    VR_U = 0,
    VR_D = 1,
    VR_X1 = 2, /* x1..x4: 2..5 */
    VR_A = 6,
    VR_K_I = 7,
    VR_K_J = 8,
    VR_DER_X1 = 9, /* der(x1)..der(x4): 9..12 */
    VR_TIME = 13
};

#define N_STATES 4

typedef struct {
    double time;
    double x[N_STATES];
    double u, d;
    double a, k_i, k_j;
} Model;

typedef struct {
    Model model;
    char *name;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
} Instance;

static void defaults(Model *m) {
    m->time = 0.0;
    m->x[0] = 0.4;
    m->x[1] = 0.0;
    m->x[2] = 0.0;
    m->x[3] = 0.0;
    m->u = 0.0;
    m->d = 0.0;
    m->a = 10.0;
    m->k_i = 100.0;
    m->k_j = 100.0;
}

static void derivatives(const Model *m, double dx[N_STATES]) {
    double x1 = m->x[0], x2 = m->x[1], x3 = m->x[2];
    double f = m->a * sin(x1) * (x2 * x2) - m->a * cos(x1) * x3 - (m->k_j + m->k_i) * x3 -
               m->k_j * m->a * sin(x1);
    dx[0] = m->x[1];
    dx[1] = m->x[2];
    dx[2] = m->x[3];
    dx[3] = f + m->u + m->d;
}

/* The value of a variable, 0 on success, -1 for an unknown value reference. */
static int get(const Model *m, unsigned vr, double *value) {
    double dx[N_STATES];
    if (vr >= VR_X1 && vr < VR_X1 + N_STATES) {
        *value = m->x[vr - VR_X1];
        return 0;
    }
    if (vr >= VR_DER_X1 && vr < VR_DER_X1 + N_STATES) {
        derivatives(m, dx);
        *value = dx[vr - VR_DER_X1];
        return 0;
    }
    switch (vr) {
    case VR_U: *value = m->u; return 0;
    case VR_D: *value = m->d; return 0;
    case VR_A: *value = m->a; return 0;
    case VR_K_I: *value = m->k_i; return 0;
    case VR_K_J: *value = m->k_j; return 0;
    case VR_TIME: *value = m->time; return 0;
    default: return -1;
    }
}

/* Sets a variable, 0 on success, -1 for an unknown value reference, -2 for one that cannot be
 * set (a derivative or the time). */
static int set(Model *m, unsigned vr, double value) {
    if (vr >= VR_X1 && vr < VR_X1 + N_STATES) {
        m->x[vr - VR_X1] = value;
        return 0;
    }
    if ((vr >= VR_DER_X1 && vr < VR_DER_X1 + N_STATES) || vr == VR_TIME) return -2;
    switch (vr) {
    case VR_U: m->u = value; return 0;
    case VR_D: m->d = value; return 0;
    case VR_A: m->a = value; return 0;
    case VR_K_I: m->k_i = value; return 0;
    case VR_K_J: m->k_j = value; return 0;
    default: return -1;
    }
}

static char *copy_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *copy = malloc(n);
    if (copy) memcpy(copy, s, n);
    return copy;
}

/* Formats the message here and hands the logger a format string with no conversions left: a
 * host that cannot read C varargs still gets the whole text. */
static void log_message(fmi2CallbackLogger logger, fmi2ComponentEnvironment environment,
                        const char *name, const char *fmt, ...) {
    char message[256], escaped[512];
    size_t j = 0;
    va_list args;
    if (!logger) return;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    for (size_t i = 0; message[i] && j + 2 < sizeof escaped; i++) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    logger(environment, name, fmi2Error, "logStatusError", escaped);
}

#define log_error(inst, ...) log_message((inst)->logger, (inst)->environment, (inst)->name, __VA_ARGS__)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    (void)c;
    (void)loggingOn;
    (void)nCategories;
    (void)categories;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *inst;
    (void)fmuResourceLocation;
    (void)visible;
    (void)loggingOn;
    if (!functions || !functions->logger) return NULL;
    if (fmuType != fmi2ModelExchange) {
        log_message(functions->logger, functions->componentEnvironment, instanceName,
                    "FlexibleJoint is a model-exchange FMU only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, GUID) != 0) {
        log_message(functions->logger, functions->componentEnvironment, instanceName,
                    "GUID %s does not match the model's %s", fmuGUID ? fmuGUID : "(null)", GUID);
        return NULL;
    }
    inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->name = copy_string(instanceName ? instanceName : "");
    if (!inst->name) {
        free(inst);
        return NULL;
    }
    inst->logger = functions->logger;
    inst->environment = functions->componentEnvironment;
    defaults(&inst->model);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = c;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    ((Instance *)c)->model.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    defaults(&((Instance *)c)->model);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *inst = c;
    for (size_t i = 0; i < nvr; i++) {
        if (get(&inst->model, vr[i], &value[i]) != 0) {
            log_error(inst, "fmi2GetReal: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *inst = c;
    for (size_t i = 0; i < nvr; i++) {
        int r = set(&inst->model, vr[i], value[i]);
        if (r == -1) {
            log_error(inst, "fmi2SetReal: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
        if (r == -2) {
            log_error(inst, "fmi2SetReal: value reference %u is calculated and cannot be set", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

static fmi2Status no_variables(fmi2Component c, const char *function, size_t nvr) {
    if (nvr == 0) return fmi2OK;
    log_error((Instance *)c, "%s: the model has Real variables only", function);
    return fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2GetInteger", nvr);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2GetBoolean", nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2GetString", nvr);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2SetInteger", nvr);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2SetBoolean", nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2SetString", nvr);
}

/* canGetAndSetFMUstate, canSerializeFMUstate and providesDirectionalDerivative are false. */
static fmi2Status unsupported(fmi2Component c, const char *function) {
    log_error((Instance *)c, "%s is not supported", function);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return unsupported(c, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    (void)s;
    return unsupported(c, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return unsupported(c, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    (void)s; (void)size;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size) {
    (void)s; (void)bytes; (void)size;
    return unsupported(c, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *s) {
    (void)s; (void)bytes; (void)size;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    (void)c;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    ((Instance *)c)->model.time = time;
    return fmi2OK;
}

static fmi2Status check_states(fmi2Component c, const char *function, size_t nx) {
    if (nx == N_STATES) return fmi2OK;
    log_error((Instance *)c, "%s: %u states asked for, the model has %d", function, (unsigned)nx, N_STATES);
    return fmi2Error;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    Instance *inst = c;
    if (check_states(c, "fmi2SetContinuousStates", nx) != fmi2OK) return fmi2Error;
    memcpy(inst->model.x, x, sizeof inst->model.x);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives_out[], size_t nx) {
    if (check_states(c, "fmi2GetDerivatives", nx) != fmi2OK) return fmi2Error;
    derivatives(&((Instance *)c)->model, derivatives_out);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    (void)eventIndicators;
    if (ni == 0) return fmi2OK;
    log_error((Instance *)c, "fmi2GetEventIndicators: the model has no event indicators");
    return fmi2Error;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    Instance *inst = c;
    if (check_states(c, "fmi2GetContinuousStates", nx) != fmi2OK) return fmi2Error;
    memcpy(x, inst->model.x, sizeof inst->model.x);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    if (check_states(c, "fmi2GetNominalsOfContinuousStates", nx) != fmi2OK) return fmi2Error;
    for (size_t i = 0; i < nx; i++) x_nominal[i] = 1.0;
    return fmi2OK;
}
