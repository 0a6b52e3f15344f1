/* A minimal FMI master, built twice from this one source: natively for Linux and with zig for
 * Windows (run under Wine), so the two binaries of each FMU run the same experiment under the
 * same master and can be compared (tests/python/test_windows.py).
 *
 * It runs one FMU binary through a fixed-step experiment: FMI 2.0 or 3.0, Co-Simulation, or
 * Model Exchange integrated here with classical fourth-order Runge-Kutta (one step per
 * communication step). Usage: fmi_master JOB OUT
 *
 * JOB is a text file of "key value..." lines written by the test (every real number is the
 * 16-hex-digit bit pattern of an IEEE double, so no decimal conversion of either C library
 * enters the comparison):
 *   fmi 2|3            interface cs|me          library PATH          token TOKEN
 *   resources URI-OR-PATH                       start T0 (bits)       step H (bits)
 *   steps N            states NX (FMI 2.0 ME)   indicators NZ (FMI 2.0 ME)
 *   outputs VR...      outvalues M (FMI 3.0: values of all output arrays)
 *   inputs VR...       invalues K
 *   in V1..VK          N lines: the inputs set at t0 + i*H before step i (i = 0..N-1)
 * OUT gets one line per communication point t0 + i*H, i = 0..N: the bits of t and of the M
 * outputs, in hex. Any status worse than fmi2Warning/fmi3Warning: message on stderr, exit 1.
 */
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <windows.h>
static void *open_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *symbol(void *lib, const char *name) {
    return (void *)GetProcAddress((HMODULE)lib, name);
}
#else
#include <dlfcn.h>
static void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *lib, const char *name) { return dlsym(lib, name); }
#endif

#define MAXV 4096

static void die(const char *what) {
    fprintf(stderr, "fmi_master: %s\n", what);
    exit(1);
}

static void *lib;
static void *need(const char *name) {
    void *f = symbol(lib, name);
    if (!f) {
        fprintf(stderr, "fmi_master: the library does not export %s\n", name);
        exit(1);
    }
    return f;
}
#define LOAD(name) name##TYPE *name = (name##TYPE *)need(#name)

static void check(int status, int worst_ok, const char *call) {
    if (status > worst_ok) {
        fprintf(stderr, "fmi_master: %s returned status %d\n", call, status);
        exit(1);
    }
}
#define OK2(call) check((int)(call), fmi2Warning, #call)
#define OK3(call) check((int)(call), fmi3Warning, #call)

/* ---- the job ---- */
static int fmi, me, nsteps, nx, nz;
static char library[4096], token[512], resources[4096];
static double t0, h;
static unsigned out_vr[MAXV], in_vr[MAXV];
static size_t n_out, n_in, out_values, in_values;
static double *inputs; /* nsteps x in_values */

