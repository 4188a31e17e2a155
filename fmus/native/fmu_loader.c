/* The FMU binary the builder puts at binaries/<platform>/<modelIdentifier>.so (fmus/native_loader.py).

pythonfmu3's own binary (shipped beside this one as <modelIdentifier>_pythonfmu3.so) does not link
libpython: in a host without Python its undefined symbols (_Py_NoneStruct...) stop dlopen. This
small library has no Python dependency. On the first fmi3Instantiate* it brings the Python runtime
into the process and then opens pythonfmu3's library; every FMI function is forwarded to it
(forwarders.h, generated from the FMI 3.0 headers at build time).

- A host that already runs an interpreter (FMPy, our master): Python's symbols are global in the
  process and Py_IsInitialized() is true; nothing is started.
- A host without Python: libpython is opened with global symbols (the extension modules numpy,
  scipy... need them) and an interpreter is started for the recorded executable, so it finds the
  build's environment (a virtual environment's pyvenv.cfg and site-packages). The interpreter is
  never finalised and libpython never unloaded: Python cannot be reliably restarted in a process
  and extension modules (numpy, numba/LLVM) keep static state until the process ends. pythonfmu3
  then sees a running interpreter and does not start or finalise one itself.
- When something is missing (libpython, the executable, the interpreter's start-up, the pythonfmu3
  library), the instantiate function logs an error through the host's logMessage naming it and
  returns NULL; every other function returns fmi3Error. Nothing exits or aborts the host.

The recorded runtime is resources/python_runtime.txt (lines key=value: libpython, executable), written
by the builder; the environment variables SQUEAL_FMU_LIBPYTHON and SQUEAL_FMU_PYTHON override it. */

#define _GNU_SOURCE
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#ifndef REAL_LIBRARY_SUFFIX
#define REAL_LIBRARY_SUFFIX "_pythonfmu3.so"
#endif

#ifndef ENV_LIBPYTHON
#define ENV_LIBPYTHON "SQUEAL_FMU_LIBPYTHON"
#endif
#ifndef ENV_PYTHON
#define ENV_PYTHON "SQUEAL_FMU_PYTHON"
#endif
#ifndef RUNTIME_FILE
#define RUNTIME_FILE "python_runtime.txt"
#endif

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static void *real_library = NULL;   /* pythonfmu3's library, once the runtime is up */
static char failure[4096] = "";     /* why the runtime could not be started (sticky: no retry) */

static void log_error(fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage, const char *msg)
{
    if (logMessage)
        logMessage(env, fmi3Error, "logStatusError", msg);
    else
        fprintf(stderr, "%s\n", msg);
}

/* value of key in resources/python_runtime.txt into out (empty if absent) */
static void read_recorded(const char *resources, const char *key, char *out, size_t n)
{
    char path[4096], line[4096];
    size_t k = strlen(key);
    out[0] = '\0';
    snprintf(path, sizeof path, "%s/" RUNTIME_FILE, resources);
    FILE *f = fopen(path, "r");
    if (!f)
        return;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        if (strncmp(line, key, k) == 0 && line[k] == '=') {
            snprintf(out, n, "%s", line + k + 1);
            break;
        }
    }
    fclose(f);
}

static void setting(const char *resources, const char *env, const char *key, char *out, size_t n)
{
    const char *v = getenv(env);
    if (v && *v)
        snprintf(out, n, "%s", v);
    else
        read_recorded(resources, key, out, n);
}

/* the folder of this library (for its sibling, pythonfmu3's library) */
static int own_folder(char *out, size_t n)
{
    Dl_info info;
    if (!dladdr((void *)&own_folder, &info) || !info.dli_fname)
        return 0;
    snprintf(out, n, "%s", info.dli_fname);
    char *slash = strrchr(out, '/');
    if (!slash)
        return 0;
    *slash = '\0';
    return 1;
}

#define PYFN(name) name##_fn = (__typeof__(&name))dlsym(py, #name)

