#include "thickness_field.hpp"

#include "field_spread.hpp"

#include "wet_map.hpp"  // texel_index

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace fountain::surface {

struct ThicknessField::Texel {
    uint32_t slot;
    Vec3 x;       // centre
    double area;  // m^2 of the triangle it covers
};

// A triangle's stencil: the triangles its texels reach and, when short
// enough to store, its texels' rows (texel k of texels_of: runs
// [start[k], start[k + 1]) of run, their weights from weight[first[k]] on,
// h_to += w V). A run is a stretch of consecutive texels of one
// triangle, short gaps filled with weight 0, so a row is spread a vector
// at a time with no destination per entry.
struct ThicknessField::Stencil {
    std::vector<uint32_t> reach;
    std::vector<uint32_t> start, first;
    std::vector<RowRun> run;
    std::vector<float> weight;
    bool stored() const { return !start.empty(); }
};

ThicknessField::ThicknessField(const FilmMesh& mesh, uint32_t resolution, double kernel_radius, double density)
    : mesh_(mesh), tris_(mesh.triangle_count()), res_(resolution), radius_(kernel_radius), rho_(density),
      deposit_(slots()), spread_volume_(slots()), spread_(slots()), thickness_(slots()),
      vel_(3 * slots()), norm_(slots()), self_(slots()) {
    for (uint32_t k = 0; k < res_; ++k) centre_.push_back((k + 0.5) / res_);
    words_ = (res_ * res_ + 63) / 64;
    wet_now_.assign(size_t(tris_) * words_, 0);
    wet_last_.assign(size_t(tris_) * words_, 0);
    moving_.assign(size_t(tris_) * words_, 0);
    used_.assign(res_ * res_, 0);
    for (uint32_t b = 0, k = 0; b < res_; ++b)
        for (uint32_t a = 0; a + b < res_; ++a) used_[b * res_ + a] = k++;
    count_.assign(tris_, 0);
    dirty_.assign(tris_, 0);
    stencil_.resize(tris_);
    bound_.resize(tris_);
    for (uint32_t t = 0; t < tris_; ++t) {
        const FilmTriangle& f = mesh.tri(t);
        Vec3 c = mesh.centroid(t);
        bound_[t] = std::max({(f.a - c).norm(), (f.a + f.e1 - c).norm(), (f.a + f.e2 - c).norm()});
    }
}

ThicknessField::~ThicknessField() = default;

// The used texels of triangle t (a + b <= res - 1), appended to out: centre
// at u = (a + 0.5) / res, v = (b + 0.5) / res; those on the diagonal cover
// half a cell.
void ThicknessField::texels_of(uint32_t t, std::vector<Texel>& out) const {
    const FilmTriangle& f = mesh_.tri(t);
    const double area = 0.5 * f.e1.cross(f.e2).norm();
    const double cell = 2.0 * area / (double(res_) * res_);
    for (uint32_t b = 0; b < res_; ++b)
        for (uint32_t a = 0; a + b < res_; ++a)
            out.push_back({(t * res_ + b) * res_ + a, mesh_.point(t, (a + 0.5) / res_, (b + 0.5) / res_),
                           a + b + 1 == res_ ? 0.5 * cell : cell});
}

// Triangles within reach of t: connected to it across welded edges and
// with some point possibly closer than the radius (bounding spheres).
// Sorted: a fixed order of the sums.
std::vector<uint32_t> ThicknessField::reach_of(uint32_t t) const {
    std::vector<uint32_t> found{t};
    std::unordered_set<uint32_t> seen{t};
    const Vec3 c = mesh_.centroid(t);
    for (size_t q = 0; q < found.size(); ++q) {
        const FilmTriangle& f = mesh_.tri(found[q]);
        for (int e = 0; e < 3; ++e) {
            uint32_t g = f.neighbor[e];
            if (g == FTN_NONE || seen.count(g)) continue;
            if ((mesh_.centroid(g) - c).norm() < radius_ + bound_[t] + bound_[g]) found.push_back(g), seen.insert(g);
        }
    }
    std::sort(found.begin(), found.end());
    return found;
}

// The texels of a reach's triangles one after another (for_row's, worked
// out once for all the rows of a triangle).
std::vector<ThicknessField::Texel> ThicknessField::reach_texels(const std::vector<uint32_t>& reach) const {
    std::vector<Texel> texels;
    texels.reserve(reach.size() * res_ * (res_ + 1) / 2);
    for (uint32_t g : reach) texels_of(g, texels);
    return texels;
}

// The row of texel i (centre x): f(j, W, A_j) for every texel j of the
// reach within the radius (i itself always), W = (1 - d^2 / eps^2)^2, A_j
// its area, in reach order, then texel order. A triangle whose bounding
// sphere lies wholly beyond the radius (with a margin for rounding) has
// none and is skipped. texels: reach_texels(reach).
template <class F>
void ThicknessField::for_row(uint32_t i, const Vec3& x, const std::vector<uint32_t>& reach,
                             const std::vector<Texel>& texels, F&& f) const {
    const double r2 = radius_ * radius_;
    const size_t used = size_t(res_) * (res_ + 1) / 2;
    for (size_t q = 0; q < reach.size(); ++q) {
        const uint32_t g = reach[q];
        const double far = (radius_ + bound_[g]) * (1 + 1e-6);
        if ((x - mesh_.centroid(g)).squaredNorm() > far * far) continue;
        for (const Texel *j = texels.data() + q * used, *end = j + used; j != end; ++j) {
            const double d2 = (x - j->x).squaredNorm();
            if (j->slot != i && !(d2 < r2)) continue;
            const double s = j->slot == i ? 1.0 : 1.0 - d2 / r2;
            f(j->slot, s * s, j->area);
        }
    }
}

// Normalisation Z = sum_j W_ij A_j, so a texel spreads exactly its volume;
// its own weight is 1 / Z. Rows short enough are stored as w = W / Z.
void ThicknessField::build_stencil(uint32_t t) {
    auto st = std::make_unique<Stencil>();
    st->reach = reach_of(t);
    const std::vector<Texel> rt = reach_texels(st->reach);
    std::vector<Texel> mine;
    texels_of(t, mine);
    size_t entries = 0;
    for (const Texel& i : mine) {
        double z = 0;
        for_row(i.slot, i.x, st->reach, rt, [&](uint32_t, double w, double area) { z += w * area, ++entries; });
        norm_[i.slot] = z;
        self_[i.slot] = float(1.0 / z);
    }
    if (entries <= size_t(kCachedRowLength) * mine.size()) {
        // A run goes on over a gap of up to kGap texels of its triangle
        // (weights 0: two of them are the bytes of a new run).
        constexpr uint32_t kGap = 2;
        const uint32_t per = res_ * res_;
        st->start.reserve(mine.size() + 1);
        st->first.reserve(mine.size() + 1);
        for (const Texel& i : mine) {
            st->start.push_back(uint32_t(st->run.size()));
            st->first.push_back(uint32_t(st->weight.size()));
            const double z = norm_[i.slot];
            const size_t row_begin = st->run.size();
            for_row(i.slot, i.x, st->reach, rt, [&](uint32_t j, double w, double) {
                RowRun* r = st->run.size() > row_begin ? &st->run.back() : nullptr;
                const bool join = r && r->to / per == j / per && j >= r->to + r->len && j - (r->to + r->len) <= kGap;
                if (join) {
                    st->weight.insert(st->weight.end(), j - (r->to + r->len), 0.0f);
                    r->len = j + 1 - r->to;
                } else {
                    st->run.push_back({j, 1});
                }
                st->weight.push_back(float(w / z));
            });
        }
        st->start.push_back(uint32_t(st->run.size()));
        st->first.push_back(uint32_t(st->weight.size()));
        st->weight.insert(st->weight.end(), 3, 0.0f);  // a run's last vector reads up to 3 past it
        st->run.shrink_to_fit();
        st->weight.shrink_to_fit();
        stored_entries_.fetch_add(entries, std::memory_order_relaxed);
    }
    stencil_[t] = std::move(st);
    stencil_count_.fetch_add(1, std::memory_order_relaxed);
}

double ThicknessField::self_weight_of(uint32_t texel) const {
    const uint32_t t = texel / (res_ * res_);
    const std::vector<uint32_t> reach = reach_of(t);
    const std::vector<Texel> rt = reach_texels(reach);
    std::vector<Texel> mine;
    texels_of(t, mine);
    for (const Texel& i : mine) {
        if (i.slot != texel) continue;
        double z = 0;
        for_row(i.slot, i.x, reach, rt, [&](uint32_t, double w, double area) { z += w * area; });
        return float(1.0 / z);
    }
    return 0.0;  // not a used texel
}

void ThicknessField::fetch_ahead(uint32_t t) const {
    const uint32_t per = res_ * res_;
    if (const Stencil* st = stencil_[t].get())
        for (size_t b = 0; b < st->start.size() * sizeof(uint32_t); b += 64) {
            __builtin_prefetch(reinterpret_cast<const char*>(st->start.data()) + b);
            __builtin_prefetch(reinterpret_cast<const char*>(st->first.data()) + b);
        }
    for (uint32_t word = 0; word < words_; ++word)
        for (uint64_t bits = wet_now_[size_t(t) * words_ + word] | wet_last_[size_t(t) * words_ + word]; bits;
             bits &= bits - 1) {
            const size_t i = size_t(t) * per + word * 64 + uint32_t(__builtin_ctzll(bits));
            __builtin_prefetch(&deposit_[i]);
            __builtin_prefetch(&spread_volume_[i]);
        }
}

bool ThicknessField::any(const std::vector<uint64_t>& mask, uint32_t t) const {
    for (uint32_t w = 0; w < words_; ++w)
        if (mask[size_t(t) * words_ + w]) return true;
    return false;
}

// Every texel of t whose volume changed from V (spread now) to V' adds
// round(V' w) - round(V w) to the texels of its row: the sums then hold
// each term round(V' w) rounded on its own, as a spread from zero would.
// Only texels with water now or last step can change.
void ThicknessField::update(uint32_t t, uint32_t lo, uint32_t hi, std::vector<std::pair<uint32_t, int64_t>>& other) {
    const Stencil& st = *stencil_[t];
    const uint32_t per = res_ * res_, first_own = lo * per, own = (hi - lo) * per;
    const uint32_t first = t * per;
    static const SpreadRow spread_row = spread_row_for_cpu();
    bool changes = false;
    std::vector<Texel> reach;  // for rows summed on the fly, when first needed
    // The texels whose volume changed.
    uint32_t changed[64];
    int64_t volume[64];
    for (uint32_t word = 0; word < words_; ++word) {
        uint64_t& now = wet_now_[size_t(t) * words_ + word];
        uint64_t& last = wet_last_[size_t(t) * words_ + word];
        uint32_t count = 0;
        for (uint64_t bits = now | last; bits; bits &= bits - 1) {
            const uint32_t l = word * 64 + uint32_t(__builtin_ctzll(bits)), i = first + l;
            // Dry now (no particle overwrote last step's deposit): zero.
            if (!(now >> (l - word * 64) & 1)) deposit_[i] = Deposit{};
            const int64_t v = deposit_[i].volume;
            if (v != spread_volume_[i]) {
                volume[count] = v, changed[count++] = l;
                if (st.stored()) {
                    __builtin_prefetch(st.run.data() + st.start[used_[l]]);
                    __builtin_prefetch(st.weight.data() + st.first[used_[l]]);
                }
            }
        }
        last = now;
        now = 0;
        changes |= count > 0;
        for (uint32_t q = 0; q < count; ++q) {
            // The next changed texel's whole row (a wide kernel's is 10-20 lines).
            if (q + 1 < count && st.stored()) {
                const uint32_t k = used_[changed[q + 1]];
                const char* runs = reinterpret_cast<const char*>(st.run.data() + st.start[k]);
                const char* w = reinterpret_cast<const char*>(st.weight.data() + st.first[k]);
                for (size_t b = 64; b < (st.start[k + 1] - st.start[k]) * sizeof(RowRun); b += 64) __builtin_prefetch(runs + b);
                for (size_t b = 64; b < (st.first[k + 1] - st.first[k]) * sizeof(float); b += 64) __builtin_prefetch(w + b);
            }
            const uint32_t l = changed[q], i = first + l;
            const int64_t v = volume[q], was = spread_volume_[i];
            spread_volume_[i] = v;
            if (st.stored()) {
                // Runs in this range are added a vector at a time, the
                // others' nonzero changes listed.
                const uint32_t k = used_[l];
                const RowRun* run = st.run.data() + st.start[k];
                const uint32_t runs = st.start[k + 1] - st.start[k];
                const float* w = st.weight.data() + st.first[k];
                if (spread_row(spread_.data(), run, runs, w, double(v), double(was), first_own, own))
                    for (uint32_t s = 0; s < runs; w += run[s++].len)
                        if (run[s].to - first_own >= own)
                            for (uint32_t e = 0; e < run[s].len; ++e)
                                if (w[e] != 0.0f) other.emplace_back(run[s].to + e, change(double(v), double(was), w[e]));
                continue;
            }
            // Long rows, summed on the fly with the same weights as stored ones.
            if (reach.empty()) reach = reach_texels(st.reach);
            const uint32_t a = l % res_, b = l / res_;
            const double z = norm_[i];
            for_row(i, mesh_.point(t, centre_[a], centre_[b]), st.reach, reach, [&](uint32_t j, double w, double) {
                const int64_t d = change(double(v), double(was), float(w / z));
                if (j - first_own < own) add(j, d);
                else other.emplace_back(j, d);
            });
        }
    }
    // The sums of the triangles t reaches may have changed: their h follows
    // (those of other ranges are marked when their entries are added).
    if (changes)
        for (uint32_t g : st.reach)
            if (g - lo < hi - lo) dirty_[g] = 1;
}

// One range of triangles per thread, about equal in last step's particles
// (the cut only shares out the work: results do not depend on it).
void ThicknessField::plan_ranges() {
    // The threads this step may use: the arena's, under any global limit.
    const size_t threads = std::min(size_t(tbb::this_task_arena::max_concurrency()),
                                    tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    const uint32_t parts = std::clamp<uint32_t>(uint32_t(threads), 1, std::max(tris_, 1u));
    uint64_t total = 0;
    for (uint32_t c : count_) total += c;
    cut_.assign(1, 0);
    uint64_t seen = 0;
    for (uint32_t t = 0; t < tris_ && cut_.size() < parts; ++t) {
        seen += count_[t] + (total == 0);  // no particles yet: equal triangle counts
        if (seen * parts >= (total + (total == 0) * tris_) * cut_.size()) cut_.push_back(t + 1);
    }
    while (cut_.size() <= parts) cut_.push_back(tris_);
}

void ThicknessField::build(const uint32_t* tri, const double* uv, const double* mass, const double* vel, size_t n) {
    const uint32_t per = res_ * res_;
    // Last build's deposit (kept for velocity()) is not cleared first: a
    // texel's first particle this step overwrites it, and update() zeroes
    // the texels that had water last step and have none now.
    vel_current_ = false;
    momentum_ = vel != nullptr;
    plan_ranges();
    const size_t ranges = cut_.size() - 1;
    // Deposit: each particle's volume and momentum into its texel, each
    // range's thread taking the particles on its triangles.
    tbb::parallel_for(size_t(0), ranges, [&](size_t r) {
        const uint32_t lo = cut_[r], hi = cut_[r + 1];
        std::fill(count_.begin() + lo, count_.begin() + hi, 0u);
        double last_mass = -1;
        int64_t volume = 0;
        // In chunks: the chunk's texels are found and fetched first, so the
        // sums do not wait on memory one particle at a time.
        constexpr size_t kChunk = 64;
        uint32_t mine[kChunk], texel[kChunk];
        for (size_t begin = 0; begin < n; begin += kChunk) {
            const size_t end = std::min(n, begin + kChunk);
            uint32_t count = 0;
            for (size_t i = begin; i < end; ++i) {
                // The particles' own lines two chunks ahead (8 particles a
                // time: their uv, mass and velocity), fetched by hand: the
                // random prefetches keep the line fill buffers busy and the
                // hardware's stream prefetch falls behind.
                if (const size_t j = i + 2 * kChunk; i % 8 == 0 && j < n) {
                    if (vel)
                        for (size_t b = 0; b < 3 * 8; b += 8) __builtin_prefetch(vel + 3 * j + b);
                    __builtin_prefetch(mass + j);
                    __builtin_prefetch(uv + 2 * j);
                    __builtin_prefetch(uv + 2 * j + 8);
                }
                const uint32_t t = tri[i];
                if (t - lo >= hi - lo) continue;  // another range's, or not on the mesh (t >= triangle count)
                const uint32_t k = texel_index(res_, t, uv[2 * i], uv[2 * i + 1]);
                __builtin_prefetch(&deposit_[k], 1);
                mine[count] = uint32_t(i - begin), texel[count++] = k;
            }
            for (uint32_t q = 0; q < count; ++q) {
                const size_t i = begin + mine[q];
                const double m = mass[i];
                if (m != last_mass) volume = to_quanta(m / rho_ / kVolumeQuantum), last_mass = m;
                const uint32_t t = tri[i], l = texel[q] - t * per;
                uint64_t& now = wet_now_[size_t(t) * words_ + l / 64];
                const uint64_t bit = uint64_t(1) << (l % 64);
                Deposit& d = deposit_[texel[q]];
                if (!(now & bit)) d = Deposit{}, now |= bit;  // the texel's first this step: last step's sums go
                d.volume += volume;
                // Without them the momenta hold what they may: nothing reads
                // them before a build that sums them from zero again.
                if (vel)
                    for (int c = 0; c < 3; ++c) d.momentum[c] += to_quanta(m * vel[3 * i + c] / kMomentumQuantum);
                ++count_[t];
            }
        }
    });
    // The triangles whose texels may change (water on them now or last
    // step); stencils for those that never held water.
    active_.clear();
    std::vector<uint32_t> fresh;
    for (uint32_t t = 0; t < tris_; ++t) {
        const bool now = any(wet_now_, t);
        if (now || any(wet_last_, t)) active_.push_back(t);
        if (now && !stencil_[t]) fresh.push_back(t);
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, fresh.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t q = r.begin(); q != r.end(); ++q) build_stencil(fresh[q]);
    });
    // Spread the changes: each range's thread its source triangles, writing
    // the texels of its range; entries reaching other ranges are added after.
    std::vector<std::vector<std::pair<uint32_t, int64_t>>> other(ranges);
    tbb::parallel_for(size_t(0), ranges, [&](size_t r) {
        const uint32_t lo = cut_[r], hi = cut_[r + 1];
        auto q = std::lower_bound(active_.begin(), active_.end(), lo);
        for (; q != active_.end() && *q < hi; ++q) {
            // What update reads, fetched a triangle or two ahead: the scan's
            // lines are few and scattered, so the hardware does not.
            if (active_.end() - q > 2)
                if (const Stencil* st = stencil_[q[2]].get()) __builtin_prefetch(st);
            if (active_.end() - q > 1) fetch_ahead(q[1]);
            update(*q, lo, hi, other[r]);
        }
    });
    // (Entries come a run at a time: the triangle is divided out only when
    // the texel leaves the last one's slots.)
    for (const auto& list : other) {
        uint32_t first = 0;  // the last triangle's first slot
        bool marked = false;
        for (const auto& [to, d] : list) {
            spread_[to] += d;
            if (!marked || to - first >= per) first = to / per * per, dirty_[to / per] = 1, marked = true;
        }
    }
    thickness_current_ = false;
}

