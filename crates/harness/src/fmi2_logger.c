/* The FMI 2 logger callback is variadic (printf-style), which stable Rust cannot define.
 * This function formats the message with vsnprintf and hands the finished string to the
 * Rust function whose pointer is the first field of the component environment. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*prrr_forward_fn)(void *environment, const char *instance_name, unsigned int status,
                                const char *category, const char *message);

/* Layout of the Rust `Fmi2Environment` (repr(C)): the forwarder comes first. */
struct prrr_environment_header {
    prrr_forward_fn forward;
};

void prrr_harness_fmi2_logger(void *environment, const char *instance_name, unsigned int status,
                              const char *category, const char *format, ...) {
    if (environment == NULL) {
        return; /* An FMU that loses our environment pointer cannot be answered. */
    }
    prrr_forward_fn forward = ((struct prrr_environment_header *)environment)->forward;
    if (format == NULL) {
        forward(environment, instance_name, status, category, "(null message)");
        return;
    }
    char small[512];
    va_list args;
    va_start(args, format);
    int length = vsnprintf(small, sizeof small, format, args);
    va_end(args);
    if (length < 0) {
        forward(environment, instance_name, status, category, format);
        return;
    }
    if ((size_t)length < sizeof small) {
        forward(environment, instance_name, status, category, small);
        return;
    }
    char *large = malloc((size_t)length + 1);
    if (large == NULL) {
        small[sizeof small - 1] = '\0';
        forward(environment, instance_name, status, category, small);
        return;
    }
    va_start(args, format);
    vsnprintf(large, (size_t)length + 1, format, args);
    va_end(args);
    forward(environment, instance_name, status, category, large);
    free(large);
}
