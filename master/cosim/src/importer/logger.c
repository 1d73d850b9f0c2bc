/* The fmi2CallbackLogger an importer passes to FMUs is variadic; stable Rust cannot define such a
 * function, so this shim formats the message and hands plain text to Rust. */
#include <stdarg.h>
#include <stdio.h>

void hevesim_log_message(void *environment, const char *instance, unsigned int status, const char *category, const char *text);

void hevesim_fmi2_logger(void *environment, const char *instance, unsigned int status, const char *category, const char *message, ...) {
    char text[4096];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "", args);
    va_end(args);
    hevesim_log_message(environment, instance, status, category, text);
}
