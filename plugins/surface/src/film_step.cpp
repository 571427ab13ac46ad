#include "film_step.hpp"

#include "step_lanes.hpp"
#include "velocity_sharing.hpp"

// x86: streaming stores and an AVX2 build of the step loop picked at run
// time; elsewhere (or with FOUNTAIN_PORTABLE_KERNELS) plain stores and one
// portable build. Same bits either way.
#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_SURFACE_X86 1
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>

namespace fountain::surface {

namespace {

constexpr size_t kPrefetch = 8;  // particles ahead whose data is prefetched

// Particle radius r = cbrt(3 m / (4 pi rho)) and the adhesion limit
// k_a pi r^2 / m (m/s^2) that pull-off accelerations are compared with.
// The film model also needs the particle's volume V = m / rho and
// `height` 4r/3, a lone drop's thickness (its volume over its contact disc
// pi r^2, so k_a / (rho height) is the report's k_a pi r^2 / m).
struct Adhesion {
    double radius = 0;
    double accel = 0;
    double volume = 0, height = 0;
    static Adhesion of(double mass, double k_a, double density) {
        Adhesion a;
        a.radius = std::cbrt(3.0 * mass / (4.0 * std::numbers::pi * density));
        a.accel = k_a * std::numbers::pi * a.radius * a.radius / mass;
        a.volume = mass / density;
        a.height = 4.0 * a.radius / 3.0;
        return a;
    }
};

inline Vec3 load(const double* a, size_t i) { return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }
inline void store(double* a, size_t i, const Vec3& v) { a[3 * i] = v.x(), a[3 * i + 1] = v.y(), a[3 * i + 2] = v.z(); }

// position_prev is not read in the step: it is written with streaming
// (non-temporal) stores, so its lines are not fetched first (a third less
// memory traffic for it when the arrays do not fit the cache). Whole lines
// at once: 8 particles' positions are 3 lines, copied before the step
// moves them; single 8-byte streaming stores would leave the write-combining
// buffers part-filled for hundreds of cycles and cost more than they save.
constexpr size_t kStreamGroup = 8;
inline void stream_group(const double* from, double* to, size_t i) {
#if defined(FOUNTAIN_SURFACE_X86)
    for (size_t k = 3 * i; k != 3 * (i + kStreamGroup); k += 2) _mm_stream_pd(to + k, _mm_loadu_pd(from + k));
#else
    std::memcpy(to + 3 * i, from + 3 * i, 3 * kStreamGroup * sizeof(double));
#endif
}

inline bool inside(const Vec3& p, const Vec3& lo, const Vec3& hi) {
    for (int k = 0; k < 3; ++k)
        if (!(p[k] >= lo[k] && p[k] <= hi[k])) return false;
    return true;
}

// One particle's step (the pull rough_turn and the friction factors
// report_friction gave for its start state): adhesion, velocity, walk.
// Returns false if it leaves through the detach port; the state then holds
// where and with which velocity.
[[gnu::always_inline]] inline bool step_particle(const StepConstants& c, const Adhesion& adh, FilmState& s,
                                                 double decay, double gain, const Vec3& acc) {
    const FilmMesh& mesh = *c.mesh;
    const Vec3& n = mesh.tri(s.tri).n;

    // Gravity pulling away from the outer side beyond what adhesion holds.
    s.vel -= s.vel.dot(n) * n;  // keep the velocity tangential against rounding
    if (c.gravity.dot(n) > adh.accel) return false;

    s.vel = s.vel * decay + acc * gain;

    auto hold = [&] { return EdgeHold{adh.accel, adh.radius, c.gravity, c.sharp_cos}; };
    return walk(mesh, hold, c.params->max_crossings, c.dt, s) == WalkEnd::Stay;
}

// One particle's film step after film_lanes (lane k): the hold against the
// pull off the face, velocity sharing, the film pressure and the capillary
// pressure, the velocity update (the loop walks, with film_hold). Returns
// false if it leaves through the detach port (s.vel then only made
// tangential, by the loop).
[[gnu::always_inline]] inline bool step_particle_film(const StepConstants& c, const FilmLanes& L, size_t k,
                                                      FilmState& s, uint32_t texel, uint32_t column, uint32_t row) {
    const FilmMesh& mesh = *c.mesh;
    const FilmTriangle& f = mesh.tri(s.tri);
    const Vec3& n = f.n;
    const FilmParams& prm = *c.params;
    const double h = L.h[k], hold = L.hold[k], gn = L.gn[k];
    if (gn > hold) return false;
    // Particles at one place share the film's velocity there: relaxed
    // towards the texel's mean (velocity_sharing.hpp; opt-in).
    if (prm.velocity_sharing) {
        Vec3 mean = c.field->mean_velocity(texel);
        mean -= mean.dot(n) * n;
        double ratio;
        s.vel = share_velocity(s.vel, mean, decay_factors(sharing_rate(-gn, h, prm.kernel_radius) * c.dt, ratio));
    }

    Vec3 acc(L.acc[0][k], L.acc[1][k], L.acc[2][k]);
    // The head's gradient -grad(g_n h) = -g_n grad h - h grad g_n, g_n = -g.n
    // pressing into the face; the second term is the turn of the face
    // under the film (zero on a plane, a level pool's rest on a bowl).
    if (gn < 0)
        acc += gn * c.field->gradient(f, texel, column, row) - L.at[k] * f.gn_gradient;
    // Capillary pressure p = -sigma lap h on the film's free surface pushes
    // it by -grad(p) / rho, the pressure averaged over the field's kernel
    // (CapillaryPressure), sigma held to what the step can follow.
    if (c.capillary) {
        const double sigma =
            std::min(prm.surface_tension, c.capillary->stable_tension(L.at[k], prm.density, c.dt));
        acc += (sigma / prm.density) * c.capillary->push(texel);
    }

    s.vel = s.vel * L.decay[k] + acc * (c.dt * L.ratio[k]);
    return true;
}

// What the walk of lane k needs at convex edges, after film_lanes (made
// only for a move that leaves its triangle).
inline EdgeHold film_hold(const StepConstants& c, const FilmLanes& L, size_t k) {
    const FilmParams& prm = *c.params;
    return EdgeHold{L.hold[k], L.h_hold[k], c.gravity, c.sharp_cos, true,
                    prm.sharp_edge_angle_deg * std::numbers::pi / 180.0, L.capillary[k], prm.edge_radius,
                    c.film_velocity};
}

// The roughness noise at s's point (mesh.point scaled by 1 / roughness.scale).
// On 256-bit lanes the point too, lane 3 the next field's value (unused):
// a + u e1 + v e2 per lane, the same operations as mesh.point's.
template <class V>
[[gnu::always_inline]] inline Vec3 noise_at(const StepConstants& c, const FilmState& s, GradientNoise::Cell& cell) {
#if defined(FOUNTAIN_SURFACE_X86)
    if constexpr (std::is_same_v<V, lanes::Wide>) {
        const FilmTriangle& f = c.mesh->tri(s.tri);
        auto four = [](const Vec3& x) {  // x and the record's next 8 bytes (a, e1, e2, n follow each other)
            V r;
            std::memcpy(&r, x.data(), sizeof r);
            return r;
        };
        return c.noise->eval_lanes((four(f.a) + s.u * four(f.e1) + s.v * four(f.e2)) * c.inv_roughness_scale, cell);
    }
#endif
    return c.noise->eval<V>(c.mesh->point(s.tri, s.u, s.v) * c.inv_roughness_scale, cell);
}

// A particle's start of step, worked out a batch ahead (see step_block).
struct Start {
    FilmState s;
    uint32_t texel = 0;
    uint32_t column = 0, row = 0;  // the texel's place in its triangle
    bool placed = false;  // s is on the mesh (else its mass is bad: the step throws)
    bool held = false;       // film: step_particle_film's result (s then holds the new velocity)
    double h = 0;            // film: the field's h at the start texel (read-only in the pass)
};

// The loop over [begin, end), in batches of kBatch particles: first every
// particle's start state, texel and roughness noise, then what depends on
// them alone for the whole batch (step_lanes.hpp: the report's pulls with
// their divisions, the film's laws), so the batch's chains of dependent
// loads and long latencies overlap instead of stalling the step one
// particle at a time; then the steps in order. The same operations on the
// same values: same bits. Built for each model (kFilm: c.film), so neither
// tests the model in its loops nor carries the other's code.
template <class V, bool kFilm>
[[gnu::always_inline]] inline size_t step_block(const StepConstants& c, const FilmArrays& arrays, size_t begin,
                                                size_t end) {
    // A local copy of the array pointers: through the reference they were
    // loaded again after each byte store (the live-triangle flags), which
    // may alias anything.
    const FilmArrays a = arrays;
    const FilmMesh& mesh = *c.mesh;
    WetMap& wet = *c.wet;
    const TexelLookup texel_of = wet.lookup();  // a local copy: its fields stay in registers
    const uint32_t ntri = mesh.triangle_count();
    const FilmParams& prm = *c.params;
    const bool rough = prm.roughness_amplitude > 0;
    Adhesion adh;
    double adh_mass = -1;  // masses repeat: reuse the cube root
    Adhesion film_adh;     // the same for the film's laws, a batch ahead
    double film_mass = -1;
    uint32_t visible = FTN_NONE;  // the texel last set visible
    size_t left = 0;
    // The previous positions of a whole batch are streamed as one group (the
    // batches are cut at multiples of kBatch for it; the streaming stores
    // need 16-byte alignment, which the host's arrays have, else all are
    // plain stores); a part batch's are plain stores.
    static_assert(kStreamGroup == kBatch);
    const bool aligned = reinterpret_cast<uintptr_t>(a.position_prev) % 16 == 0;
    Start start[kBatch];
    // The texels the prefetch found, by particle index modulo kAhead (it
    // runs kPrefetch particles ahead of the start that reads them), with
    // the cell's column and row for the film (the report needs neither).
    struct Ahead {
        uint32_t texel;
        TexelCell cell;
    };
    constexpr size_t kAhead = 16;
    static_assert(kAhead > kPrefetch && (kAhead & (kAhead - 1)) == 0);
    Ahead ahead[kAhead];
    GradientNoise::Cell cell;  // the last lattice cell the noise was evaluated in
    FilmLanes lanes;        // film: the laws' lanes
    ReportLanes report{};   // report: the pulls' lanes
    double (&noise)[3][kBatch] = kFilm ? lanes.noise : report.noise;  // the roughness noise at the start points
    const double g[3] = {c.gravity.x(), c.gravity.y(), c.gravity.z()};
    // Particles sit on random triangles: fetch a later one's triangle and
    // trail texel early, so the loop is not bound by memory latency. The
    // texel is kept for the particle's start (ahead). In texel order most
    // particles are on the triangle before them: its record is on its way
    // already (first_of_block: there is none before). The block's first
    // kPrefetch are looked at before the loop.
    auto look_ahead = [&](size_t j, bool first_of_block) {
        const uint32_t tri = a.triangle[j];
        if (tri >= ntri) return;
        if (first_of_block || tri != a.triangle[j - 1]) {
            const char* t = reinterpret_cast<const char*>(&mesh.tri(tri));
            static_assert(sizeof(FilmTriangle) == 192 && alignof(FilmTriangle) == 64);
            __builtin_prefetch(t);
            __builtin_prefetch(t + 64);
            __builtin_prefetch(t + 128);
        }
        Ahead& next = ahead[j % kAhead];
        const TexelCell& tc = texel_of.cell(a.uv[2 * j], a.uv[2 * j + 1]);
        const uint32_t k = next.texel = tri * texel_of.per_triangle + tc.offset;
        if constexpr (kFilm) next.cell = tc;
        if constexpr (!kFilm) __builtin_prefetch(&wet.trail()[k]);  // the report's friction (the film has no trail)
        __builtin_prefetch(&wet.texels()[k], 1);
        if constexpr (kFilm) {
            const int64_t* h = c.field->h_at(k);
            __builtin_prefetch(h);
            __builtin_prefetch(h - prm.wet_resolution);
            __builtin_prefetch(h + prm.wet_resolution);
            __builtin_prefetch(c.field->self_at(k));
            if (prm.velocity_sharing) __builtin_prefetch(c.field->deposit_at(k));  // its texel mean
        }
    };
    for (size_t j = begin; j < std::min(end, begin + kPrefetch); ++j) look_ahead(j, j == begin);
    for (size_t first = begin, last; first < end; first = last) {
        last = std::min(end, (first / kBatch + 1) * kBatch);
        for (size_t i = first; i != last; ++i) {
            if (const size_t j = i + kPrefetch; j < end) look_ahead(j, false);
            Start& b = start[i - first];
            b.s = FilmState{a.triangle[i], a.uv[2 * i], a.uv[2 * i + 1], load(a.velocity, i)};
            // Not placed by insert(): put it on the surface (returned by value, so
            // s can stay in registers; a reference would send it through memory).
            // A bad mass throws in the step below, before anything is placed.
            const double m = a.mass[i];
            b.placed = m > 0 && m <= std::numeric_limits<double>::max();  // positive and finite
            if (!b.placed) continue;
            if (b.s.tri < ntri && std::min(b.s.u, b.s.v) >= 0 && b.s.u + b.s.v <= 1) {
                // On the mesh, in its triangle (clamp_uv would change
                // nothing): the texel the prefetch found.
                const Ahead& here = ahead[i % kAhead];
                b.texel = here.texel;
                if constexpr (kFilm) b.column = here.cell.column, b.row = here.cell.row;
            } else {
                if (b.s.tri >= ntri) b.s = snap(*c.search, mesh, load(a.position, i), b.s.vel);
                else clamp_uv(b.s.u, b.s.v);
                if constexpr (kFilm) b.texel = texel_of(b.s.tri, b.s.u, b.s.v, b.column, b.row);
                else b.texel = texel_of(b.s.tri, b.s.u, b.s.v);
            }
            const size_t k = i - first;
            if (rough) {
                const Vec3 q = noise_at<V>(c, b.s, cell);
                for (int j = 0; j < 3; ++j) noise[j][k] = q[j];
            }
            if constexpr (!kFilm) {
                const Vec3& n = mesh.tri(b.s.tri).n;
                for (int j = 0; j < 3; ++j) report.n[j][k] = n[j];
                report.trail[k] = wet.trail_at(b.texel), report.mass[k] = m;
            }
        }
        // The report's pulls and friction factors, after the batch's loads
        // above were issued (lanes of particles not placed or past the end:
        // harmless values).
        if constexpr (!kFilm) {
            rough_turn(report.n, report.noise, prm.roughness_amplitude, rough, g, report.acc);
            report_friction(c, report, last - first);
        }
        // The film's laws up to the velocity update, after the batch's loads
        // above were issued: the inputs, the batch's lanes, then each
        // particle's rest.
        if constexpr (kFilm) {
            for (size_t i = first; i != first + kBatch; ++i) {
                const size_t k = i - first;
                Start& b = start[k];
                if (i >= last || !b.placed) {  // a lane of harmless values
                    lanes.at[k] = 0, lanes.own[k] = lanes.height[k] = 1, lanes.gn[k] = 0;
                    for (int j = 0; j < 3; ++j) lanes.n[j][k] = lanes.noise[j][k] = 0;
                    continue;
                }
                const double m = a.mass[i];
                if (m != film_mass) film_adh = Adhesion::of(m, prm.adhesion, prm.density), film_mass = m;
                const Vec3& n = mesh.tri(b.s.tri).n;
                b.s.vel -= b.s.vel.dot(n) * n;
                lanes.own[k] = film_adh.volume * c.field->self_weight(b.texel);
                lanes.at[k] = b.h = c.field->at(b.texel);
                lanes.height[k] = film_adh.height;
                lanes.gn[k] = c.gravity.dot(n);
                for (int j = 0; j < 3; ++j) lanes.n[j][k] = n[j];
                if (!rough) for (int j = 0; j < 3; ++j) lanes.noise[j][k] = 0.0;
            }
            film_lanes(c, lanes);
            for (size_t i = first; i != last; ++i) {
                Start& b = start[i - first];
                if (b.placed) b.held = step_particle_film(c, lanes, i - first, b.s, b.texel, b.column, b.row);
            }
        }
        const bool streamed = aligned && last - first == kBatch;
        if (streamed) stream_group(a.position, a.position_prev, first);
        for (size_t i = first; i != last; ++i) {
            Start& b = start[i - first];
            if (!streamed) store(a.position_prev, i, load(a.position, i));
            double m = a.mass[i];
            if (!b.placed)
                throw sdk::Error("surface: particle " + std::to_string(a.id ? a.id[i] : i) + " has mass " +
                                 std::to_string(m) + " (must be positive)");
            FilmState s = b.s;
            const uint32_t tri0 = s.tri, texel0 = b.texel;
            bool stays;
            if constexpr (kFilm) {
                auto hold = [&] { return film_hold(c, lanes, i - first); };
                stays = b.held && walk(mesh, hold, prm.max_crossings, c.dt, s) == WalkEnd::Stay;
            } else {
                if (m != adh_mass) adh = Adhesion::of(m, prm.adhesion, prm.density), adh_mass = m;
                const size_t k = i - first;
                stays = step_particle(c, adh, s, report.decay[k], report.gain[k],
                                      Vec3(report.acc[0][k], report.acc[1][k], report.acc[2][k]));
            }
            Vec3 p = mesh.point(s.tri, s.u, s.v);
            store(a.position, i, p);
            store(a.velocity, i, s.vel);
            a.triangle[i] = s.tri;
            a.uv[2 * i] = s.u;
            a.uv[2 * i + 1] = s.v;
            uint32_t here = FTN_NONE;
            // The host zeroed the fates; only those set here are counted.
            if (!stays) a.fate[i] = FTN_FATE_PORT(c.port), ++left;
            else if (!inside(p, c.bounds_min, c.bounds_max)) a.fate[i] = FTN_FATE_CULLED, ++left;
            else here = texel_of(s.tri, s.u, s.v);
            // The visible map is not read during the step and every write
            // stores 1, so it is set here, in any order, and once for a run
            // of particles ending on one texel (in texel order most do).
            if (here != FTN_NONE && here != visible) wet.set_visible(here, s.tri), visible = here;
            if (a.thickness)
                a.thickness[i] = here == FTN_NONE || !kFilm ? 0.0 : here == texel0 ? b.h : c.field->at(here);
            // Moved on: leaves a trail (binary: marked now; flow: summed after
            // the pass). The film model has no trail: its drag is the field's.
            if (a.trail) a.trail[i] = here != texel0 ? texel0 : FTN_NONE;
            else if (here != texel0 && !kFilm) wet.mark_trail(texel0, tri0);
        }
    }
#if defined(FOUNTAIN_SURFACE_X86)
    _mm_sfence();  // the streaming stores are visible before the block counts as done
#endif
    return left;
}

#if defined(FOUNTAIN_SURFACE_X86)
// The noise runs 4 lanes wide where the CPU has AVX2 (same values, bit for
// bit: no FMA, the same operations per lane).
__attribute__((target("avx2"))) size_t step_block_avx2(const StepConstants& c, const FilmArrays& a, size_t begin,
                                                       size_t end) {
    return c.film ? step_block<lanes::Wide, true>(c, a, begin, end) : step_block<lanes::Wide, false>(c, a, begin, end);
}
#endif

size_t step_block_baseline(const StepConstants& c, const FilmArrays& a, size_t begin, size_t end) {
    return c.film ? step_block<lanes::Pair, true>(c, a, begin, end) : step_block<lanes::Pair, false>(c, a, begin, end);
}

}  // namespace

size_t step_particles(const StepConstants& c, const FilmArrays& a, size_t begin, size_t end) {
#if defined(FOUNTAIN_SURFACE_X86)
    static const bool avx2 = __builtin_cpu_supports("avx2");
    if (avx2) return step_block_avx2(c, a, begin, end);
#endif
    return step_block_baseline(c, a, begin, end);
}

FilmState snap(const MeshSearch& search, const FilmMesh& mesh, const Vec3& p, const Vec3& vel) {
    SurfacePoint q = search.nearest(p);
    const Vec3& n = mesh.tri(q.triangle).n;
    return FilmState{q.triangle, q.u, q.v, vel - vel.dot(n) * n};
}

}  // namespace fountain::surface
