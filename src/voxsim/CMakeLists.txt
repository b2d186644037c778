# The engine is a plain C++17 library (voxsim_core) plus a thin nanobind module (softcoevo._voxsim).
# -ffp-contract=off: the reference traces are reproduced bit for bit only without fused multiply-add;
# -fno-fast-math keeps IEEE semantics (the model's evaluation order is part of its definition).
find_package(Threads REQUIRED)
add_library(voxsim_core STATIC engine.cpp setup.cpp collisions.cpp bonds.cpp bonds_simd.cpp)
target_include_directories(voxsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxsim_core PUBLIC Threads::Threads)
set_target_properties(voxsim_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(voxsim_core PUBLIC -O3 -ffp-contract=off -fno-fast-math)

nanobind_add_module(_voxsim NB_STATIC bindings.cpp)
target_link_libraries(_voxsim PRIVATE voxsim_core)
install(TARGETS _voxsim LIBRARY DESTINATION softcoevo)