static double from_bits(const char *hex) {
    uint64_t u = strtoull(hex, NULL, 16);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static size_t read_list(char *rest, unsigned *vr) {
    size_t n = 0;
    for (char *tok = strtok(rest, " \t\r\n"); tok; tok = strtok(NULL, " \t\r\n")) {
        if (n == MAXV) die("too many value references");
        vr[n++] = (unsigned)strtoul(tok, NULL, 10);
    }
    return n;
}

static void read_job(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) die("cannot open the job file");
    static char line[1 << 16];
    size_t row = 0;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = 0;
        char *rest = strchr(line, ' ');
        if (!rest) continue;
        *rest++ = 0;
        if (!strcmp(line, "fmi")) fmi = atoi(rest);
        else if (!strcmp(line, "interface")) me = !strcmp(rest, "me");
        else if (!strcmp(line, "library")) snprintf(library, sizeof library, "%s", rest);
        else if (!strcmp(line, "token")) snprintf(token, sizeof token, "%s", rest);
        else if (!strcmp(line, "resources")) snprintf(resources, sizeof resources, "%s", rest);
        else if (!strcmp(line, "start")) t0 = from_bits(rest);
        else if (!strcmp(line, "step")) h = from_bits(rest);
        else if (!strcmp(line, "steps")) nsteps = atoi(rest);
        else if (!strcmp(line, "states")) nx = atoi(rest);
        else if (!strcmp(line, "indicators")) nz = atoi(rest);
        else if (!strcmp(line, "outputs")) n_out = read_list(rest, out_vr);
        else if (!strcmp(line, "outvalues")) out_values = (size_t)atol(rest);
        else if (!strcmp(line, "inputs")) n_in = read_list(rest, in_vr);
        else if (!strcmp(line, "invalues")) {
            in_values = (size_t)atol(rest);
            if (nsteps <= 0) die("'steps' must come before 'invalues'");
            inputs = calloc((size_t)nsteps * (in_values ? in_values : 1), sizeof *inputs);
        } else if (!strcmp(line, "in")) {
            if (!inputs || row >= (size_t)nsteps) die("unexpected 'in' line");
            size_t k = 0;
            for (char *tok = strtok(rest, " "); tok && k < in_values; tok = strtok(NULL, " "))
                inputs[row * in_values + k++] = from_bits(tok);
            if (k != in_values) die("an 'in' line has too few values");
            row++;
        } else {
            fprintf(stderr, "fmi_master: unknown job key %s\n", line);
            exit(1);
        }
    }
    fclose(f);
    if (fmi != 2 && fmi != 3) die("fmi must be 2 or 3");
    if (nsteps <= 0 || h <= 0) die("steps and step must be positive");
    if (n_in && row != (size_t)nsteps) die("need one 'in' line per step");
    if (out_values == 0) out_values = n_out;
    if (in_values == 0) in_values = n_in;
    if (out_values > MAXV || nx > MAXV || nz > MAXV) die("too many values");
}

static FILE *out;
static double values[MAXV];
static void write_row(double t) {
    uint64_t u;
    memcpy(&u, &t, sizeof u);
    fprintf(out, "%016" PRIx64, u);
    for (size_t i = 0; i < out_values; i++) {
        memcpy(&u, &values[i], sizeof u);
        fprintf(out, " %016" PRIx64, u);
    }
    fputc('\n', out);
}
static double time_at(int i) { return t0 + i * h; }
static const double *inputs_at(int i) { return inputs ? inputs + (size_t)i * in_values : NULL; }

/* ---- FMI 2.0 ---- */
/* FMI 2.0: the message is a printf format with its arguments. */
static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...) {
    (void)env;
    if (status < fmi2Warning) return;
    fprintf(stderr, "[%s %s %d] ", name, category ? category : "", (int)status);
    va_list args;
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}
static void *alloc2(size_t n, size_t size) { return calloc(n, size); }

