/* The variadic logger callback that an FMI 2.0 FMU calls, and the memory callbacks.
 *
 * Stable Rust cannot define a C-variadic function, so this shim formats the message with
 * vsnprintf and hands the finished text to a non-variadic Rust function. It finds that function
 * in the component environment: the environment is a Rust `#[repr(C)]` struct whose first field
 * is the sink (see `LogSink` in src/ffi/mod.rs), so this file names no Rust symbol and the link
 * has no cycle between the C archive and the Rust code. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2Functions.h"

typedef void (*ppctl_fmi2_sink)(void *environment, const char *instance_name, int status,
                                const char *category, const char *message);

/* The head of the Rust-side environment struct. */
typedef struct {
    ppctl_fmi2_sink sink;
} ppctl_fmi2_environment;

void ppctl_fmi2_logger(fmi2ComponentEnvironment environment, fmi2String instance_name,
                       fmi2Status status, fmi2String category, fmi2String message, ...) {
    ppctl_fmi2_environment *env = (ppctl_fmi2_environment *)environment;
    char stack[1024];
    char *text = stack;
    char *heap = NULL;
    va_list args;
    int n;

    if (env == NULL || env->sink == NULL) {
        return;
    }
    if (message == NULL) {
        env->sink(environment, instance_name, (int)status, category, "");
        return;
    }
    va_start(args, message);
    n = vsnprintf(stack, sizeof stack, message, args);
    va_end(args);
    if (n < 0) {
        /* A format the C library refuses: pass the format itself, unexpanded. */
        text = (char *)message;
    } else if ((size_t)n >= sizeof stack) {
        heap = (char *)malloc((size_t)n + 1);
        if (heap != NULL) {
            va_start(args, message);
            vsnprintf(heap, (size_t)n + 1, message, args);
            va_end(args);
            text = heap;
        }
        /* Out of memory: the first sizeof stack - 1 bytes, already in `stack`. */
    }
    env->sink(environment, instance_name, (int)status, category, text);
    free(heap);
}

void *ppctl_fmi2_allocate(size_t nobj, size_t size) {
    return calloc(nobj, size);
}

void ppctl_fmi2_free(void *obj) {
    free(obj);
}
