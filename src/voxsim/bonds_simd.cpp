// Vectorised kernels: the body in bond_kernel.inc compiled for AVX2 (4 lanes) and AVX-512 (8 lanes), and once
// more with 8 lanes for AVX2 (VOXSIM_SIMD=8e: the AVX-512 kernels' code, testable without AVX-512); chosen at
// run time by select_kernels(). Without x86 SIMD support the engine uses the scalar path only (width 1).
// -ffp-contract=off applies here too: no fused multiply-add.
#include <cstdlib>
#include <cstring>

#include "model.hpp"

#if defined(__GNUC__) && defined(__x86_64__) && !defined(VOXSIM_NO_SIMD)
#define VOXSIM_HAVE_X86_SIMD 1
#include <immintrin.h>
// -Wpsabi: the wide8 kernels pass 8-double vectors by value with the AVX2 convention, not AVX-512's; every
// function that takes or returns one is compiled for AVX2 with its callers, so the two conventions never meet
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace voxsim {
namespace detail {

#ifdef VOXSIM_HAVE_X86_SIMD

#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
typedef double VD __attribute__((vector_size(32)));
typedef long long VL __attribute__((vector_size(32)));
#define VW 4
inline VL splat_l(long long v) { return VL{v, v, v, v}; }
inline VD vsqrt(VD a) { return (VD)_mm256_sqrt_pd((__m256d)a); }
typedef __m128i VI;  // 4 x int32 lane indices
inline VI load_idx(const int* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
inline VD gather(const double* base, VI idx) {
    return (VD)_mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, idx, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}
inline int mask_bits(VL m) { return _mm256_movemask_pd(_mm256_castsi256_pd((__m256i)m)); }
// the flag bytes p[0..4), one per 64-bit lane
inline VL load_flags(const unsigned char* p) {
    int x;
    std::memcpy(&x, p, 4);
    return (VL)_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(x));
}
// true if p[l] == p[0] + l in every lane
inline bool idx_run(const int* p) {
    const __m128i e = _mm_add_epi32(_mm_set1_epi32(p[0]), _mm_setr_epi32(0, 1, 2, 3));
    return _mm_movemask_epi8(_mm_cmpeq_epi32(load_idx(p), e)) == 0xFFFF;
}
// bit l set where p[l] != q[l]
inline int idx_ne_bits(const int* p, const int* q) {
    return _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(load_idx(p), load_idx(q)))) ^ 0xF;
}
inline void store_mask(double* p, VD v, int bits) {
    const __m256i m = _mm256_set_epi64x(bits & 8 ? -1 : 0, bits & 4 ? -1 : 0, bits & 2 ? -1 : 0, bits & 1 ? -1 : 0);
    _mm256_maskstore_pd(p, m, (__m256d)v);
}
#include "bond_kernel.inc"
}  // namespace avx2
#undef VW
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx2")
namespace avx512 {
typedef double VD __attribute__((vector_size(64)));
typedef long long VL __attribute__((vector_size(64)));
#define VW 8
inline VL splat_l(long long v) { return VL{v, v, v, v, v, v, v, v}; }
inline VD vsqrt(VD a) { return (VD)_mm512_maskz_sqrt_pd(0xFF, (__m512d)a); }
typedef __m256i VI;  // 8 x int32 lane indices
inline VI load_idx(const int* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline VD gather(const double* base, VI idx) { return (VD)_mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, idx, base, 8); }
inline int mask_bits(VL m) { return int(_mm512_movepi64_mask((__m512i)m)); }
// the flag bytes p[0..8), one per 64-bit lane
inline VL load_flags(const unsigned char* p) {
    long long x;
    std::memcpy(&x, p, 8);
    return (VL)_mm512_cvtepu8_epi64(_mm_cvtsi64_si128(x));
}
// true if p[l] == p[0] + l in every lane
inline bool idx_run(const int* p) {
    const __m256i e = _mm256_add_epi32(_mm256_set1_epi32(p[0]), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    return _mm256_movemask_epi8(_mm256_cmpeq_epi32(load_idx(p), e)) == -1;
}
// bit l set where p[l] != q[l]
inline int idx_ne_bits(const int* p, const int* q) {
    return _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(load_idx(p), load_idx(q)))) ^ 0xFF;
}
inline void store_mask(double* p, VD v, int bits) { _mm512_mask_storeu_pd(p, __mmask8(bits), (__m512d)v); }
#include "bond_kernel.inc"
}  // namespace avx512
#undef VW
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2")
namespace wide8 {
// 8 lanes on AVX2: GCC splits every 8-double vector into two AVX2 halves. The helpers do lane by lane what
// the AVX-512 ones above do with single instructions, so that the rest (bond_kernel.inc at VW 8, and the
// engine's 8-lane tables) runs as it does on AVX-512.
typedef double VD __attribute__((vector_size(64)));
typedef long long VL __attribute__((vector_size(64)));
#define VW 8
inline VL splat_l(long long v) { return VL{v, v, v, v, v, v, v, v}; }
inline VD vsqrt(VD a) {  // the hardware's correctly rounded square root, half by half
    __m256d h[2];
    std::memcpy(h, &a, sizeof a);
    h[0] = _mm256_sqrt_pd(h[0]);
    h[1] = _mm256_sqrt_pd(h[1]);
    std::memcpy(&a, h, sizeof a);
    return a;
}
struct VI {
    int v[VW];
};
inline VI load_idx(const int* p) {
    VI r;
    std::memcpy(r.v, p, sizeof r.v);
    return r;
}
inline VD gather(const double* base, VI idx) {
    VD r;
    for (int l = 0; l < VW; ++l) r[l] = base[idx.v[l]];
    return r;
}
inline int mask_bits(VL m) {  // the sign bit of each lane, as _mm512_movepi64_mask
    int bits = 0;
    for (int l = 0; l < VW; ++l) bits |= int(m[l] < 0) << l;
    return bits;
}
inline VL load_flags(const unsigned char* p) {
    VL r;
    for (int l = 0; l < VW; ++l) r[l] = p[l];
    return r;
}
inline bool idx_run(const int* p) {
    for (int l = 1; l < VW; ++l)
        if (p[l] != p[0] + l) return false;
    return true;
}
inline int idx_ne_bits(const int* p, const int* q) {
    int bits = 0;
    for (int l = 0; l < VW; ++l) bits |= int(p[l] != q[l]) << l;
    return bits;
}
inline void store_mask(double* p, VD v, int bits) {
    for (int l = 0; l < VW; ++l)
        if (bits >> l & 1) p[l] = v[l];
}
#include "bond_kernel.inc"
}  // namespace wide8
#undef VW
#pragma GCC pop_options