static void run_fmi2(void) {
    LOAD(fmi2Instantiate);
    LOAD(fmi2SetupExperiment);
    LOAD(fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationMode);
    LOAD(fmi2SetReal);
    LOAD(fmi2GetReal);
    LOAD(fmi2Terminate);
    LOAD(fmi2FreeInstance);
    fmi2CallbackFunctions cb = {logger2, alloc2, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("master", me ? fmi2ModelExchange : fmi2CoSimulation, token,
                                      resources, &cb, fmi2False, fmi2False);
    if (!c) die("fmi2Instantiate returned NULL");
    double stop = time_at(nsteps);
    OK2(fmi2SetupExperiment(c, fmi2False, 0.0, t0, fmi2True, stop));
    OK2(fmi2EnterInitializationMode(c));
    if (n_in) OK2(fmi2SetReal(c, in_vr, n_in, inputs_at(0)));
    OK2(fmi2ExitInitializationMode(c));
    OK2(fmi2GetReal(c, out_vr, n_out, values));
    write_row(t0);
    if (!me) {
        LOAD(fmi2DoStep);
        for (int i = 0; i < nsteps; i++) {
            if (n_in) OK2(fmi2SetReal(c, in_vr, n_in, inputs_at(i)));
            OK2(fmi2DoStep(c, time_at(i), h, fmi2True));
            OK2(fmi2GetReal(c, out_vr, n_out, values));
            write_row(time_at(i + 1));
        }
    } else {
        LOAD(fmi2NewDiscreteStates);
        LOAD(fmi2EnterEventMode);
        LOAD(fmi2EnterContinuousTimeMode);
        LOAD(fmi2CompletedIntegratorStep);
        LOAD(fmi2SetTime);
        LOAD(fmi2SetContinuousStates);
        LOAD(fmi2GetContinuousStates);
        LOAD(fmi2GetDerivatives);
        static double x[MAXV], xs[MAXV], k[4][MAXV];
        fmi2EventInfo ev;
        int in_event = 1; /* after initialization the FMU is in Event Mode */
        for (int i = 0; i <= nsteps; i++) {
            double t = time_at(i);
            if (i > 0 && ev.nextEventTimeDefined && t >= ev.nextEventTime) {
                OK2(fmi2EnterEventMode(c));
                in_event = 1;
            }
            if (in_event) {
                do {
                    OK2(fmi2NewDiscreteStates(c, &ev));
                    if (ev.terminateSimulation) die("the FMU terminated the simulation");
                } while (ev.newDiscreteStatesNeeded);
                OK2(fmi2EnterContinuousTimeMode(c));
                in_event = 0;
            }
            if (i > 0) {
                OK2(fmi2GetReal(c, out_vr, n_out, values));
                write_row(t);
            }
            if (i == nsteps) break;
            if (n_in) OK2(fmi2SetReal(c, in_vr, n_in, inputs_at(i)));
            OK2(fmi2GetContinuousStates(c, x, (size_t)nx));
            static const double a[4] = {0.0, 0.5, 0.5, 1.0};
            for (int s = 0; s < 4; s++) {
                for (int j = 0; j < nx; j++) xs[j] = s ? x[j] + a[s] * h * k[s - 1][j] : x[j];
                OK2(fmi2SetTime(c, t + a[s] * h));
                OK2(fmi2SetContinuousStates(c, xs, (size_t)nx));
                OK2(fmi2GetDerivatives(c, k[s], (size_t)nx));
            }
            for (int j = 0; j < nx; j++)
                x[j] += h / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
            OK2(fmi2SetTime(c, time_at(i + 1)));
            OK2(fmi2SetContinuousStates(c, x, (size_t)nx));
            fmi2Boolean enter = fmi2False, term = fmi2False;
            OK2(fmi2CompletedIntegratorStep(c, fmi2True, &enter, &term));
            if (term) die("the FMU terminated the simulation");
            if (enter) {
                OK2(fmi2EnterEventMode(c));
                in_event = 1;
            }
        }
    }
    OK2(fmi2Terminate(c));
    fmi2FreeInstance(c);
}

/* ---- FMI 3.0 ---- */
static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message) {
    (void)env;
    if (status >= fmi3Warning)
        fprintf(stderr, "[%s %d] %s\n", category ? category : "", (int)status, message);
}

