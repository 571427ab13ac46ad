// Roughness: a smooth, deterministic 3D vector noise. Improved
// Perlin gradient noise (Perlin 2002: quintic fade, 16 edge gradients), with
// three components that share the lattice hash but pick their own gradient,
// so one evaluation costs little more than a scalar one. The permutation
// comes from the counter RNG, so a seed gives the same field everywhere.
//
// Evaluated once per particle and step, so it is inline: the corner hashes
// index a table that holds, per hash, the three components' gradients
// directly (built from the permutation once), laid out so the three
// components are computed and interpolated together as lanes of one
// vector. Same values, bit for bit, as the per-component scalar form, and
// the same on every lane type (each lane is the same IEEE operations).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>

#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_NOISE_X86 1
#include <immintrin.h>
#endif

namespace fountain::surface {

namespace lanes {

// Four doubles in one AVX register: for code compiled with target("avx2").
// (On a narrower target GCC lowers it badly: use Pair there.)
typedef double Wide __attribute__((vector_size(32)));

// The same four lanes as two SSE2 registers: any x86-64.
typedef double Half __attribute__((vector_size(16)));
struct Pair {
    Half lo, hi;
    friend Pair operator+(Pair a, Pair b) { return {a.lo + b.lo, a.hi + b.hi}; }
    friend Pair operator-(Pair a, Pair b) { return {a.lo - b.lo, a.hi - b.hi}; }
    friend Pair operator*(Pair a, double t) { return {a.lo * t, a.hi * t}; }
    friend Pair operator*(double t, Pair a) { return {t * a.lo, t * a.hi}; }
    friend Pair operator*(Pair a, Pair b) { return {a.lo * b.lo, a.hi * b.hi}; }
    friend Pair operator+(Pair a, double t) { return {a.lo + t, a.hi + t}; }
    friend Pair operator-(Pair a, double t) { return {a.lo - t, a.hi - t}; }
    double operator[](int k) const { return k < 2 ? lo[k] : hi[k - 2]; }
};

}  // namespace lanes

class GradientNoise {
public:
    explicit GradientNoise(uint64_t seed);
    // Each component roughly in [-1, 1]; zero at lattice points; continuous
    // with continuous first derivatives. Works on any target.
    Eigen::Vector3d operator()(const Eigen::Vector3d& q) const { return eval<lanes::Pair>(q); }

    // The rows of the 8 corners of one lattice cell: consecutive points
    // (particles kept in texel order) mostly fall in the same cell, whose
    // corner hashes then need not be looked up again (the same rows, the
    // same values).
    struct Cell {
        // The key, one for both forms: the cell's floors (x, y, z, z); NaN:
        // none yet (equal floors give equal X, Y, Z; unequal ones may too,
        // and then look up the same rows again).
        alignas(32) double floors[4] = {NAN, NAN, NAN, NAN};
        const std::array<std::array<double, 4>, 3>* rows[8];
    };

