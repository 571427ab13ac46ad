// The film's thickness h (m) on the wet-map texels (docs/physics.md): each
// step the particles' water volume m / rho is put into the texel under
// each particle and spread over the surface with a kernel of physical
// radius `kernel_radius` that reaches across triangle edges through the
// welded adjacency, so the field has no seams. The same field drives the
// film laws (film_step.cpp) and is exported as "fountain.film/1".
//
// Memory follows the water, not the mesh times the kernel: a triangle's
// stencil (the triangles within reach, each texel's normalisation and, for
// small kernels, its kernel rows) is built the first step water is on it
// and kept; rows longer than kCachedRowLength are summed on the fly each
// step instead of stored. The per-texel tables come zeroed from the system
// and their pages are only mapped where water is.
//
// Cost follows the change: the spread sums persist from step to step and
// each step only adds the difference of the texels whose volume changed
// (a slow film changes few). The deposit and the spread write without
// atomics: the triangles are cut into one range per thread, balanced by
// the last step's particle counts, and each thread writes only the texels
// of its range; the few row entries that reach another range are added
// after.
//
// Determinism: the deposit and the spread sum integers (fixed-point
// volumes, momenta and thicknesses; each term rounded on its own), and
// integer sums do not depend on their order or on how the work is cut. A
// texel's spread terms round(V w) are the same whether added whole or as
// the change round(V' w) - round(V w) from the last step, and a row gives
// the same weights stored or summed on the fly.
#pragma once

#include "film_mesh.hpp"
#include <fountain/huge_pages.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

namespace fountain::surface {

class ThicknessField {
public:
    template <class T>
    using Table = std::vector<T, sdk::ZeroedPageAllocator<T>>;

    // Rows (texels a texel spreads to) of at most this many entries are
    // stored; longer ones (kernels many texels wide) are summed on the fly.
    // 1024 keeps the wedge's 5 cm kernel on 1 cm texels stored (rows of
    // 171 entries on average, some over 256: at 256, 17% of its entries
    // were summed on the fly) and bounds a wet texel's rows to a few KB
    // (4 B a weight) on any mesh.
    static constexpr uint32_t kCachedRowLength = 1024;

    // Keeps a reference to mesh. Builds no stencil yet (see build).
    ThicknessField(const FilmMesh& mesh, uint32_t resolution, double kernel_radius, double density);
    ~ThicknessField();

    // Builds h from the particles (tri[i] >= triangle count: not on the
    // mesh yet, skipped) and keeps their deposit for velocity(). vel null:
    // volumes only, no momenta (nothing will ask for the velocity before the
    // next build: velocity_known() is then false). Parallel, deterministic;
    // not safe while velocity() or thickness() runs.
    void build(const uint32_t* tri, const double* uv, const double* mass, const double* vel, size_t n);

    uint32_t resolution() const { return res_; }
    uint32_t triangle_count() const { return tris_; }
    double kernel_radius() const { return radius_; }
    double density() const { return rho_; }
    // h on every texel, worked out from the sums when first asked after a
    // build (outputs ask once a frame; the laws read at() and gradient()).
    const Table<double>& thickness() const;
    // The texels' mean velocities, worked out from the deposit when first
    // asked after a build (outputs ask once a frame; the laws never do).
    // Only when velocity_known().
    const Table<float>& velocity() const;
    // The last build summed the momenta (velocity() and mean_velocity()).
    bool velocity_known() const { return momentum_; }

    double at(uint32_t texel) const { return double(spread_[texel]) * kVolumeQuantum; }
    // h that a volume V alone in texel k makes there: V * self_weight(k)
    // (1/m^2). Known for the texels of triangles that held water; computed
    // (same value) for others. Read-only: safe during the step.
    double self_weight(uint32_t texel) const {
        const float w = self_[texel];
        return w != 0.0f ? w : self_weight_of(texel);
    }
    // The mean velocity (m/s) of the particles put into texel k at the last
    // build, their momentum over their mass (zero where none): the film's
    // one velocity there. Only when velocity_known(). Read-only: safe
    // during the step.
    Vec3 mean_velocity(uint32_t k) const {
        const Deposit& d = deposit_[k];
        if (d.volume <= 0) return Vec3::Zero();
        const double s = kMomentumQuantum / (double(d.volume) * kVolumeQuantum * rho_);
        return Vec3(double(d.momentum[0]) * s, double(d.momentum[1]) * s, double(d.momentum[2]) * s);
    }
    // In-plane gradient of h at texel k of triangle f: differences with the
    // neighbouring texels of the triangle (h itself is spread across edges).
    Vec3 gradient(const FilmTriangle& f, uint32_t k) const;
    // The same for texel k at column a, row b of its triangle (texel_index's).
    Vec3 gradient(const FilmTriangle& f, uint32_t k, uint32_t a, uint32_t b) const;
    // The lines at, self_weight and gradient read at texel k (the film
    // laws' loads are random over the mesh), for the step to fetch early:
    // h is read from its fixed-point sum.
    const int64_t* h_at(uint32_t k) const { return spread_.data() + k; }
    const float* self_at(uint32_t k) const { return self_.data() + k; }
    const void* deposit_at(uint32_t k) const { return deposit_.data() + k; }  // mean_velocity's record