static void run_fmi3(void) {
    LOAD(fmi3EnterInitializationMode);
    LOAD(fmi3ExitInitializationMode);
    LOAD(fmi3SetFloat64);
    LOAD(fmi3GetFloat64);
    LOAD(fmi3Terminate);
    LOAD(fmi3FreeInstance);
    fmi3Instance c;
    if (me) {
        LOAD(fmi3InstantiateModelExchange);
        c = fmi3InstantiateModelExchange("master", token, resources, fmi3False, fmi3False, NULL,
                                         logger3);
    } else {
        LOAD(fmi3InstantiateCoSimulation);
        c = fmi3InstantiateCoSimulation("master", token, resources, fmi3False, fmi3False,
                                        fmi3False, fmi3False, NULL, 0, NULL, logger3, NULL);
    }
    if (!c) die("fmi3Instantiate* returned NULL");
    double stop = time_at(nsteps);
    OK3(fmi3EnterInitializationMode(c, fmi3False, 0.0, t0, fmi3True, stop));
    if (n_in) OK3(fmi3SetFloat64(c, in_vr, n_in, inputs_at(0), in_values));
    OK3(fmi3ExitInitializationMode(c));
    OK3(fmi3GetFloat64(c, out_vr, n_out, values, out_values));
    write_row(t0);
    if (!me) {
        LOAD(fmi3DoStep);
        for (int i = 0; i < nsteps; i++) {
            fmi3Boolean event = fmi3False, term = fmi3False, early = fmi3False;
            double last = 0.0;
            if (n_in) OK3(fmi3SetFloat64(c, in_vr, n_in, inputs_at(i), in_values));
            OK3(fmi3DoStep(c, time_at(i), h, fmi3True, &event, &term, &early, &last));
            if (term) die("the FMU terminated the simulation");
            OK3(fmi3GetFloat64(c, out_vr, n_out, values, out_values));
            write_row(time_at(i + 1));
        }
    } else {
        LOAD(fmi3GetNumberOfContinuousStates);
        LOAD(fmi3UpdateDiscreteStates);
        LOAD(fmi3EnterEventMode);
        LOAD(fmi3EnterContinuousTimeMode);
        LOAD(fmi3CompletedIntegratorStep);
        LOAD(fmi3SetTime);
        LOAD(fmi3SetContinuousStates);
        LOAD(fmi3GetContinuousStates);
        LOAD(fmi3GetContinuousStateDerivatives);
        size_t n = 0;
        OK3(fmi3GetNumberOfContinuousStates(c, &n));
        if (n > MAXV) die("too many states");
        static double x[MAXV], xs[MAXV], k[4][MAXV];
        fmi3Boolean update, term, nominals, vals, next_defined = fmi3False;
        double next = 0.0;
        int in_event = 1; /* after initialization the FMU is in Event Mode */
        for (int i = 0; i <= nsteps; i++) {
            double t = time_at(i);
            if (i > 0 && next_defined && t >= next) {
                OK3(fmi3EnterEventMode(c));
                in_event = 1;
            }
            if (in_event) {
                do {
                    OK3(fmi3UpdateDiscreteStates(c, &update, &term, &nominals, &vals,
                                                 &next_defined, &next));
                    if (term) die("the FMU terminated the simulation");
                } while (update);
                OK3(fmi3EnterContinuousTimeMode(c));
                in_event = 0;
            }
            if (i > 0) {
                OK3(fmi3GetFloat64(c, out_vr, n_out, values, out_values));
                write_row(t);
            }
            if (i == nsteps) break;
            if (n_in) OK3(fmi3SetFloat64(c, in_vr, n_in, inputs_at(i), in_values));
            OK3(fmi3GetContinuousStates(c, x, n));
            static const double a[4] = {0.0, 0.5, 0.5, 1.0};
            for (int s = 0; s < 4; s++) {
                for (size_t j = 0; j < n; j++) xs[j] = s ? x[j] + a[s] * h * k[s - 1][j] : x[j];
                OK3(fmi3SetTime(c, t + a[s] * h));
                OK3(fmi3SetContinuousStates(c, xs, n));
                OK3(fmi3GetContinuousStateDerivatives(c, k[s], n));
            }
            for (size_t j = 0; j < n; j++)
                x[j] += h / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
            OK3(fmi3SetTime(c, time_at(i + 1)));
            OK3(fmi3SetContinuousStates(c, x, n));
            fmi3Boolean enter = fmi3False;
            term = fmi3False;
            OK3(fmi3CompletedIntegratorStep(c, fmi3True, &enter, &term));
            if (term) die("the FMU terminated the simulation");
            if (enter) {
                OK3(fmi3EnterEventMode(c));
                in_event = 1;
            }
        }
    }
    OK3(fmi3Terminate(c));
    fmi3FreeInstance(c);
}

int main(int argc, char **argv) {
    if (argc != 3) die("usage: fmi_master JOB OUT");
    read_job(argv[1]);
    lib = open_library(library);
    if (!lib) {
        fprintf(stderr, "fmi_master: cannot load %s\n", library);
        return 1;
    }
    out = fopen(argv[2], "w");
    if (!out) die("cannot write the output file");
    if (fmi == 2) run_fmi2();
    else run_fmi3();
    if (fclose(out)) die("cannot write the output file");
    return 0;
}
