/* Instantiate/free cycles of one FMU binary, for LeakSanitizer (tests/test_leaks.py builds this
 * with -fsanitize=leak). Each cycle runs the whole life of an instance, the FMU-state calls
 * (get, overwrite, serialize, deserialize, set, free), string getters, and the error paths
 * (refused instantiation, a refused call, reset), then frees it. With "leak" as the last
 * argument one FMU state per cycle is deliberately not freed, so the check is seen to fail.
 *
 * usage: cycles BINARY.so GUID RESOURCE_URI CYCLES STRING_VR|-1 [leak]
 *
 * The FMI types are declared here rather than taken from the standard's headers so the
 * harness builds with nothing but a C compiler; they match fmi2TypesPlatform.h. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Byte;
typedef const char *fmi2String;
typedef int fmi2Status;

typedef struct {
    void (*logger)(void *, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static unsigned long messages;

/* Formats every message, as a real importer's logger would, and counts it. */
static void logger(void *env, fmi2String name, fmi2Status status, fmi2String category, fmi2String message, ...) {
    char text[1024];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    (void)env; (void)name; (void)status; (void)category;
    messages++;
}

#define FUNCTIONS(X) \
    X(fmi2Component, fmi2Instantiate, (fmi2String, int, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean)) \
    X(void, fmi2FreeInstance, (fmi2Component)) \
    X(fmi2Status, fmi2SetDebugLogging, (fmi2Component, fmi2Boolean, size_t, const fmi2String[])) \
    X(fmi2Status, fmi2SetupExperiment, (fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real)) \
    X(fmi2Status, fmi2EnterInitializationMode, (fmi2Component)) \
    X(fmi2Status, fmi2ExitInitializationMode, (fmi2Component)) \
    X(fmi2Status, fmi2Terminate, (fmi2Component)) \
    X(fmi2Status, fmi2Reset, (fmi2Component)) \
    X(fmi2Status, fmi2GetReal, (fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[])) \
    X(fmi2Status, fmi2GetString, (fmi2Component, const fmi2ValueReference[], size_t, fmi2String[])) \
    X(fmi2Status, fmi2SetString, (fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[])) \
    X(fmi2Status, fmi2GetFMUstate, (fmi2Component, fmi2FMUstate *)) \
    X(fmi2Status, fmi2SetFMUstate, (fmi2Component, fmi2FMUstate)) \
    X(fmi2Status, fmi2FreeFMUstate, (fmi2Component, fmi2FMUstate *)) \
    X(fmi2Status, fmi2SerializedFMUstateSize, (fmi2Component, fmi2FMUstate, size_t *)) \
    X(fmi2Status, fmi2SerializeFMUstate, (fmi2Component, fmi2FMUstate, fmi2Byte[], size_t)) \
    X(fmi2Status, fmi2DeSerializeFMUstate, (fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *)) \
    X(fmi2Status, fmi2DoStep, (fmi2Component, fmi2Real, fmi2Real, fmi2Boolean))

#define DECLARE(ret, name, args) static ret(*name) args;
FUNCTIONS(DECLARE)

static int failures;

static void expect(int ok, const char *what, long cycle) {
    if (!ok) {
        fprintf(stderr, "cycle %ld: %s\n", cycle, what);
        if (++failures > 10) exit(2);
    }
}

#define OK(call, what) expect((call) == 0, what, i)

int main(int argc, char **argv) {
    if (argc < 6) {
        fprintf(stderr, "usage: %s BINARY.so GUID RESOURCE_URI CYCLES STRING_VR|-1 [leak]\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s\n", dlerror());
        return 2;
    }
#define RESOLVE(ret, name, args) \
    if (!(*(void **)&name = dlsym(lib, #name))) { fprintf(stderr, "no %s\n", #name); return 2; }
    FUNCTIONS(RESOLVE)
    const char *guid = argv[2], *uri = argv[3];
    long cycles = atol(argv[4]);
    long string_vr = atol(argv[5]);
    int leak = argc > 6 && strcmp(argv[6], "leak") == 0;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    const fmi2String categories[] = {"logEvents", "logStatusError"};
    const fmi2ValueReference unknown = 0xFFFFFFFFu;
    fmi2Real r;

    for (long i = 0; i < cycles; i++) {
        /* Refused instantiations allocate their messages too. */
        expect(fmi2Instantiate("bad", 1, "{not-the-guid}", uri, &cb, 0, 0) == NULL, "bad GUID accepted", i);
        expect(fmi2Instantiate("bad", 1, guid, "file:///no/such/folder/", &cb, 0, 0) == NULL, "bad URI accepted", i);

        fmi2Component c = fmi2Instantiate("cycle", 1, guid, uri, &cb, 0, (fmi2Boolean)(i & 1));
        expect(c != NULL, "instantiate failed", i);
        if (!c) continue;
        OK(fmi2SetDebugLogging(c, 1, 2, categories), "set debug logging");
        if (string_vr >= 0) {
            fmi2ValueReference svr = (fmi2ValueReference)string_vr;
            fmi2String s = NULL;
            OK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), "setup");
            OK(fmi2EnterInitializationMode(c), "enter");
            OK(fmi2GetString(c, &svr, 1, &s), "get string");
            OK(fmi2GetString(c, &svr, 1, &s), "get string again");
        } else {
            OK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), "setup");
            OK(fmi2EnterInitializationMode(c), "enter");
        }
        OK(fmi2ExitInitializationMode(c), "exit");
        double t = 0.0;
        for (int k = 0; k < 5; k++, t += 0.01) OK(fmi2DoStep(c, t, 0.01, 1), "step");

        fmi2FMUstate state = NULL, copy = NULL;
        size_t size = 0;
        OK(fmi2GetFMUstate(c, &state), "get state");
        OK(fmi2GetFMUstate(c, &state), "overwrite state");
        OK(fmi2SerializedFMUstateSize(c, state, &size), "state size");
        fmi2Byte *bytes = malloc(size);
        OK(fmi2SerializeFMUstate(c, state, bytes, size), "serialize");
        OK(fmi2DeSerializeFMUstate(c, bytes, size, &copy), "deserialize");
        OK(fmi2DeSerializeFMUstate(c, bytes, size, &copy), "deserialize in place");
        free(bytes);
        OK(fmi2SetFMUstate(c, copy), "set state");
        OK(fmi2FreeFMUstate(c, &copy), "free copy");
        if (!leak) OK(fmi2FreeFMUstate(c, &state), "free state");

        /* An error, then reset and a second life. */
        expect(fmi2GetReal(c, &unknown, 1, &r) == 3, "unknown vr accepted", i);
        expect(fmi2DoStep(c, t, 0.01, 1) == 3, "step after error accepted", i);
        OK(fmi2Reset(c), "reset");
        OK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), "setup 2");
        OK(fmi2EnterInitializationMode(c), "enter 2");
        OK(fmi2ExitInitializationMode(c), "exit 2");
        OK(fmi2DoStep(c, 0.0, 0.01, 1), "step 2");
        OK(fmi2Terminate(c), "terminate");
        fmi2FreeInstance(c);
    }
    printf("%ld cycles, %lu messages, %d failures\n", cycles, messages, failures);
    return failures ? 1 : 0;
}
