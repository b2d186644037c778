#include "body.hpp"

#include <cmath>
#include <vector>

namespace cppn {

namespace {

inline uint8_t material_code(double o0, double o1, double presence, double material) {
    if (std::fabs(o0) < presence) return 0;
    return std::fabs(o1) < material ? 1 : 3;
}

}  // namespace

void decode_morphology(const Program& p, bool recurrent, int nx, int ny, int nz, bool shell,
                       double presence, double material, uint8_t* body) {
    const size_t total = static_cast<size_t>(nx) * ny * nz;
    for (size_t i = 0; i < total; ++i) body[i] = 1;
    const int lo = shell ? 1 : 0;
    const int gx = nx - 2 * lo, gy = ny - 2 * lo, gz = nz - 2 * lo;
    if (gx <= 0 || gy <= 0 || gz <= 0) return;
    const size_t g = static_cast<size_t>(gx) * gy * gz;
    std::vector<double> outs(2 * g), rows, xs, ys, zs;
    if (recurrent) {
        rows.resize(3 * g);
        size_t t = 0;
        for (int z = 0; z < gz; ++z)
            for (int y = 0; y < gy; ++y)
                for (int x = 0; x < gx; ++x, ++t) {
                    rows[3 * t] = x + lo;
                    rows[3 * t + 1] = y + lo;
                    rows[3 * t + 2] = z + lo;
                }
        recurrent_rows(p, rows.data(), g, outs.data());  // (g, 2)
    } else {
        xs.resize(gx);
        ys.resize(gy);
        zs.resize(gz);
        for (int i = 0; i < gx; ++i) xs[i] = i + lo;
        for (int i = 0; i < gy; ++i) ys[i] = i + lo;
        for (int i = 0; i < gz; ++i) zs[i] = i + lo;
        feedforward_grid(p, xs.data(), gx, ys.data(), gy, zs.data(), gz, nullptr, outs.data());  // (2, g)
    }
    const double* o = outs.data();
    const size_t step = recurrent ? 2 : 1, second = recurrent ? 1 : g;  // (g, 2) or (2, g)
    size_t t = 0;
    for (int z = 0; z < gz; ++z)
        for (int y = 0; y < gy; ++y) {
            uint8_t* line = body + (static_cast<size_t>(lo) * ny + (y + lo)) * nz + (z + lo);
            for (int x = 0; x < gx; ++x, ++t)
                line[static_cast<size_t>(x) * ny * nz] =
                    material_code(o[step * t], o[step * t + second], presence, material);
        }
}

template <class M>
void decode_controller(const Program& p, bool recurrent, int nx, int ny, int nz, const M* materials,
                       double clamp, double* offsets) {
    const size_t total = static_cast<size_t>(nx) * ny * nz;
    if (total == 0) return;
    std::vector<double> outs(total), rows, xs, ys, zs, mats;
    auto site = [&](int x, int y, int z) { return (static_cast<size_t>(x) * ny + y) * nz + z; };
    if (recurrent) {
        rows.resize(4 * total);
        size_t t = 0;
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < ny; ++y)
                for (int x = 0; x < nx; ++x, ++t) {
                    rows[4 * t] = x;
                    rows[4 * t + 1] = y;
                    rows[4 * t + 2] = z;
                    rows[4 * t + 3] = static_cast<double>(materials[site(x, y, z)]);
                }
        recurrent_rows(p, rows.data(), total, outs.data());
    } else {
        xs.resize(nx);
        ys.resize(ny);
        zs.resize(nz);
        mats.resize(total);
        for (int i = 0; i < nx; ++i) xs[i] = i;
        for (int i = 0; i < ny; ++i) ys[i] = i;
        for (int i = 0; i < nz; ++i) zs[i] = i;
        size_t t = 0;
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < ny; ++y)
                for (int x = 0; x < nx; ++x, ++t) mats[t] = static_cast<double>(materials[site(x, y, z)]);
        feedforward_grid(p, xs.data(), nx, ys.data(), ny, zs.data(), nz, mats.data(), outs.data());
    }
    const double* o = outs.data();
    size_t t = 0;
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x, ++t) offsets[site(x, y, z)] = clamp_offset(o[t], clamp);
}

template void decode_controller<uint8_t>(const Program&, bool, int, int, int, const uint8_t*, double, double*);
template void decode_controller<double>(const Program&, bool, int, int, int, const double*, double, double*);

}  // namespace cppn
