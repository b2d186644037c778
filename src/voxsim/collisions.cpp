// Self-collision: candidate list selection (MODEL.md 8.2); contact forces are in engine.cpp.
#include <algorithm>

#include "model.hpp"

namespace voxsim {
namespace detail {

// The first build (step 1) sees every voxel at its nominal centre with scale L. The candidate
// test then only passes for lattice offsets o with |o| L < min(1.5 H, H) L (up to rounding), so the
// pairs are found by visiting those offsets around each surface voxel instead of searching space.
// The exact test of MODEL.md 8.2 is still applied to the real coordinates, in the same pair order.
// Returns false (nothing built) when the state is not nominal.
bool Simulation::build_collision_list_nominal() {
    for (int i = 0; i < n_; ++i)
        if (scale_[i] != L_ || pos_[i].x != p0_[i].x || pos_[i].y != p0_[i].y || pos_[i].z != p0_[i].z) return false;
    pairs_.clear();
    const double H = p_->collision_horizon;
    const double cut = (H * 1.5) * L_;
    const double cut2 = cut * cut;
    const double Ls = (L_ + L_) * 0.5;
    const double reach = std::fmin(1.5 * H, H) * (1.0 + 1e-6) + 1e-6;  // in lattice units, with margin
    if (!(H > 0.0)) return false;
    const int R = int(std::floor(reach));
    if (R > 8) return false;
    const int nx = body_->nx, ny = body_->ny, nz = body_->nz;
    // offsets towards later sites in flat order (j > i), within the reach
    std::vector<int>& offs = offsets_;  // (dx, dy, dz) triples
    offs.clear();
    for (int dz = 0; dz <= R; ++dz)
        for (int dy = (dz == 0 ? 0 : -R); dy <= R; ++dy)
            for (int dx = (dz == 0 && dy == 0 ? 1 : -R); dx <= R; ++dx)
                if (double(dx * dx + dy * dy + dz * dz) <= reach * reach) {
                    offs.push_back(dx);
                    offs.push_back(dy);
                    offs.push_back(dz);
                }
    const int n_offs = int(offs.size() / 3);
    std::vector<int>& found = found_;
    for (int i : surface_) {
        const int* ci = &coord_[size_t(i) * 3];
        const Vec3 pi = pos_[i];
        const double r = (H * (scale_[i] + scale_[i])) * 0.5;
        const double r2 = r * r;
        found.clear();
        for (int o = 0; o < n_offs; ++o) {
            const int x = ci[0] + offs[size_t(3 * o)], y = ci[1] + offs[size_t(3 * o + 1)], z = ci[2] + offs[size_t(3 * o + 2)];
            if (x < 0 || x >= nx || y < 0 || y >= ny || z >= nz) continue;
            const int j = vox_of_site_[size_t(x + nx * (y + ny * z))];
            if (j < 0 || !is_surface_[size_t(j)]) continue;
            const double d2 = length2(pi - pos_[j]);
            if (d2 < cut2 && d2 < r2 && !nearby(i, j)) found.push_back(j);
        }
        if (found.size() > 1) std::sort(found.begin(), found.end());
        for (int j : found) {
            const double Eb = ((E_[i] * E_[j]) / (E_[i] + E_[j])) * 2.0;
            pairs_.push_back({i, j, (Eb * (Ls * Ls)) / Ls});
        }
    }
    return true;
}

// General candidate search (MODEL.md 8.2) for any state of the body.
void Simulation::search_collision_pairs() {
    pairs_.clear();
    const double H = p_->collision_horizon;
    const double cut = (H * 1.5) * L_;
    const double cut2 = cut * cut;
    const double Ls = (L_ + L_) * 0.5;
    const int ns = int(surface_.size());
    auto add_pair = [&](int i, int j) {
        const double Eb = ((E_[i] * E_[j]) / (E_[i] + E_[j])) * 2.0;
        pairs_.push_back({i, j, (Eb * (Ls * Ls)) / Ls});
    };
    // The selection test (MODEL.md 8.2) is d2 < cut^2, not nearby, d2 < r_i^2 with r_i = H*s_i. A
    // pair can pass only if |d| < c = min(cut, max r_i), so a uniform grid of cell size c (slightly
    // enlarged against rounding) finds every candidate in the 27 cells around voxel i; candidates
    // are then tested with the exact expressions and kept in surface-list order.
    double rmax = 0.0;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    bool finite = true;
    for (int a = 0; a < ns; ++a) {
        const int i = surface_[a];
        const double r = (H * (scale_[i] + scale_[i])) * 0.5;
        // |r|: the test is d2 < r*r, so a negative scale (min_temp_fact <= 0) still reaches |r|
        const double ra = std::fabs(r);
        if (ra > rmax) rmax = ra;
        const double c[3] = {pos_[i].x, pos_[i].y, pos_[i].z};
        for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(c[k])) finite = false;
            if (c[k] < lo[k]) lo[k] = c[k];
            if (c[k] > hi[k]) hi[k] = c[k];
        }
    }
    const double cell = std::fmin(cut, rmax) * (1.0 + 1e-9) + 1e-300;
    int64_t dims[3] = {1, 1, 1};
    int64_t ncells = 1;
    if (finite && rmax > 0.0 && ns > 0) {
        for (int k = 0; k < 3; ++k) {
            const double span = (hi[k] - lo[k]) / cell;
            dims[k] = span < 1e6 ? int64_t(span) + 1 : int64_t(1) << 40;
            ncells = ncells > (int64_t(1) << 40) / dims[k] ? (int64_t(1) << 40) : ncells * dims[k];
        }
    }
    if (!finite || ns == 0 || !(rmax > 0.0) || ncells > 8 * int64_t(ns) + 64) {
        // degenerate spread, non-finite positions or no positive reach: the plain all-pairs loop
        for (int a = 0; a < ns; ++a) {
            const int i = surface_[a];
            const double r = (H * (scale_[i] + scale_[i])) * 0.5;
            for (int b = a + 1; b < ns; ++b) {
                const int j = surface_[b];
                const double d2 = length2(pos_[i] - pos_[j]);
                if (d2 < cut2 && d2 < r * r && !nearby(i, j)) add_pair(i, j);
            }
        }
    } else {
        cell_of_.resize(size_t(ns));
        cell_start_.assign(size_t(ncells) + 1, 0);
        for (int a = 0; a < ns; ++a) {
            const Vec3& p = pos_[surface_[a]];
            int64_t cx = int64_t((p.x - lo[0]) / cell), cy = int64_t((p.y - lo[1]) / cell), cz = int64_t((p.z - lo[2]) / cell);
            if (cx >= dims[0]) cx = dims[0] - 1;
            if (cy >= dims[1]) cy = dims[1] - 1;
            if (cz >= dims[2]) cz = dims[2] - 1;
            cell_of_[size_t(a)] = int(cx + dims[0] * (cy + dims[1] * cz));
            ++cell_start_[size_t(cell_of_[size_t(a)]) + 1];
        }
        for (int64_t c = 0; c < ncells; ++c) cell_start_[size_t(c) + 1] += cell_start_[size_t(c)];
        cell_items_.resize(size_t(ns));
        {
            std::vector<int>& fill = cell_fill_;
            fill.assign(cell_start_.begin(), cell_start_.end() - 1);
            for (int a = 0; a < ns; ++a) cell_items_[size_t(fill[size_t(cell_of_[size_t(a)])]++)] = a;
            cell_pos_.resize(size_t(ns));
            for (int k = 0; k < ns; ++k) cell_pos_[size_t(k)] = pos_[surface_[cell_items_[size_t(k)]]];
        }
        std::vector<int>& found = found_;
        for (int a = 0; a < ns; ++a) {
            const int i = surface_[a];
            const Vec3 pi = pos_[i];
            const double r = (H * (scale_[i] + scale_[i])) * 0.5;
            const double r2 = r * r;
            const int c = cell_of_[size_t(a)];
            const int64_t cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
            found.clear();
            for (int64_t z = cz - 1; z <= cz + 1; ++z) {
                if (z < 0 || z >= dims[2]) continue;
                for (int64_t y = cy - 1; y <= cy + 1; ++y) {
                    if (y < 0 || y >= dims[1]) continue;
                    for (int64_t x = cx - 1; x <= cx + 1; ++x) {
                        if (x < 0 || x >= dims[0]) continue;
                        const int64_t cc = x + dims[0] * (y + dims[1] * z);
                        // items of a cell are in increasing surface order: walk down to a
                        for (int k = cell_start_[size_t(cc) + 1] - 1; k >= cell_start_[size_t(cc)]; --k) {
                            const int b = cell_items_[size_t(k)];
                            if (b <= a) break;
                            const Vec3& pj = cell_pos_[size_t(k)];
                            const double d2 = length2(pi - pj);
                            if (!(d2 < cut2 && d2 < r2)) continue;
                            if (!nearby(i, surface_[b])) found.push_back(b);
                        }
                    }
                }
            }
            if (found.size() > 1) std::sort(found.begin(), found.end());
            for (int b : found) add_pair(i, surface_[b]);
        }
    }
}

void Simulation::build_collision_list() {
    if (!build_collision_list_nominal()) search_collision_pairs();
    // per-voxel contact lists in candidate-list order
    contact_start_.assign(size_t(n_) + 1, 0);
    for (const Pair& pr : pairs_) {
        ++contact_start_[size_t(pr.i) + 1];
        ++contact_start_[size_t(pr.j) + 1];
    }
    for (int i = 0; i < n_; ++i) contact_start_[size_t(i) + 1] += contact_start_[size_t(i)];
    contact_list_.resize(pairs_.size() * 2);
    std::vector<int> fill(contact_start_.begin(), contact_start_.end() - 1);
    for (size_t k = 0; k < pairs_.size(); ++k) {
        contact_list_[size_t(fill[size_t(pairs_[k].i)]++)] = int(2 * k);
        contact_list_[size_t(fill[size_t(pairs_[k].j)]++)] = int(2 * k + 1);
    }
    pair_f2_.assign(pairs_.size(), Vec3{});
}

}  // namespace detail
}  // namespace voxsim
