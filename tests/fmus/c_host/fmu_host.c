/* Minimal FMI 2.0 co-simulation host in C (no Python of its own), used by the tests to
 * show that the mil FMUs run in a C importer when libpython is preloaded:
 *
 *   LD_PRELOAD=<libpython3.x.so> PYTHONPATH=<site-packages with numpy, casadi> \
 *     ./fmu_host UNZIPPED_FMU_DIR MODEL_IDENTIFIER GUID STEPS STEP_SIZE \
 *                [init:VR=VALUE ...] [initi:VR=INT ...] [in:VR=VALUE ...] [inb:VR=0|1 ...]
 *                [out:VR ...]
 *
 * init: Reals and initi: Integers set in initialization mode; in: Reals and inb: Booleans
 * set before every step; out: Reals printed after every step (one line per step, space
 * separated, %.17g).
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    fprintf(stderr, "[%s] status %d %s: %s\n", name, (int)status, category ? category : "",
            message);
}

#define LOAD(name) \
    name##TYPE *name = (name##TYPE *)dlsym(lib, #name); \
    if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }

int main(int argc, char **argv) {
    if (argc < 6) {
        fprintf(stderr, "usage: %s DIR ID GUID STEPS STEP_SIZE [init:VR=V] [in:VR=V] [out:VR]\n",
                argv[0]);
        return 2;
    }
    const char *dir = argv[1], *id = argv[2], *guid = argv[3];
    int steps = atoi(argv[4]);
    double h = atof(argv[5]);
    char path[4096], resources[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(resources, sizeof resources, "file://%s/resources", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2GetReal) LOAD(fmi2DoStep)
    LOAD(fmi2SetBoolean) LOAD(fmi2SetInteger)
    LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("c_host", fmi2CoSimulation, guid, resources, &cb,
                                      fmi2False, fmi2False);
    if (!c) { fprintf(stderr, "instantiate failed\n"); return 3; }
    if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning) return 3;
    if (fmi2EnterInitializationMode(c) > fmi2Warning) return 3;
    fmi2ValueReference out_vr[64];
    int n_out = 0;
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 6; i < argc; i++) {
            fmi2ValueReference vr;
            double value;
            int integer;
            if (pass == 0 && sscanf(argv[i], "init:%u=%lf", &vr, &value) == 2) {
                if (fmi2SetReal(c, &vr, 1, &value) > fmi2Warning) return 3;
            } else if (pass == 0 && sscanf(argv[i], "initi:%u=%d", &vr, &integer) == 2) {
                if (fmi2SetInteger(c, &vr, 1, &integer) > fmi2Warning) return 3;
            } else if (pass == 0 && sscanf(argv[i], "out:%u", &vr) == 1 && n_out < 64) {
                out_vr[n_out++] = vr;
            }
        }
    }
    if (fmi2ExitInitializationMode(c) > fmi2Warning) return 3;
    double t = 0.0, values[64];
    for (int k = 0; k < steps; k++) {
        for (int i = 6; i < argc; i++) {
            fmi2ValueReference vr;
            double value;
            int flag;
            if (sscanf(argv[i], "in:%u=%lf", &vr, &value) == 2) {
                if (fmi2SetReal(c, &vr, 1, &value) > fmi2Warning) return 3;
            } else if (sscanf(argv[i], "inb:%u=%d", &vr, &flag) == 2) {
                fmi2Boolean b = flag ? fmi2True : fmi2False;
                if (fmi2SetBoolean(c, &vr, 1, &b) > fmi2Warning) return 3;
            }
        }
        if (fmi2DoStep(c, t, h, fmi2True) > fmi2Warning) return 3;
        t += h;
        if (fmi2GetReal(c, out_vr, n_out, values) > fmi2Warning) return 3;
        for (int j = 0; j < n_out; j++) printf(j ? " %.17g" : "%.17g", values[j]);
        printf("\n");
        fflush(stdout);
    }
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return 0;
}
