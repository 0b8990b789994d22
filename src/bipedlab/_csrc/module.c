/* The extension's Python face: an empty module, so that setuptools builds, names and installs
 * the shared library as any extension (bipedlab/_ccore_lib.<abi>.so). bipedlab._ccore loads
 * the same file with ctypes and calls the bl_* functions (core.h, kernels.h, laws.h...). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

static struct PyModuleDef bl_module = {PyModuleDef_HEAD_INIT, "_ccore_lib",
                                       "bipedlab's compiled core (loaded with ctypes by bipedlab._ccore).", -1,
                                       NULL};

PyMODINIT_FUNC PyInit__ccore_lib(void) { return PyModule_Create(&bl_module); }
