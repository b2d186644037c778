// Self-collision: candidate list selection (MODEL.md 8.2, and the later engines' rule of docs/contact.md);
// contact forces are in engine.cpp.
#include <algorithm>

#include "model.hpp"

namespace voxsim {
namespace detail {

// Fills offsets_ with the lattice offsets (dx, dy, dz) towards later sites in flat order (j > i)
// whose length is within `reach` lattice units; returns their count, or -1 if the reach is too large.
int Simulation::nominal_offsets(double reach) {
    const int R = int(std::floor(reach));
    if (R > 8) return -1;
    std::vector<int>& offs = offsets_;
    offs.clear();
    for (int dz = 0; dz <= R; ++dz)
        for (int dy = (dz == 0 ? 0 : -R); dy <= R; ++dy)
            for (int dx = (dz == 0 && dy == 0 ? 1 : -R); dx <= R; ++dx)
                if (double(dx * dx + dy * dy + dz * dz) <= reach * reach) {
                    offs.push_back(dx);
                    offs.push_back(dy);
                    offs.push_back(dz);
                }
    return int(offs.size() / 3);
}

// True if every voxel is at its nominal centre with scale L (the state of the first build).
bool Simulation::nominal_state() const {
    for (int i = 0; i < n_; ++i)
        if (scale_[i] != L_ || pos_[i].x != p0_[i].x || pos_[i].y != p0_[i].y || pos_[i].z != p0_[i].z) return false;
    return true;
}

// Calls visit(j) for every surface voxel j at a nominal offset of offsets_ (n_offs of them) from voxel i.
template <class Visit>
void Simulation::visit_offset_sites(int i, int n_offs, Visit&& visit) const {
    const int nx = body_->nx, ny = body_->ny, nz = body_->nz;
    const int* ci = &coord_[size_t(i) * 3];
    const std::vector<int>& offs = offsets_;
    for (int o = 0; o < n_offs; ++o) {
        const int x = ci[0] + offs[size_t(3 * o)], y = ci[1] + offs[size_t(3 * o + 1)], z = ci[2] + offs[size_t(3 * o + 2)];
        if (x < 0 || x >= nx || y < 0 || y >= ny || z >= nz) continue;
        const int j = vox_of_site_[size_t(x + nx * (y + ny * z))];
        if (j < 0 || !is_surface_[size_t(j)]) continue;
        visit(j);
    }
}

// The first build (step 1) sees every voxel at its nominal centre with scale L. The candidate
// test then only passes for lattice offsets o with |o| L < min(1.5 H, H) L (up to rounding), so the
// pairs are found by visiting those offsets around each surface voxel instead of searching space.
// The exact test of MODEL.md 8.2 is still applied to the real coordinates, in the same pair order.
// Returns false (nothing built) when the state is not nominal.
bool Simulation::build_collision_list_nominal() {
    if (!nominal_state()) return false;
    pairs_.clear();
    const double H = p_->collision_horizon;
    const double cut = (H * 1.5) * L_;
    const double cut2 = cut * cut;
    const double Ls = (L_ + L_) * 0.5;
    const double reach = std::fmin(1.5 * H, H) * (1.0 + 1e-6) + 1e-6;  // in lattice units, with margin
    if (!(H > 0.0)) return false;
    const int n_offs = nominal_offsets(reach);
    if (n_offs < 0) return false;
    std::vector<int>& found = found_;
    for (int i : surface_) {
        const Vec3 pi = pos_[i];
        const double r = (H * (scale_[i] + scale_[i])) * 0.5;
        const double r2 = r * r;
        found.clear();
        visit_offset_sites(i, n_offs, [&](int j) {
            const double d2 = length2(pi - pos_[j]);
            if (d2 < cut2 && d2 < r2 && !nearby(i, j)) found.push_back(j);
        });
        if (found.size() > 1) std::sort(found.begin(), found.end());
        for (int j : found) {
            const double Eb = ((E_[i] * E_[j]) / (E_[i] + E_[j])) * 2.0;
            pairs_.push_back({i, j, (Eb * (Ls * Ls)) / Ls});
        }
    }
    return true;
}

// A uniform grid of the surface voxels' current positions with cells of size `cell`, for the
// candidate searches (cell_of_, cell_start_, cell_items_, cell_pos_, grid_dims_). Returns false, and
// builds nothing, for non-finite positions, no surface voxel or a spread that needs too many cells.
bool Simulation::surface_grid(double cell) {
    const int ns = int(surface_.size());
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (int a = 0; a < ns; ++a) {
        const Vec3 p = pos_[surface_[a]];
        const double c[3] = {p.x, p.y, p.z};
        for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(c[k])) return false;
            if (c[k] < lo[k]) lo[k] = c[k];
            if (c[k] > hi[k]) hi[k] = c[k];
        }
    }
    if (ns == 0) return false;
    int64_t* dims = grid_dims_;
    int64_t ncells = 1;
    for (int k = 0; k < 3; ++k) {
        const double span = (hi[k] - lo[k]) / cell;
        dims[k] = span < 1e6 ? int64_t(span) + 1 : int64_t(1) << 40;
        ncells = ncells > (int64_t(1) << 40) / dims[k] ? (int64_t(1) << 40) : ncells * dims[k];
    }
    if (ncells > 8 * int64_t(ns) + 64) return false;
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
    std::vector<int>& fill = cell_fill_;
    fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (int a = 0; a < ns; ++a) cell_items_[size_t(fill[size_t(cell_of_[size_t(a)])]++)] = a;
    cell_pos_.resize(size_t(ns));
    for (int k = 0; k < ns; ++k) cell_pos_[size_t(k)] = pos_[surface_[cell_items_[size_t(k)]]];
    return true;
}