    // What the stencils hold now: triangles with a stencil, and stored row
    // entries (for tests and benchmarks of memory).
    size_t stencil_triangles() const { return stencil_count_.load(std::memory_order_relaxed); }
    size_t stored_row_entries() const { return stored_entries_.load(std::memory_order_relaxed); }

private:
    struct Stencil;
    struct Texel;
    static constexpr double kVolumeQuantum = 1e-18;  // m^3: fixed-point quantum of volumes and h
    // Fixed-point quantum of the deposit's momenta: integer sums are exact in any order.
    static constexpr double kMomentumQuantum = 1e-15;  // kg m/s

    const FilmMesh& mesh_;
    uint32_t tris_, res_;
    double radius_, rho_;
    std::vector<double> centre_;    // (k + 0.5) / res: texel centres' u and v
    std::vector<double> bound_;     // per triangle: centroid to farthest vertex
    // Per texel, this step's deposit (fixed point): volume and momentum x y
    // z in one 32-byte record, a single cache line for a particle's four sums.
    struct alignas(32) Deposit {
        int64_t volume, momentum[3];
    };
    Table<Deposit> deposit_;
    Table<int64_t> spread_volume_;  // per texel: the volume its row holds spread now
    Table<int64_t> spread_;         // per texel: h (fixed point), kept from step to step
    mutable Table<double> thickness_;  // h (m) of spread_, on the triangles not dirty_
    mutable bool thickness_current_ = true;
    mutable Table<float> vel_;
    mutable bool vel_current_ = true;  // vel_ is of the last build's deposit
    bool momentum_ = true;             // the last build summed the momenta
    Table<double> norm_;            // per texel: Z = sum_i W A_i of its row (0: no stencil yet)
    Table<float> self_;             // per texel: its own weight in its row (0: no stencil yet)
    // Per triangle, words_ bit masks over its texel slots: the texels a
    // particle is on this step, and last step (where velocities and spread
    // volumes may be nonzero). The per-texel work visits only these.
    uint32_t words_;
    std::vector<uint64_t> wet_now_, wet_last_;
    mutable std::vector<uint64_t> moving_;  // per triangle, the same masks: where vel_ may be nonzero
    std::vector<uint32_t> used_;    // per slot of a triangle: its index among the used texels (rows' order)
    std::vector<uint32_t> count_;   // per triangle: particles on it last step (balances the ranges)
    // Per triangle: spread_ changed since thickness_ was worked out; in a
    // build written only by its range's thread.
    mutable std::vector<uint8_t> dirty_;
    std::vector<uint32_t> cut_;     // range r of the threads' work: triangles [cut_[r], cut_[r + 1])
    std::vector<std::unique_ptr<Stencil>> stencil_;  // per triangle; built when water first comes
    std::vector<uint32_t> active_;  // this step: triangles occupied now or last step, ascending
    std::atomic<size_t> stencil_count_{0}, stored_entries_{0};

    size_t slots() const { return size_t(tris_) * res_ * res_; }
    void texels_of(uint32_t t, std::vector<Texel>& out) const;
    std::vector<uint32_t> reach_of(uint32_t t) const;
    std::vector<Texel> reach_texels(const std::vector<uint32_t>& reach) const;
    template <class F>
    void for_row(uint32_t i, const Vec3& x, const std::vector<uint32_t>& reach, const std::vector<Texel>& texels,
                 F&& f) const;
    void build_stencil(uint32_t t);
    void plan_ranges();
    bool any(const std::vector<uint64_t>& mask, uint32_t t) const;
    // Prefetches the lines update(t) reads first.
    void fetch_ahead(uint32_t t) const;
    // Adds t's spread changes (entries outside triangles [lo, hi) go to
    // `other`).
    void update(uint32_t t, uint32_t lo, uint32_t hi, std::vector<std::pair<uint32_t, int64_t>>& other);
    void add(uint32_t texel, int64_t d) {
        spread_[texel] += d;
        dirty_[texel / (res_ * res_)] = 1;
    }
    double self_weight_of(uint32_t texel) const;
};

// Inline: the film step calls it for every particle.
inline Vec3 ThicknessField::gradient(const FilmTriangle& f, uint32_t k) const {
    const uint32_t per = res_ * res_, rem = k % per;
    return gradient(f, k, rem % res_, rem / res_);
}

inline Vec3 ThicknessField::gradient(const FilmTriangle& f, uint32_t k, uint32_t a, uint32_t b) const {
    const int64_t* s = &spread_[k];
    auto h = [s](ptrdiff_t at) { return double(s[at]) * kVolumeQuantum; };
    auto diff = [&](bool minus, bool plus, ptrdiff_t step) {
        if (minus && plus) return 0.5 * res_ * (h(step) - h(-step));
        if (plus) return res_ * (h(step) - h(0));
        if (minus) return res_ * (h(0) - h(-step));
        return 0.0;
    };
    const bool room = a + b + 1 < res_;  // (a + 1, b) and (a, b + 1) are used texels
    double hu = diff(a > 0, room, 1), hv = diff(b > 0, room, ptrdiff_t(res_));
    return hu * f.b1 + hv * f.b2;
}

}  // namespace fountain::surface
