/* A host with no Python in it, as ppctl's Rust importer is: loads an unzipped FMI 2.0
 * co-simulation FMU's binary with dlopen, optionally after loading libpython with RTLD_GLOBAL
 * (a pythonfmu binary leaves the Python C API's symbols undefined), and runs it with u and d held
 * over each step, in THREADS threads at once, each with its own instance.
 *
 * Usage: cs_host UNZIPPED_FMU [--libpython PATH] [--threads N] [--steps N] [--dt H] [--u U] [--d D]
 *                [--set NAME=VALUE]...
 * Prints, per thread, the outputs named x1..x4 that the model has, after the last step. */
#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
} Api;

typedef struct {
    const Api *api;
    const char *guid;
    const char *resources_uri;
    int index, steps;
    double dt, u, d;
    int nset;
    fmi2ValueReference set_vr[16];
    double set_value[16];
    int nout;
    fmi2ValueReference out_vr[4];
    double out[4];
    int failed;
} Job;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    (void)env;
    fprintf(stderr, "[%s %d %s] ", name, status, category);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

/* The value of attribute `name` of the element that starts at `from`, copied into `out`. */
static int attribute(const char *xml, const char *from, const char *name, char *out, size_t size) {
    char key[64];
    const char *start, *end;
    snprintf(key, sizeof key, " %s=\"", name);
    start = strstr(from ? from : xml, key);
    if (!start) return -1;
    start += strlen(key);
    end = strchr(start, '"');
    if (!end || (size_t)(end - start) >= size) return -1;
    memcpy(out, start, (size_t)(end - start));
    out[end - start] = '\0';
    return 0;
}

/* The value reference of the ScalarVariable named `name`, or -1. */
static long value_reference(const char *xml, const char *name) {
    char key[80], vr[32];
    const char *at;
    snprintf(key, sizeof key, "<ScalarVariable name=\"%s\"", name);
    at = strstr(xml, key);
    if (!at || attribute(xml, at, "valueReference", vr, sizeof vr) != 0) return -1;
    return strtol(vr, NULL, 10);
}

static void *run(void *arg) {
    Job *job = arg;
    const Api *api = job->api;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference input_vr[2] = {0, 1};
    char name[32];
    fmi2Component c;
    snprintf(name, sizeof name, "plant%d", job->index);
    c = api->instantiate(name, fmi2CoSimulation, job->guid, job->resources_uri, &callbacks, fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "%s: fmi2Instantiate returned NULL\n", name);
        job->failed = 1;
        return NULL;
    }
    if (job->nset && api->set_real(c, job->set_vr, (size_t)job->nset, job->set_value) != fmi2OK) job->failed = 1;
    if (api->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK) job->failed = 1;
    if (api->enter_init(c) != fmi2OK) job->failed = 1;
    if (api->exit_init(c) != fmi2OK) job->failed = 1;
    for (int k = 0; k < job->steps && !job->failed; k++) {
        double inputs[2] = {job->u, job->d};
        if (api->set_real(c, input_vr, 2, inputs) != fmi2OK) job->failed = 1;
        if (api->do_step(c, k * job->dt, job->dt, fmi2True) != fmi2OK) job->failed = 1;
    }
    if (api->get_real(c, job->out_vr, (size_t)job->nout, job->out) != fmi2OK) job->failed = 1;
    api->terminate(c);
    api->free_instance(c);
    return NULL;
}

static void *symbol(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (!f) {
        fprintf(stderr, "dlsym %s: %s\n", name, dlerror());
        exit(1);
    }
    return f;
}

