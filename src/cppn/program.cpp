#include "program.hpp"

#include <algorithm>
#include <array>
#include <string>
#include <utility>

#include "activations.hpp"

namespace cppn {

void Program::validate(bool feed_forward) const {
    const size_t n = act.size();
    auto fail = [](const std::string& what) { throw std::invalid_argument("program: " + what); };
    if (num_inputs < 0) fail("num_inputs is negative");
    if (bias.size() != n || response.size() != n) fail("bias/response lengths differ from act");
    if (start.size() != n + 1 || start[0] != 0) fail("start must have len(act) + 1 entries from 0");
    if (src.size() != weight.size()) fail("src and weight lengths differ");
    if (static_cast<size_t>(start[n]) != src.size()) fail("start[-1] must equal the link count");
    const int64_t slots = static_cast<int64_t>(num_slots());
    for (size_t j = 0; j < n; ++j) {
        if (act[j] != kZero && (act[j] < 0 || act[j] >= kNumActivations))
            fail("unknown activation id " + std::to_string(act[j]));
        if (start[j + 1] < start[j]) fail("start must be non-decreasing");
        const int64_t self = num_inputs + static_cast<int64_t>(j);
        for (int32_t l = start[j]; l < start[j + 1]; ++l) {
            if (src[l] < 0 || src[l] >= slots) fail("link source slot out of range");
            if (feed_forward && src[l] >= self) fail("feed-forward link reads a later node");
        }
    }
    for (int32_t o : out)
        if (o < 0 || o >= slots) fail("output slot out of range");
}

namespace {

constexpr int kAxisX = 1, kAxisY = 2, kAxisZ = 4;

// One slot's values over the axes it depends on, laid out [z][y][x] (unused axes extent 1).
struct Field {
    int mask = 0;
    std::vector<double> v;
};

inline size_t extent(int mask, int nx, int ny, int nz) {
    return static_cast<size_t>((mask & kAxisX) ? nx : 1) * static_cast<size_t>((mask & kAxisY) ? ny : 1) *
           static_cast<size_t>((mask & kAxisZ) ? nz : 1);
}

// a[i] = act(bias + response * a[i]), with the activation fixed at compile time (one loop each)
template <int32_t A>
void apply_fixed(double* a, size_t n, double bias, double response) {
    for (size_t i = 0; i < n; ++i) a[i] = activate(A, bias + response * a[i]);
}

using Apply = void (*)(double*, size_t, double, double);

template <int32_t... A>
constexpr std::array<Apply, sizeof...(A)> apply_table(std::integer_sequence<int32_t, A...>) {
    return {&apply_fixed<A>...};
}

constexpr auto kApply = apply_table(std::make_integer_sequence<int32_t, kNumActivations>{});

// acc[point] += src[point] * w over the node's grid (mask) with src broadcast (src mask within mask)
void accumulate(double* acc, int mask, const Field& s, double w, int nx, int ny, int nz) {
    const double* v = s.v.data();
    if (s.mask == mask) {
        const size_t n = s.v.size();
        for (size_t i = 0; i < n; ++i) acc[i] += v[i] * w;
        return;
    }
    const int ex = (mask & kAxisX) ? nx : 1, ey = (mask & kAxisY) ? ny : 1, ez = (mask & kAxisZ) ? nz : 1;
    const int sx = (s.mask & kAxisX) ? nx : 1, sy = (s.mask & kAxisY) ? ny : 1;
    const size_t stx = (s.mask & kAxisX) ? 1 : 0;
    const size_t sty = (s.mask & kAxisY) ? static_cast<size_t>(sx) : 0;
    const size_t stz = (s.mask & kAxisZ) ? static_cast<size_t>(sx) * sy : 0;
    size_t i = 0;
    for (int k = 0; k < ez; ++k)
        for (int j = 0; j < ey; ++j) {
            const double* row = v + k * stz + j * sty;
            for (int x = 0; x < ex; ++x, ++i) acc[i] += row[x * stx] * w;
        }
}

}  // namespace

void feedforward_grid(const Program& p, const double* xs, int nx, const double* ys, int ny,
                      const double* zs, int nz, const double* extra, double* out) {
    std::vector<Field> fields;
    const size_t nin = static_cast<size_t>(p.num_inputs);
    fields.resize(p.num_slots());
    const double* axes[3] = {xs, ys, zs};
    const int masks[4] = {kAxisX, kAxisY, kAxisZ, kAxisX | kAxisY | kAxisZ};
    const int lens[3] = {nx, ny, nz};
    for (size_t i = 0; i < nin; ++i) {
        Field& f = fields[i];
        f.mask = masks[i];
        if (i < 3) f.v.assign(axes[i], axes[i] + lens[i]);
        else f.v.assign(extra, extra + static_cast<size_t>(nx) * ny * nz);
    }
    for (size_t j = 0; j < p.num_nodes(); ++j) {
        Field& f = fields[nin + j];
        if (p.act[j] == kZero) {  // never evaluated: 0.0 everywhere
            f.mask = 0;
            f.v.assign(1, 0.0);
            continue;
        }
        int mask = 0;
        for (int32_t l = p.start[j]; l < p.start[j + 1]; ++l) mask |= fields[p.src[l]].mask;
        f.mask = mask;
        f.v.assign(extent(mask, nx, ny, nz), 0.0);  // Python's sum starts from 0
        double* acc = f.v.data();
        for (int32_t l = p.start[j]; l < p.start[j + 1]; ++l)
            accumulate(acc, mask, fields[p.src[l]], p.weight[l], nx, ny, nz);
        kApply[p.act[j]](acc, f.v.size(), p.bias[j], p.response[j]);
    }
    const size_t total = static_cast<size_t>(nx) * ny * nz;
    for (size_t o = 0; o < p.out.size(); ++o) {
        double* dst = out + o * total;  // broadcast onto the grid
        const Field& s = fields[p.out[o]];
        const double* v = s.v.data();
        const int sx = (s.mask & kAxisX) ? nx : 1, sy = (s.mask & kAxisY) ? ny : 1;
        const size_t stx = (s.mask & kAxisX) ? 1 : 0;
        const size_t sty = (s.mask & kAxisY) ? static_cast<size_t>(sx) : 0;
        const size_t stz = (s.mask & kAxisZ) ? static_cast<size_t>(sx) * sy : 0;
        size_t i = 0;
        for (int k = 0; k < nz; ++k)
            for (int jj = 0; jj < ny; ++jj)
                {
                const double* row = v + k * stz + jj * sty;
                for (int x = 0; x < nx; ++x, ++i) dst[i] = row[x * stx];
            }
    }
}

void feedforward_points(const Program& p, const double* inputs, size_t n, double* out) {
    const size_t nin = static_cast<size_t>(p.num_inputs);
    std::vector<double> v(p.num_slots() * n, 0.0);  // slot s at v[s * n]; unevaluated nodes stay 0.0
    std::copy(inputs, inputs + nin * n, v.begin());
    for (size_t j = 0; j < p.num_nodes(); ++j) {
        if (p.act[j] == kZero) continue;
        double* acc = v.data() + (nin + j) * n;  // Python's sum starts from 0
        for (int32_t l = p.start[j]; l < p.start[j + 1]; ++l) {
            const double* s = v.data() + static_cast<size_t>(p.src[l]) * n;
            const double w = p.weight[l];
            for (size_t t = 0; t < n; ++t) acc[t] += s[t] * w;
        }
        kApply[p.act[j]](acc, n, p.bias[j], p.response[j]);
    }
    for (size_t o = 0; o < p.out.size(); ++o) {
        const double* s = v.data() + static_cast<size_t>(p.out[o]) * n;
        std::copy(s, s + n, out + o * n);
    }
}

void recurrent_rows(const Program& p, const double* inputs, size_t T, double* out) {
    const size_t nin = static_cast<size_t>(p.num_inputs), nout = p.out.size(), slots = p.num_slots();
    std::vector<int32_t> evaluated;  // nodes with an activation (kZero ones stay 0.0)
    for (size_t j = 0; j < p.num_nodes(); ++j)
        if (p.act[j] != kZero) evaluated.push_back(static_cast<int32_t>(j));
    std::vector<double> buf(2 * slots, 0.0);
    double* prev = buf.data();
    double* cur = prev + slots;
    const int32_t *src = p.src.data(), *start = p.start.data(), *act = p.act.data(), *outs = p.out.data();
    const double *w = p.weight.data(), *bias = p.bias.data(), *resp = p.response.data();
    for (size_t t = 0; t < T; ++t) {
        // inputs are current in both buffers (neat writes them to both); nodes read the
        // previous query's values
        const double* in = inputs + t * nin;
        for (size_t i = 0; i < nin; ++i) prev[i] = cur[i] = in[i];
        for (int32_t j : evaluated) {
            double s = 0.0;
            for (int32_t l = start[j]; l < start[j + 1]; ++l) s += prev[src[l]] * w[l];
            cur[nin + j] = activate(act[j], bias[j] + resp[j] * s);
        }
        for (size_t o = 0; o < nout; ++o) out[t * nout + o] = cur[outs[o]];
        std::swap(prev, cur);
    }
}

}  // namespace cppn
