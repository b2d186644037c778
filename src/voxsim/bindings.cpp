#include <nanobind/nanobind.h>
#include "engine.hpp"
NB_MODULE(_voxsim, m) { m.def("version", &voxsim::version); }
