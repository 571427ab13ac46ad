#include "thickness_field.hpp"

#include "wet_map.hpp"  // texel_index

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#endif

namespace fountain::surface {

namespace {

// Fixed-point quanta of the deposit: integer sums are exact in any order.
constexpr double kVolumeQuantum = 1e-18;    // m^3
constexpr double kMomentumQuantum = 1e-15;  // kg m/s

// std::llrint (round to nearest in the current mode) without the library
// call: the same instruction the C library uses on x86-64.
inline int64_t to_quanta(double x) {
#if defined(__SSE2__) && defined(__x86_64__)
    return _mm_cvtsd_si64(_mm_set_sd(x));
#else
    return std::llrint(x);
#endif
}

struct Texel {
    uint32_t slot;
    Vec3 x;       // centre
    double area;  // m^2 of the triangle it covers
};

// The used texels of triangle t (a + b <= res - 1): centre at
// u = (a + 0.5) / res, v = (b + 0.5) / res; those on the diagonal cover half a cell.
void texels_of(const FilmMesh& mesh, uint32_t t, uint32_t res, std::vector<Texel>& out) {
    out.clear();
    const FilmTriangle& f = mesh.tri(t);
    const double area = 0.5 * f.e1.cross(f.e2).norm();
    const double cell = 2.0 * area / (double(res) * res);
    for (uint32_t b = 0; b < res; ++b)
        for (uint32_t a = 0; a + b < res; ++a)
            out.push_back({(t * res + b) * res + a, mesh.point(t, (a + 0.5) / res, (b + 0.5) / res),
                           a + b + 1 == res ? 0.5 * cell : cell});
}

// Triangles within reach of t: connected to it across welded edges and
// with some point possibly closer than `radius` (bounding spheres).
std::vector<uint32_t> reach_of(const FilmMesh& mesh, uint32_t t, double radius, const std::vector<double>& bound) {
    std::vector<uint32_t> found{t};
    const Vec3 c = mesh.centroid(t);
    for (size_t q = 0; q < found.size(); ++q) {
        const FilmTriangle& f = mesh.tri(found[q]);
        for (int e = 0; e < 3; ++e) {
            uint32_t g = f.neighbor[e];
            if (g == FTN_NONE || std::find(found.begin(), found.end(), g) != found.end()) continue;
            if ((mesh.centroid(g) - c).norm() < radius + bound[t] + bound[g]) found.push_back(g);
        }
    }
    std::sort(found.begin(), found.end());  // a fixed order of the gather
    return found;
}

}  // namespace

ThicknessField::ThicknessField(const FilmMesh& mesh, uint32_t resolution, double kernel_radius, double density)
    : tris_(mesh.triangle_count()), res_(resolution), radius_(kernel_radius), rho_(density) {
    const size_t slots = size_t(tris_) * res_ * res_;
    volume_.assign(slots, 0);
    momentum_.assign(3 * slots, 0);
    occupied_.assign(tris_, 0);
    live_.assign(tris_, 0);
    moving_.assign(tris_, 0);
    spread_.assign(slots, 0);
    h_.assign(slots, 0.0);
    vel_.assign(3 * slots, 0.0f);

    std::vector<double> bound(tris_);  // centroid to farthest vertex
    for (uint32_t t = 0; t < tris_; ++t) {
        const FilmTriangle& f = mesh.tri(t);
        Vec3 c = mesh.centroid(t);
        bound[t] = std::max({(f.a - c).norm(), (f.a + f.e1 - c).norm(), (f.a + f.e2 - c).norm()});
    }
    // Per triangle (in parallel): its reach and its texels' raw kernel
    // weights W = (1 - d^2 / eps^2)^2 to every texel within the radius.
    struct Part {
        std::vector<uint32_t> reach, count, src;
        std::vector<double> w;
    };
    std::vector<Part> parts(tris_);
    const double r2 = radius_ * radius_;
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, tris_, 64), [&](const tbb::blocked_range<uint32_t>& r) {
        std::vector<Texel> mine, theirs;
        for (uint32_t t = r.begin(); t != r.end(); ++t) {
            Part& p = parts[t];
            p.reach = reach_of(mesh, t, radius_, bound);
            texels_of(mesh, t, res_, mine);
            std::vector<std::vector<Texel>> around(p.reach.size());
            for (size_t g = 0; g < p.reach.size(); ++g) texels_of(mesh, p.reach[g], res_, around[g]);
            for (const Texel& i : mine) {
                uint32_t n = 0;
                for (const auto& list : around)
                    for (const Texel& j : list) {
                        double d2 = (i.x - j.x).squaredNorm();
                        if (j.slot != i.slot && !(d2 < r2)) continue;
                        double s = j.slot == i.slot ? 1.0 : 1.0 - d2 / r2;
                        p.src.push_back(j.slot);
                        p.w.push_back(s * s);
                        ++n;
                    }
                p.count.push_back(n);
            }
        }
    });
    // Concatenate in triangle order. Row j lists the texels that source
    // texel j spreads to; its weights are normalised by Z_j = sum_i W_ij A_i,
    // so it spreads exactly its volume.
    std::vector<double> area(slots, 0.0), z(slots, 0.0);
    std::vector<Texel> mine;
    for (uint32_t t = 0; t < tris_; ++t) {
        texels_of(mesh, t, res_, mine);
        for (const Texel& i : mine) area[i.slot] = i.area;
    }
    std::vector<double> raw;
    for (uint32_t t = 0; t < tris_; ++t) {
        texels_of(mesh, t, res_, mine);
        const Part& p = parts[t];
        size_t s = 0;
        for (size_t k = 0; k < mine.size(); ++k) {
            for (uint32_t c = 0; c < p.count[k]; ++c, ++s) {
                to_.push_back(p.src[s]);
                raw.push_back(p.w[s]);
                z[mine[k].slot] += p.w[s] * area[p.src[s]];
            }
        }
    }
    // start_ per slot: unused slots and the end get the next used one's start.
    {
        std::vector<uint32_t> begin(slots + 1, 0), len(slots, 0);
        uint32_t pos = 0;
        for (uint32_t t = 0; t < tris_; ++t) {
            texels_of(mesh, t, res_, mine);
            const Part& p = parts[t];
            for (size_t k = 0; k < mine.size(); ++k) {
                begin[mine[k].slot] = pos;
                len[mine[k].slot] = p.count[k];
                pos += p.count[k];
            }
        }
        // Slots run t-major, then b, then a: the concatenation is in slot order.
        uint32_t next = pos;
        for (size_t i = slots; i-- > 0;) {
            if (len[i] == 0) begin[i] = next;
            next = begin[i];
        }
        begin[slots] = pos;
        start_ = std::move(begin);
    }
    w_.resize(raw.size());
    self_.assign(slots, 0.0f);
    for (size_t j = 0; j < slots; ++j)
        for (uint32_t s = start_[j]; s < start_[j + 1]; ++s) {
            w_[s] = float(raw[s] / z[j]);
            if (to_[s] == j) self_[j] = w_[s];
        }
    reach_start_.assign(tris_ + 1, 0);
    for (uint32_t t = 0; t < tris_; ++t) {
        reach_start_[t] = uint32_t(reach_.size());
        reach_.insert(reach_.end(), parts[t].reach.begin(), parts[t].reach.end());
    }
    reach_start_[tris_] = uint32_t(reach_.size());
}