int main(int argc, char **argv) {
    const char *folder, *libpython = NULL;
    int threads = 1, steps = 1000;
    double dt = 1e-3, u = 0.5, d = 0.1;
    char path[PATH_MAX], real[PATH_MAX], uri[PATH_MAX + 16], guid[128], identifier[128];
    char *xml;
    long size;
    FILE *file;
    void *library;
    Api api;
    Job jobs[8];
    pthread_t ids[8];
    const char *set_names[16];
    double set_values[16];
    int nset = 0, failed = 0;

    if (argc < 2) {
        fprintf(stderr, "usage: %s UNZIPPED_FMU [--libpython PATH] [--threads N] [--steps N] [--dt H] [--u U] "
                        "[--d D] [--set NAME=VALUE]...\n", argv[0]);
        return 2;
    }
    folder = argv[1];
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--libpython")) libpython = argv[i + 1];
        else if (!strcmp(argv[i], "--threads")) threads = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--steps")) steps = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--dt")) dt = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--u")) u = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--d")) d = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--set") && nset < 16) {
            char *eq = strchr(argv[i + 1], '=');
            if (!eq) return 2;
            *eq = '\0';
            set_names[nset] = argv[i + 1];
            set_values[nset++] = atof(eq + 1);
        } else {
            fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (threads < 1 || threads > 8) threads = 1;

    snprintf(path, sizeof path, "%s/modelDescription.xml", folder);
    file = fopen(path, "rb");
    if (!file) {
        perror(path);
        return 1;
    }
    fseek(file, 0, SEEK_END);
    size = ftell(file);
    rewind(file);
    xml = calloc(1, (size_t)size + 1);
    if (fread(xml, 1, (size_t)size, file) != (size_t)size) return 1;
    fclose(file);
    if (attribute(xml, NULL, "guid", guid, sizeof guid) || attribute(xml, NULL, "modelIdentifier", identifier, sizeof identifier)) {
        fprintf(stderr, "no guid or modelIdentifier in %s\n", path);
        return 1;
    }

    if (libpython) {
        if (!dlopen(libpython, RTLD_NOW | RTLD_GLOBAL)) {
            fprintf(stderr, "dlopen %s: %s\n", libpython, dlerror());
            return 1;
        }
        printf("loaded %s with RTLD_GLOBAL\n", libpython);
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", folder, identifier);
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        return 1;
    }
    api.instantiate = (fmi2InstantiateTYPE *)symbol(library, "fmi2Instantiate");
    api.free_instance = (fmi2FreeInstanceTYPE *)symbol(library, "fmi2FreeInstance");
    api.setup = (fmi2SetupExperimentTYPE *)symbol(library, "fmi2SetupExperiment");
    api.enter_init = (fmi2EnterInitializationModeTYPE *)symbol(library, "fmi2EnterInitializationMode");
    api.exit_init = (fmi2ExitInitializationModeTYPE *)symbol(library, "fmi2ExitInitializationMode");
    api.set_real = (fmi2SetRealTYPE *)symbol(library, "fmi2SetReal");
    api.get_real = (fmi2GetRealTYPE *)symbol(library, "fmi2GetReal");
    api.do_step = (fmi2DoStepTYPE *)symbol(library, "fmi2DoStep");
    api.terminate = (fmi2TerminateTYPE *)symbol(library, "fmi2Terminate");

    snprintf(path, sizeof path, "%s/resources", folder);
    if (!realpath(path, real)) {
        perror(path);
        return 1;
    }
    snprintf(uri, sizeof uri, "file://%s", real);

    for (int t = 0; t < threads; t++) {
        Job *job = &jobs[t];
        memset(job, 0, sizeof *job);
        job->api = &api;
        job->guid = guid;
        job->resources_uri = uri;
        job->index = t;
        job->steps = steps;
        job->dt = dt;
        job->u = u;
        job->d = d;
        for (int s = 0; s < nset; s++) {
            long vr = value_reference(xml, set_names[s]);
            if (vr < 0) {
                fprintf(stderr, "no variable %s\n", set_names[s]);
                return 1;
            }
            job->set_vr[job->nset] = (fmi2ValueReference)vr;
            job->set_value[job->nset++] = set_values[s];
        }
        for (int i = 1; i <= 4; i++) {
            char name[8];
            long vr;
            snprintf(name, sizeof name, "x%d", i);
            vr = value_reference(xml, name);
            if (vr >= 0) job->out_vr[job->nout++] = (fmi2ValueReference)vr;
        }
        pthread_create(&ids[t], NULL, run, job);
    }
    for (int t = 0; t < threads; t++) {
        pthread_join(ids[t], NULL);
        failed |= jobs[t].failed;
        printf("thread %d:", t);
        for (int i = 0; i < jobs[t].nout; i++) printf(" x%d=%.17g", i + 1, jobs[t].out[i]);
        printf("%s\n", jobs[t].failed ? " FAILED" : "");
    }
    return failed;
}
