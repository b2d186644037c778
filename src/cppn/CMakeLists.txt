# softcoevo._cppn: exact native evaluation of compiled CPPN programs.
# Exactness against neat-python's Python arithmetic needs IEEE semantics (-fno-fast-math), no fused
# multiply-add (-ffp-contract=off) and real glibc calls for exp/sin/tanh/log/pow (-fno-builtin-*:
# no constant folding with another rounding, no pow(z, 2.0) -> z * z rewrite; fabs and sqrt are
# exact IEEE operations and stay built-in).
nanobind_add_module(_cppn NB_STATIC bindings.cpp program.cpp body.cpp genome.cpp substrate.cpp)
target_compile_options(_cppn PRIVATE -O2 -ffp-contract=off -fno-fast-math -fno-builtin-exp -fno-builtin-sin -fno-builtin-tanh
                                     -fno-builtin-log -fno-builtin-pow)
install(TARGETS _cppn LIBRARY DESTINATION softcoevo)