void ThicknessField::build(const uint32_t* tri, const double* uv, const double* mass, const double* vel, size_t n) {
    // Deposit: each particle's volume and momentum into its texel.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            uint32_t t = tri[i];
            if (t >= tris_) continue;
            uint32_t k = texel_index(res_, t, uv[2 * i], uv[2 * i + 1]);
            const double m = mass[i];
            std::atomic_ref<int64_t>(volume_[k]).fetch_add(to_quanta(m / rho_ / kVolumeQuantum), std::memory_order_relaxed);
            int64_t* p = &momentum_[3 * size_t(k)];
            for (int c = 0; c < 3; ++c)
                std::atomic_ref<int64_t>(p[c]).fetch_add(to_quanta(m * vel[3 * i + c] / kMomentumQuantum),
                                                         std::memory_order_relaxed);
            // Relaxed atomic load first: most particles land on a triangle
            // already marked, and a plain read would race with the store.
            std::atomic_ref<uint8_t> occupied(occupied_[t]);
            if (!occupied.load(std::memory_order_relaxed)) occupied.store(1, std::memory_order_relaxed);
        }
    });
    // Spread: every texel holding water adds V w to the texels of its row.
    // Each term is rounded to the quantum on its own, so the integer sums
    // do not depend on the order (or the thread count).
    const uint32_t per = res_ * res_;
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, tris_, 16), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t t = r.begin(); t != r.end(); ++t) {
            if (!occupied_[t]) continue;
            for (size_t j = size_t(t) * per; j < size_t(t + 1) * per; ++j) {
                const int64_t v = volume_[j];
                if (v == 0) continue;
                for (uint32_t s = start_[j]; s < start_[j + 1]; ++s)
                    std::atomic_ref<int64_t>(spread_[to_[s]])
                        .fetch_add(to_quanta(double(v) * double(w_[s])), std::memory_order_relaxed);
            }
        }
    });
    // Read out and clear the sums on the used texels of the triangles within
    // reach of water; texels out of reach are zeroed once.
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, tris_, 16), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t t = r.begin(); t != r.end(); ++t) {
            bool near = false;
            for (uint32_t q = reach_start_[t]; q < reach_start_[t + 1] && !near; ++q) near = occupied_[reach_[q]] != 0;
            const size_t first = size_t(t) * per;
            if (!near) {
                if (live_[t]) std::fill(h_.begin() + first, h_.begin() + first + per, 0.0);
                live_[t] = 0;
                continue;
            }
            live_[t] = 1;
            for (uint32_t b = 0; b < res_; ++b)
                for (size_t i = first + size_t(b) * res_, end = i + (res_ - b); i < end; ++i) {
                    h_[i] = double(spread_[i]) * kVolumeQuantum;
                    spread_[i] = 0;
                }
        }
    });
    // Texel velocities (only texels with water are nonzero) and clearing,
    // on the used texels of the triangles that held water.
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, tris_, 64), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t t = r.begin(); t != r.end(); ++t) {
            const size_t first = size_t(t) * per;
            if (!occupied_[t]) {
                if (moving_[t]) std::fill(vel_.begin() + 3 * first, vel_.begin() + 3 * (first + per), 0.0f);
                moving_[t] = 0;
                continue;
            }
            moving_[t] = 1;
            occupied_[t] = 0;
            for (uint32_t b = 0; b < res_; ++b)
                for (size_t i = first + size_t(b) * res_, end = i + (res_ - b); i < end; ++i) {
                    const int64_t v = volume_[i];
                    int64_t* p = &momentum_[3 * i];
                    for (int c = 0; c < 3; ++c)
                        vel_[3 * i + c] =
                            v > 0 ? float(double(p[c]) * kMomentumQuantum / (double(v) * kVolumeQuantum * rho_)) : 0.0f;
                    volume_[i] = 0;
                    p[0] = p[1] = p[2] = 0;
                }
        }
    });
}

Vec3 ThicknessField::gradient(const FilmTriangle& f, uint32_t k) const {
    const uint32_t per = res_ * res_, rem = k % per, b = rem / res_, a = rem % res_;
    const double* h = &h_[k];
    auto diff = [&](bool minus, bool plus, ptrdiff_t step) {
        if (minus && plus) return 0.5 * res_ * (h[step] - h[-step]);
        if (plus) return res_ * (h[step] - h[0]);
        if (minus) return res_ * (h[0] - h[-step]);
        return 0.0;
    };
    const bool room = a + b + 1 < res_;  // (a + 1, b) and (a, b + 1) are used texels
    double hu = diff(a > 0, room, 1), hv = diff(b > 0, room, ptrdiff_t(res_));
    return hu * f.b1 + hv * f.b2;
}

}  // namespace fountain::surface
