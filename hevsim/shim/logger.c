/* The variadic fmi2CallbackLogger the master hands to the FMUs: formats the message with
 * vsnprintf and passes the finished text to the Rust function hevsim_log_message. */
#include <stdarg.h>
#include <stdio.h>

void hevsim_log_message(void *environment, const char *instance, int status, const char *category,
                        const char *message);

void hevsim_fmi2_logger(void *environment, const char *instance, int status, const char *category,
                        const char *format, ...) {
    char buffer[4096];
    va_list args;
    va_start(args, format);
    int n = vsnprintf(buffer, sizeof buffer, format ? format : "", args);
    va_end(args);
    if (n < 0) {
        buffer[0] = '\0';
    }
    hevsim_log_message(environment, instance ? instance : "", status, category ? category : "", buffer);
}
