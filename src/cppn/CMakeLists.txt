# softcoevo._cppn: exact native evaluation of compiled CPPN programs.
# Exactness against neat-python's Python arithmetic needs IEEE semantics (-fno-fast-math), no fused
# multiply-add (-ffp-contract=off) and real glibc calls for exp/sin/tanh/log/pow (-fno-builtin:
# no constant folding with another rounding, no pow(z, 2.0) -> z * z rewrite).
nanobind_add_module(_cppn NB_STATIC bindings.cpp program.cpp body.cpp)
target_compile_options(_cppn PRIVATE -O2 -ffp-contract=off -fno-fast-math -fno-builtin)
install(TARGETS _cppn LIBRARY DESTINATION softcoevo)
