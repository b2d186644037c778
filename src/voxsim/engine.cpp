#include "engine.hpp"
namespace voxsim { const char* version() { return "0.1.0"; } }