// Calls visit(b, position of surface voxel b) for every surface index b > a in the 27 grid cells
// around surface voxel a (the grid of surface_grid()); within a cell, in decreasing b.
template <class Visit>
void Simulation::visit_grid_successors(int a, Visit&& visit) const {
    const int64_t* dims = grid_dims_;
    const int c = cell_of_[size_t(a)];
    const int64_t cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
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
                    visit(b, cell_pos_[size_t(k)]);
                }
            }
        }
    }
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
    for (int a = 0; a < ns; ++a) {
        const int i = surface_[a];
        const double r = (H * (scale_[i] + scale_[i])) * 0.5;
        // |r|: the test is d2 < r*r, so a negative scale (min_temp_fact <= 0) still reaches |r|
        const double ra = std::fabs(r);
        if (ra > rmax) rmax = ra;
    }
    const double cell = std::fmin(cut, rmax) * (1.0 + 1e-9) + 1e-300;
    if (!(rmax > 0.0) || !surface_grid(cell)) {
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
        return;
    }
    std::vector<int>& found = found_;
    for (int a = 0; a < ns; ++a) {
        const int i = surface_[a];
        const Vec3 pi = pos_[i];
        const double r = (H * (scale_[i] + scale_[i])) * 0.5;
        const double r2 = r * r;
        found.clear();
        visit_grid_successors(a, [&](int b, const Vec3& pj) {
            const double d2 = length2(pi - pj);
            if (d2 < cut2 && d2 < r2 && !nearby(i, surface_[b])) found.push_back(b);
        });
        if (found.size() > 1) std::sort(found.begin(), found.end());
        for (int b : found) add_pair(i, surface_[b]);
    }
}

// Marks stamp_[v] = i for every voxel v within kLaterHops bonds of voxel i (breadth first over the
// bonds), stopping early once every voxel of `targets` is marked: only they are asked about.
void Simulation::stamp_within_hops(int i, const std::vector<int>& targets) {
    int unmarked = 0;
    for (int j : targets) unmarked += stamp_[size_t(j)] != i;
    std::vector<int>& frontier = bfs_frontier_;
    std::vector<int>& next = bfs_next_;
    frontier.assign(1, i);
    stamp_[size_t(i)] = i;
    for (int h = 0; h < kLaterHops && unmarked > 0 && !frontier.empty(); ++h) {
        next.clear();
        for (int u : frontier)
            for (int k = 0; k < 6; ++k) {
                const int w = nbr_[size_t(u) * 6 + size_t(k)];
                if (w < 0 || stamp_[size_t(w)] == i) continue;
                stamp_[size_t(w)] = i;
                next.push_back(w);
            }
        frontier.swap(next);
        unmarked = 0;
        for (int j : targets) unmarked += stamp_[size_t(j)] != i;
    }
}

// The later engines' candidate list (docs/contact.md): every pair of surface voxels within the watch
// radius kLaterWatch * L of each other and more than kLaterHops bonds apart, in surface-list order.
// Each pair gets the penetration stiffness 2 / (1/(2 E_i L) + 1/(2 E_j L)) and the damping
// (c_i + c_j) / 2 with c = col_damping_z * 2 sqrt(m E L). Close pairs are found from the lattice
// offsets in the nominal state (the first build), from a grid of the surface voxels otherwise.
void Simulation::search_watch_pairs() {
    pairs_.clear();
    const double W = kLaterWatch * L_;
    const double W2 = W * W;
    const int ns = int(surface_.size());
    const double zeta = p_->col_damping_z;
    std::vector<int>& found = found_;  // voxel ids of the close surface voxels after i
    std::vector<int>& kept = kept_;
    auto add_far = [&](int i) {  // the found voxels more than kLaterHops bonds from i become pairs
        if (found.empty()) return;
        if (found.size() > 1) std::sort(found.begin(), found.end());
        stamp_within_hops(i, found);
        kept.clear();
        for (int j : found)
            if (stamp_[size_t(j)] != i) kept.push_back(j);
        for (int j : kept) {
            const double ki = 2.0 * E_[i] * L_, kj = 2.0 * E_[j] * L_;
            const double ci = zeta * c_slow_[i], cj = zeta * c_slow_[j];
            pairs_.push_back({i, j, 2.0 / (1.0 / ki + 1.0 / kj), 0.5 * (ci + cj)});
        }
    };
    const int n_offs = nominal_state() ? nominal_offsets(kLaterWatch * (1.0 + 1e-6) + 1e-6) : -1;
    if (n_offs >= 0) {
        for (int i : surface_) {
            const Vec3 pi = pos_[i];
            found.clear();
            visit_offset_sites(i, n_offs, [&](int j) {
                if (length2(pi - pos_[j]) <= W2) found.push_back(j);
            });
            add_far(i);
        }
    } else if (surface_grid(W * (1.0 + 1e-9))) {
        for (int a = 0; a < ns; ++a) {
            const int i = surface_[a];
            const Vec3 pi = pos_[i];
            found.clear();
            visit_grid_successors(a, [&](int b, const Vec3& pj) {
                if (length2(pi - pj) <= W2) found.push_back(surface_[b]);
            });
            add_far(i);
        }
    } else {
        for (int a = 0; a < ns; ++a) {
            const int i = surface_[a];
            found.clear();
            for (int b = a + 1; b < ns; ++b)
                if (length2(pos_[i] - pos_[surface_[b]]) <= W2) found.push_back(surface_[b]);
            add_far(i);
        }
    }
    stamp_.assign(size_t(n_), -1);
}

void Simulation::build_collision_list() {
    if (later_contact())
        search_watch_pairs();
    else if (!build_collision_list_nominal())
        search_collision_pairs();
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
