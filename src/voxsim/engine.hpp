// Placeholder header: replaced by the engine implementation.
#pragma once
namespace voxsim { const char* version(); }