// Entry points for the table. Each kernel keeps one direct caller: with its own address taken instead, GCC
// generated about 2 % more instructions in the bond kernel.
namespace {
int bond_avx2(const BondView& v, int axis, double dt, bool& d) { return avx2::bond_kernel(v, axis, dt, d); }
int bond_avx512(const BondView& v, int axis, double dt, bool& d) {
    return avx512::bond_kernel(v, axis, dt, d);
}
int bond_wide8(const BondView& v, int axis, double dt, bool& d) {
    return wide8::bond_kernel(v, axis, dt, d);
}
int voxel_avx2(const VoxelView& v, size_t f) { return avx2::voxel_kernel(v, f); }
int voxel_avx512(const VoxelView& v, size_t f) { return avx512::voxel_kernel(v, f); }
int voxel_wide8(const VoxelView& v, size_t f) { return wide8::voxel_kernel(v, f); }
size_t scale_avx2(const ScaleView& v, bool on, double base, double lo, double hi) {
    return avx2::scale_kernel(v, on, base, lo, hi);
}
size_t scale_avx512(const ScaleView& v, bool on, double base, double lo, double hi) {
    return avx512::scale_kernel(v, on, base, lo, hi);
}
size_t scale_wide8(const ScaleView& v, bool on, double base, double lo, double hi) {
    return wide8::scale_kernel(v, on, base, lo, hi);
}
}  // namespace

#endif

namespace {
int no_bonds(const BondView& v, int axis, double, bool&) { return v.axis_start[axis]; }
int no_voxels(const VoxelView&, size_t) { return 0; }
size_t no_scales(const ScaleView&, bool, double, double, double) { return 0; }
const Kernels kScalar{1, no_bonds, no_voxels, no_scales};
}  // namespace

#ifdef VOXSIM_HAVE_X86_SIMD

const Kernels& select_kernels() {
    static const Kernels avx2{4, bond_avx2, voxel_avx2, scale_avx2};
    static const Kernels avx512{8, bond_avx512, voxel_avx512, scale_avx512};
    static const Kernels wide8{8, bond_wide8, voxel_wide8, scale_wide8};
    __builtin_cpu_init();
    const bool has_avx2 = __builtin_cpu_supports("avx2");
    const bool has_avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
    const Kernels& best = has_avx512 ? avx512 : (has_avx2 ? avx2 : kScalar);
    const char* env = std::getenv("VOXSIM_SIMD");
    if (env == nullptr || *env == '\0') return best;
    if (std::strcmp(env, "8e") == 0) return has_avx2 ? wide8 : best;
    const int want = std::atoi(env);
    if (want <= 1) return kScalar;
    if (want == 4 && has_avx2) return avx2;
    if (want == 8 && has_avx512) return avx512;
    return best;
}

#else

const Kernels& select_kernels() { return kScalar; }

#endif

}  // namespace detail
}  // namespace voxsim