    // The same values computed on lane type V (lanes::Wide only inside
    // target("avx2") code).
    template <class V>
    [[gnu::always_inline]] Eigen::Vector3d eval(const Eigen::Vector3d& q) const {
        Cell cell;
        return eval<V>(q, cell);
    }
    // The same with `cell` the rows of the last cell seen (updated here).
    template <class V>
    [[gnu::always_inline]] Eigen::Vector3d eval(const Eigen::Vector3d& q, Cell& cell) const {
#if defined(FOUNTAIN_NOISE_X86)
        if constexpr (std::is_same_v<V, lanes::Wide>) return eval_lanes(lanes::Wide{q.x(), q.y(), q.z(), q.z()}, cell);
#endif
        double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
        const uint32_t X = uint32_t(int64_t(fx) & 255), Y = uint32_t(int64_t(fy) & 255), Z = uint32_t(int64_t(fz) & 255);
        double x = q.x() - fx, y = q.y() - fy, z = q.z() - fz;
        // The three fades as lanes (the same operations each); lane 3 any
        // value (a zero there made GCC emit a VEX vmovq that valgrind
        // cannot decode, which would stop profiling with callgrind).
        V t;
        if constexpr (std::is_same_v<V, lanes::Pair>) t = V{{x, y}, {z, z}};
        else t = V{x, y, z, z};
        const V f = fade(t);
        const double u = f[0], v = f[1], w = f[2];

        if (fx != cell.floors[0] || fy != cell.floors[1] || fz != cell.floors[2]) {
            corner_rows(X, Y, Z, cell);
            cell.floors[0] = fx, cell.floors[1] = fy, cell.floors[2] = cell.floors[3] = fz;
        }

        // Per corner, the three components' gradients dotted with the corner
        // offset, one component per lane: the rows hold +-1 and 0, so every
        // product is exact and the sum equals that of the two nonzero terms.
        const double x1 = x - 1, y1 = y - 1, z1 = z - 1;
        V g[8];
        for (int k = 0; k < 8; ++k) {
            const auto& r = *cell.rows[k];
            g[k] = load<V>(r[0]) * (k & 1 ? x1 : x) + load<V>(r[1]) * (k & 2 ? y1 : y) + load<V>(r[2]) * (k & 4 ? z1 : z);
        }
        const V n = lerp(w, lerp(v, lerp(u, g[0], g[1]), lerp(u, g[2], g[3])),
                         lerp(v, lerp(u, g[4], g[5]), lerp(u, g[6], g[7])));
        return Eigen::Vector3d(n[0], n[1], n[2]);
    }

#if defined(FOUNTAIN_NOISE_X86)
    // The same values at (p[0], p[1], p[2]) on 256-bit lanes (only inside
    // target("avx2") code; lane 3 any value): the floors, the offsets and
    // the cell's test as lane operations, the corner offsets as broadcast
    // lanes. The same IEEE operations on each value as eval's.
    template <class V = lanes::Wide>  // a template: compiled only where inlined (avx2 code)
    [[gnu::always_inline]] Eigen::Vector3d eval_lanes(V p, Cell& cell) const {
        static_assert(std::is_same_v<V, lanes::Wide>);
        typedef long long Index __attribute__((vector_size(32)));
        p = __builtin_shuffle(p, Index{0, 1, 2, 2});  // lane 3 z, as eval's
        // GCC's builtins, not the intrinsics: those carry target("avx"),
        // which a function compiled for the default target may not inline.
        const V fl = __builtin_ia32_roundpd256(p, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);  // floor
        const V t = p - fl;  // x, y, z, z
        const V f = fade(t);
        const double u = f[0], v = f[1], w = f[2];
        V& floors = *reinterpret_cast<V*>(cell.floors);
        if (__builtin_ia32_movmskpd256(__builtin_ia32_cmppd256(fl, floors, _CMP_NEQ_UQ)) != 0) {
            const uint32_t X = uint32_t(int64_t(fl[0]) & 255), Y = uint32_t(int64_t(fl[1]) & 255),
                           Z = uint32_t(int64_t(fl[2]) & 255);
            corner_rows(X, Y, Z, cell);
            floors = fl;
        }
        const V t1 = t - 1.0;
        const V x[2] = {__builtin_shuffle(t, Index{0, 0, 0, 0}), __builtin_shuffle(t1, Index{0, 0, 0, 0})};
        const V y[2] = {__builtin_shuffle(t, Index{1, 1, 1, 1}), __builtin_shuffle(t1, Index{1, 1, 1, 1})};
        const V z[2] = {__builtin_shuffle(t, Index{2, 2, 2, 2}), __builtin_shuffle(t1, Index{2, 2, 2, 2})};
        V g[8];
        for (int k = 0; k < 8; ++k) {
            const auto& r = *cell.rows[k];
            g[k] = load<V>(r[0]) * x[k & 1] + load<V>(r[1]) * y[(k >> 1) & 1] + load<V>(r[2]) * z[k >> 2];
        }
        const V n = lerp(w, lerp(v, lerp(u, g[0], g[1]), lerp(u, g[2], g[3])),
                         lerp(v, lerp(u, g[4], g[5]), lerp(u, g[6], g[7])));
        return Eigen::Vector3d(n[0], n[1], n[2]);
    }
#endif

private:
    // The rows of the 8 corners of lattice cell (X, Y, Z) into `cell`.
    [[gnu::always_inline]] void corner_rows(uint32_t X, uint32_t Y, uint32_t Z, Cell& cell) const {
        const uint8_t* P = perm_.data();
        // Hash of the 8 cell corners, corner bit order (dx, dy, dz).
        int A = P[X] + Y, AA = P[A] + Z, AB = P[A + 1] + Z;
        int B = P[X + 1] + Y, BA = P[B] + Z, BB = P[B + 1] + Z;
        const int h[8] = {P[AA], P[BA], P[AB], P[BB], P[AA + 1], P[BA + 1], P[AB + 1], P[BB + 1]};
        for (int k = 0; k < 8; ++k) cell.rows[k] = &rows_[h[k]];
    }
    template <class V>
    [[gnu::always_inline]] static V fade(V t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
    // Both lane types hold four doubles in memory order (a direct vector
    // load: a copy through memory would stall on store forwarding).
    template <class V>
    [[gnu::always_inline]] static V load(const std::array<double, 4>& row) {
        return *reinterpret_cast<const V*>(row.data());
    }
    template <class V>
    [[gnu::always_inline]] static V lerp(double t, V a, V b) { return a + t * (b - a); }

    std::array<uint8_t, 512> perm_;
    // Per corner hash, for the axes x, y, z: that entry of the gradients of
    // components 0, 1, 2 (lane 3 zero). 32-byte aligned rows for wide loads.
    alignas(32) std::array<std::array<std::array<double, 4>, 3>, 256> rows_;
};

}  // namespace fountain::surface