/* Start Python if the process has none; 0 on success, else failure[] says why. */
static int start_python(const char *resources)
{
    char libpython[4096] = "the host's libpython", executable[4096];
    void *py = dlopen(NULL, RTLD_NOW);    /* the process's global symbols: a Python host has them */
    if (!dlsym(py, "Py_IsInitialized")) {
        setting(resources, ENV_LIBPYTHON, "libpython", libpython, sizeof libpython);
        if (!libpython[0]) {
            snprintf(failure, sizeof failure, "no Python runtime: %s/" RUNTIME_FILE " names no libpython "
                     "and %s is not set", resources, ENV_LIBPYTHON);
            return -1;
        }
        py = dlopen(libpython, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
        if (!py) {
            snprintf(failure, sizeof failure, "the Python runtime %s could not be loaded (%s); this FMU needs "
                     "a Python %d.%d shared library with the curve-squeal package's environment: install it, "
                     "or set %s to its libpython and %s to its python executable",
                     libpython, dlerror(), PY_MAJOR_VERSION, PY_MINOR_VERSION, ENV_LIBPYTHON, ENV_PYTHON);
            return -1;
        }
    }
    __typeof__(&Py_IsInitialized) PYFN(Py_IsInitialized);
    __typeof__(&PyConfig_InitPythonConfig) PYFN(PyConfig_InitPythonConfig);
    __typeof__(&PyConfig_SetBytesString) PYFN(PyConfig_SetBytesString);
    __typeof__(&PyConfig_Clear) PYFN(PyConfig_Clear);
    __typeof__(&Py_InitializeFromConfig) PYFN(Py_InitializeFromConfig);
    __typeof__(&PyStatus_Exception) PYFN(PyStatus_Exception);
    __typeof__(&PyEval_SaveThread) PYFN(PyEval_SaveThread);
    if (!Py_IsInitialized_fn || !PyConfig_InitPythonConfig_fn || !PyConfig_SetBytesString_fn ||
        !PyConfig_Clear_fn || !Py_InitializeFromConfig_fn || !PyStatus_Exception_fn || !PyEval_SaveThread_fn) {
        snprintf(failure, sizeof failure, "the loaded Python runtime lacks the functions of Python %d.%d's "
                 "initialisation API", PY_MAJOR_VERSION, PY_MINOR_VERSION);
        return -1;
    }
    if (Py_IsInitialized_fn())
        return 0;                          /* a host's interpreter, or ours from an earlier load (the calls made
                                              on a running interpreter are of the stable ABI) */
    /* starting one uses PyConfig, whose layout is that of the headers this loader was compiled with */
    __typeof__(&Py_GetVersion) PYFN(Py_GetVersion);
    int major = 0, minor = 0;
    if (!Py_GetVersion_fn || sscanf(Py_GetVersion_fn(), "%d.%d", &major, &minor) != 2 ||
        major != PY_MAJOR_VERSION || minor != PY_MINOR_VERSION) {
        snprintf(failure, sizeof failure, "the Python runtime %s is Python %d.%d; this FMU was built with Python "
                 "%d.%d and starts only that version (set %s and %s to a Python %d.%d with the curve-squeal "
                 "package's environment, or rebuild the FMU)", libpython, major, minor, PY_MAJOR_VERSION,
                 PY_MINOR_VERSION, ENV_LIBPYTHON, ENV_PYTHON, PY_MAJOR_VERSION, PY_MINOR_VERSION);
        return -1;
    }

    setting(resources, ENV_PYTHON, "executable", executable, sizeof executable);
    if (!executable[0]) {
        snprintf(failure, sizeof failure, "no Python executable: %s/" RUNTIME_FILE " names none and %s is "
                 "not set", resources, ENV_PYTHON);
        return -1;
    }
    PyConfig config;
    PyConfig_InitPythonConfig_fn(&config);
    config.install_signal_handlers = 0;    /* the host's signals stay the host's */
    config.parse_argv = 0;
    PyStatus status = PyConfig_SetBytesString_fn(&config, &config.executable, executable);
    if (!PyStatus_Exception_fn(status))
        status = PyConfig_SetBytesString_fn(&config, &config.program_name, executable);
    if (!PyStatus_Exception_fn(status))
        status = Py_InitializeFromConfig_fn(&config);
    PyConfig_Clear_fn(&config);
    if (PyStatus_Exception_fn(status)) {
        snprintf(failure, sizeof failure, "Python (%s, executable %s) did not start: %s%s%s", libpython, executable,
                 status.func ? status.func : "", status.func ? ": " : "", status.err_msg ? status.err_msg : "");
        return -1;
    }
    PyEval_SaveThread_fn();                /* release the GIL: pythonfmu3 takes it on every call */
    return 0;
}

#include "forwarders.h"   /* static fmi3XTYPE *real_fmi3X; resolve_real(); the forwarders */

/* pythonfmu3 0.3.x holds its interpreter guard in a namespace-scope std::shared_ptr and also resets
   it from an __attribute__((destructor)) function (finalizePythonInterpreter). At exit the C++ static
   destructor runs first (an exit handler) and frees the guard; the ELF destructor then resets the
   destroyed shared_ptr and writes into freed memory: the heap corruption that killed C hosts at exit
   ("free(): corrupted unsorted chunks"; valgrind: invalid read in finalizePythonInterpreter of a
   block freed in __run_exit_handlers). Reset it ourselves from an exit handler registered after
   pythonfmu3's library was loaded, so it runs before that library's static destructors: both later
   resets then see an empty pointer. The guard owns no interpreter here (Python was running before
   pythonfmu3's library was loaded), so resetting it early finalises nothing; an instance still alive
   keeps its own reference, and a later instantiation makes a new guard. */
static void (*real_finalize)(void);

static void release_pythonfmu3_guard(void)
{
    if (real_finalize)
        real_finalize();
}

/* the runtime and pythonfmu3's library, once per process; 0 when ready */
static int ensure_ready(const char *resources, fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage)
{
    int rc = 0;
    pthread_mutex_lock(&lock);
    if (!real_library && !failure[0]) {
        char folder[4096], path[4200];
        if (start_python(resources ? resources : ".") == 0) {
            if (!own_folder(folder, sizeof folder)) {
                snprintf(failure, sizeof failure, "cannot locate this FMU's binary folder");
            } else {
                snprintf(path, sizeof path, "%s/%s" REAL_LIBRARY_SUFFIX, folder, MODEL_IDENTIFIER);
                void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
                if (!lib)
                    snprintf(failure, sizeof failure, "pythonfmu3's library could not be loaded: %s", dlerror());
                else if (resolve_real(lib) != 0)
                    snprintf(failure, sizeof failure, "pythonfmu3's library %s lacks FMI 3.0 functions", path);
                else {
                    real_library = lib;
                    real_finalize = (void (*)(void))dlsym(lib, "finalizePythonInterpreter");
                    atexit(release_pythonfmu3_guard);   /* at exit, or when the host unloads this library */
                }
            }
        }
    }
    if (!real_library) {
        char msg[4400];
        snprintf(msg, sizeof msg, "%s: %s", MODEL_IDENTIFIER, failure);
        log_error(env, logMessage, msg);
        rc = -1;
    }
    pthread_mutex_unlock(&lock);
    return rc;
}

/* Import the FMU's Python module (resources/slavemodule.txt) before pythonfmu3 does: pythonfmu3
   0.3.x prints and clears an import error, then dereferences the missing module (a segmentation
   fault in the host when, say, numpy is not installed). 0 when it imports; else the error is logged. */
static int probe_import(const char *resources, fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage)
{
    char name[1024] = "", msg[6000];
    char path[4096];
    snprintf(path, sizeof path, "%s/slavemodule.txt", resources ? resources : ".");
    FILE *f = fopen(path, "r");
    if (f) {
        if (!fgets(name, sizeof name, f))
            name[0] = '\0';
        fclose(f);
    }
    name[strcspn(name, "\r\n")] = '\0';
    if (!name[0]) {
        snprintf(msg, sizeof msg, "%s: no Python module named in %s", MODEL_IDENTIFIER, path);
        log_error(env, logMessage, msg);
        return -1;
    }
    void *py = dlopen(NULL, RTLD_NOW);
    __typeof__(&PyGILState_Ensure) PYFN(PyGILState_Ensure);
    __typeof__(&PyGILState_Release) PYFN(PyGILState_Release);
    __typeof__(&PySys_GetObject) PYFN(PySys_GetObject);
    __typeof__(&PyList_Insert) PYFN(PyList_Insert);
    __typeof__(&PyUnicode_FromString) PYFN(PyUnicode_FromString);
    __typeof__(&PyImport_ImportModule) PYFN(PyImport_ImportModule);
    __typeof__(&PyErr_Fetch) PYFN(PyErr_Fetch);
    __typeof__(&PyObject_Str) PYFN(PyObject_Str);
    __typeof__(&PyUnicode_AsUTF8) PYFN(PyUnicode_AsUTF8);
    __typeof__(&PyErr_Clear) PYFN(PyErr_Clear);
    __typeof__(&Py_DecRef) PYFN(Py_DecRef);
    if (!PyGILState_Ensure_fn || !PyGILState_Release_fn || !PySys_GetObject_fn || !PyList_Insert_fn ||
        !PyUnicode_FromString_fn || !PyImport_ImportModule_fn || !PyErr_Fetch_fn || !PyObject_Str_fn ||
        !PyUnicode_AsUTF8_fn || !PyErr_Clear_fn || !Py_DecRef_fn)
        return 0;                          /* not a CPython we know: let pythonfmu3 try */
    int rc = 0;
    PyGILState_STATE gil = PyGILState_Ensure_fn();
    PyObject *sys_path = PySys_GetObject_fn("path");          /* borrowed */
    PyObject *folder = PyUnicode_FromString_fn(resources ? resources : ".");
    if (sys_path && folder)
        PyList_Insert_fn(sys_path, 0, folder);
    Py_DecRef_fn(folder);
    PyObject *module = PyImport_ImportModule_fn(name);
    if (module) {
        Py_DecRef_fn(module);
    } else {
        PyObject *type = NULL, *value = NULL, *tb = NULL;
        PyErr_Fetch_fn(&type, &value, &tb);
        PyObject *text = value ? PyObject_Str_fn(value) : NULL;
        const char *why = text ? PyUnicode_AsUTF8_fn(text) : NULL;
        snprintf(msg, sizeof msg, "%s: the FMU's Python module %s does not import: %s. The Python this FMU runs "
                 "needs the curve-squeal package's dependencies (numpy, scipy, numba, pyyaml: pip install the "
                 "package); set %s to the python executable of such an environment",
                 MODEL_IDENTIFIER, name, why ? why : "unknown error", ENV_PYTHON);
        PyErr_Clear_fn();
        Py_DecRef_fn(text);
        Py_DecRef_fn(type);
        Py_DecRef_fn(value);
        Py_DecRef_fn(tb);
        rc = -1;
    }
    PyGILState_Release_fn(gil);
    if (rc)
        log_error(env, logMessage, msg);
    return rc;
}

/* the importer's resourcePath, or (NULL or empty: allowed by FMI 3.0) the FMU's resources folder
   beside binaries/<platform>/ (pythonfmu3 needs one) */
static const char *resources_of(fmi3String resourcePath, char *buf, size_t n)
{
    char folder[4096];
    if (resourcePath && *resourcePath)
        return resourcePath;
    if (!own_folder(folder, sizeof folder))
        return NULL;
    snprintf(buf, n, "%s/../../resources/", folder);
    return buf;
}

/* The resource folder an instantiation passes on (resources_of), once Python is up and this package imports:
   NULL (the failure logged) when it is not. */
static const char *ready_resources(fmi3String resourcePath, char *buf, size_t n, fmi3InstanceEnvironment env,
                                   fmi3LogMessageCallback logMessage)
{
    const char *resources = resources_of(resourcePath, buf, n);
    if (ensure_ready(resources, env, logMessage) != 0 || probe_import(resources, env, logMessage) != 0)
        return NULL;
    return resources;
}

FMI3_Export const char *fmi3GetVersion(void) { return fmi3Version; }

FMI3_Export fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
    fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage)
{
    char buf[4200];
    resourcePath = ready_resources(resourcePath, buf, sizeof buf, instanceEnvironment, logMessage);
    if (resourcePath == NULL)
        return NULL;
    return real_fmi3InstantiateModelExchange(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                                             instanceEnvironment, logMessage);
}

FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
    fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    char buf[4200];
    resourcePath = ready_resources(resourcePath, buf, sizeof buf, instanceEnvironment, logMessage);
    if (resourcePath == NULL)
        return NULL;
    return real_fmi3InstantiateCoSimulation(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                                            eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables,
                                            nRequiredIntermediateVariables, instanceEnvironment, logMessage,
                                            intermediateUpdate);
}

FMI3_Export fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
    fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption,
    fmi3UnlockPreemptionCallback unlockPreemption)
{
    char buf[4200];
    resourcePath = ready_resources(resourcePath, buf, sizeof buf, instanceEnvironment, logMessage);
    if (resourcePath == NULL)
        return NULL;
    return real_fmi3InstantiateScheduledExecution(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                                                  instanceEnvironment, logMessage, clockUpdate, lockPreemption,
                                                  unlockPreemption);
}