const ThicknessField::Table<double>& ThicknessField::thickness() const {
    if (thickness_current_) return thickness_;
    // The same doubles at() gives, on the triangles whose sums changed.
    const uint32_t per = res_ * res_;
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, tris_, 512), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t g = r.begin(); g != r.end(); ++g) {
            if (!dirty_[g]) continue;
            dirty_[g] = 0;
            for (size_t k = size_t(g) * per, end = k + per; k != end; ++k)
                thickness_[k] = double(spread_[k]) * kVolumeQuantum;
        }
    });
    thickness_current_ = true;
    return thickness_;
}

const ThicknessField::Table<float>& ThicknessField::velocity() const {
    if (vel_current_) return vel_;
    // Texels with water at the last build get its mean velocity (0 if its
    // volume rounds to nothing); those that had one before and are dry now, 0.
    const uint32_t per = res_ * res_;
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, tris_, 256), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t t = r.begin(); t != r.end(); ++t)
            for (uint32_t word = 0; word < words_; ++word) {
                const size_t at = size_t(t) * words_ + word;
                for (uint64_t bits = wet_last_[at] | moving_[at]; bits; bits &= bits - 1) {
                    const size_t i = size_t(t) * per + word * 64 + uint32_t(__builtin_ctzll(bits));
                    const Deposit& d = deposit_[i];
                    const int64_t v = d.volume;
                    for (int c = 0; c < 3; ++c)
                        vel_[3 * i + c] = v > 0 ? float(double(d.momentum[c]) * kMomentumQuantum /
                                                        (double(v) * kVolumeQuantum * rho_))
                                                : 0.0f;
                }
                moving_[at] = wet_last_[at];
            }
    });
    vel_current_ = true;
    return vel_;
}

}  // namespace fountain::surface
