#include "spray_step.hpp"

#include "free_flight.hpp"
#include "hot_clones.hpp"
#include "plane_crossing.hpp"

#include <fountain/plugin.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace fountain::spray {

namespace {

// Coulomb friction of a supporting surface: lowers the speed along it by
// up to `dv`; true if that stops it along the surface.
bool slow_tangential(Vec3& v, const Vec3& n, double dv) {
    if (dv <= 0.0) return false;
    const Vec3 vt = v - v.dot(n) * n;
    const double s = vt.norm();
    v -= (s > dv ? dv / s : 1.0) * vt;
    return s <= dv;
}

// Whether the faces of the last m resting hits (triangle, normal facing the
// drop, friction), going back and forth between two or three faces (a
// concave corner: some face met twice), hold a drop at rest against
// gravity g: each presses on it (normal force >= 0) and, along a crease,
// their friction carries gravity's pull along it. slack: the deceleration
// left over (a pit of three faces holds it with no friction: all of g).
bool held_in_corner(const uint32_t* t, const Vec3* n, const double* mu, int m, const Vec3& g, double& slack) {
    int f[3], faces = 0;  // the distinct faces, by their last hit
    bool repeat = false;
    for (int i = m - 1; i >= 0; --i) {
        int j = 0;
        while (j < faces && t[f[j]] != t[i]) ++j;
        if (j < faces) repeat = true;
        else if (faces < 3) f[faces++] = i;
        else return false;
    }
    if (!repeat || faces < 2) return false;
    slack = -1.0;
    if (faces == 3) {
        Eigen::Matrix3d N;
        N << n[f[0]], n[f[1]], n[f[2]];
        if (std::abs(N.determinant()) > 1e-6) {
            const Vec3 lambda = N.inverse() * -g;
            if ((lambda.array() >= 0.0).all()) slack = g.norm();
        }
    }
    for (int a = 0; a < faces; ++a)
        for (int b = a + 1; b < faces; ++b) {
            const Vec3 &na = n[f[a]], &nb = n[f[b]];
            const double c = na.dot(nb), det = 1.0 - c * c;
            if (!(det > 1e-6)) continue;  // (nearly) one plane
            const double ba = -g.dot(na), bb = -g.dot(nb);
            const double la = (ba - c * bb) / det, lb = (bb - c * ba) / det;
            if (la < 0.0 || lb < 0.0) continue;
            const double along = std::abs(g.dot(na.cross(nb).normalized()));
            slack = std::max(slack, mu[f[a]] * la + mu[f[b]] * lb - along);
        }
    return slack >= 0.0;
}

bool outside(const Vec3& x, const StepParams& sp) {
    return (x.array() < sp.bounds_min.array()).any() || (x.array() > sp.bounds_max.array()).any();
}

}  // namespace

FOUNTAIN_SPRAY_HOT bool Stepper::on_face(uint32_t c, const Vec3& x) const {
    return above_face(c, x) && colliders_.regions().over(c & kContactTriangle, x);
}

FOUNTAIN_SPRAY_HOT bool Stepper::supported_step(Vec3& x, Vec3& v, double dt, const Vec3& g, uint32_t& c) const {
    if (at_rest(c, x, v)) return true;
    c &= ~kAsleep;
    const ContactRegions& r = colliders_.regions();
    const uint32_t t = c & kContactTriangle;
    const Vec3 n = (c & kBackSide ? -1.0 : 1.0) * r.normal(t);
    const double gn = g.dot(n);
    if (!(gn < 0.0) || !on_face(c, x)) return false;
    // Along the plane, up to rounding; a velocity into or off the face (a
    // kick) is a collision or a flight: the full path.
    const double vn = v.dot(n), speed = v.norm();
    if (std::abs(vn) > 1e-12 * speed) return false;
    const Vec3 vt = v - vn * n, gt = g - gn * n;
    const double k = colliders_.material(r.collider_of(t)).friction * -gn;  // Coulomb deceleration, m/s^2
    const double G = gt.norm();
    // Kinetic friction opposes the velocity at the step's start (exact when
    // gravity's pull along the face is parallel to it, as for a drop that
    // slides straight down or starts from rest); the drop stops where that
    // would reverse it and static friction holds it if it can (G <= k).
    // `stop` is where it stops (x if it does not); `bend` bounds how far the
    // curved path strays from its chords.
    Vec3 x1, v1, stop = x;
    double bend = 0.0;
    const double s = vt.norm();
    if (s == 0.0) {
        if (G <= k) {  // at rest, and static friction holds it: nothing changes
            v.setZero();
            c |= kAsleep;
            return true;
        }
        const Vec3 a = gt * (1.0 - k / G);  // from rest: straight down the face
        x1 = x + a * (0.5 * dt * dt);
        v1 = a * dt;
    } else {
        const Vec3 a = gt - (k / s) * vt;
        const double au = a.dot(vt) / s;
        if (au < 0.0 && s + au * dt <= 0.0) {
            const double ts = -s / au;  // stops within the step
            stop = x + vt * ts + a * (0.5 * ts * ts);
            bend = a.norm() * ts * ts / 8.0;
            const double rest = dt - ts;
            if (G <= k) {
                x1 = stop;
                v1.setZero();
            } else {
                const Vec3 a2 = gt * (1.0 - k / G);
                x1 = stop + a2 * (0.5 * rest * rest);
                v1 = a2 * rest;
            }
        } else {
            x1 = x + vt * dt + a * (0.5 * dt * dt);
            v1 = vt + a * dt;
            bend = a.norm() * dt * dt / 8.0;
        }
    }
    // The path lies on the plane (offset above it, as at the start); if it
    // stays inside t's inner region, where only t can be hit, and above its
    // plane, nothing is hit: the cast would find nothing either.
    if (!r.deep_inside_inner(t, x, bend) || !r.deep_inside_inner(t, stop, bend) ||
        !r.deep_inside_inner(t, x1, 0.0) || !on_face(c, x1))
        return false;
    x = x1;
    v = v1;
    if (G <= k && v1 == Vec3::Zero()) c |= kAsleep;  // stopped, and held
    return true;
}

FOUNTAIN_SPRAY_HOT uint32_t Stepper::advance(Vec3& x, Vec3& v, double dt, const Vec3& g, const Drag& drag, const Vec3& wind,
                          size_t& casts, size_t& hits, bool broad_phase_passed, uint32_t* contact,
                          size_t* contact_queries, size_t* supported, const Hit* first) const {
    // A drop resting on a face (without drag) stays on it while the face
    // can tell its step; else it loses the support and takes the full path.
    const bool drag_free = drag.linear == 0.0 && drag.quadratic == 0.0;
    if (contact && is_supported(*contact)) {
        if (p_.keep_contact && drag_free && supported_step(x, v, dt, g, *contact)) {
            if (supported) ++*supported;
            return FTN_FATE_STAY;
        }
        *contact &= kContactTriangle;
    }
    // The run of resting hits in a row this step (the last kRun): a drop
    // going back and forth between faces is in a concave corner.
    constexpr int kRun = 4;
    uint32_t run_t[kRun];
    Vec3 run_n[kRun];
    double run_mu[kRun];
    int run = 0;
    // At the step's end: a drop left resting on its last hit's face keeps
    // it as support; one held there at rest (stopped, and that face's or
    // the corner's friction holds it) sleeps.
    auto settle = [&](bool stopped, const Vec3& support, double decel) {
        if (!contact || !p_.keep_contact || !drag_free || support == Vec3::Zero() || *contact == kNoContact) return;
        const uint32_t t = *contact;
        uint32_t w = t | kSupported | (support.dot(colliders_.regions().normal(t)) < 0.0 ? kBackSide : 0u);
        const double gn = g.dot(support);
        double slack = 0.0;
        if (stopped && gn < 0.0 && (g - gn * support).norm() <= decel) {
            w |= kAsleep;
        } else if (held_in_corner(run_t, run_n, run_mu, std::min(run, kRun), g, slack) && v.norm() <= slack * dt) {
            w |= kAsleep;  // its speed is less than the corner's friction takes away in a step
        }
        if (w & kAsleep) v.setZero();
        // Asleep only just above its face (where at_rest holds): a drop the
        // next step skips as unmoved has passed that test once. Off it, the
        // next step wakes it either way (supported_step finds it off its face).
        if ((w & kAsleep) && !above_face(w, x)) w &= ~kAsleep;
        *contact = w;
    };
    double T = dt;            // time left in this step
    Vec3 g_eff = g;           // gravity less the part a supporting surface carries
    Vec3 support_n = Vec3::Zero();
    double support_decel = 0.0;  // friction deceleration of that support, m/s^2
    uint32_t last = kNoContact;  // the triangle of this step's last hit
    for (int bounce = 0;; ++bounce) {
        const Flight flight(x, v, g_eff, drag, wind);
        const Vec3 x1 = flight.position(T);
        Hit hit;
        // The contact cache first: the cast's answer where it can tell (for
        // the first span the caller may have asked it already).
        ContactQuery q = ContactQuery::Unknown;
        if (bounce == 0 && first) {
            hit = *first;
            q = ContactQuery::Hit;
        } else if (p_.contact_cache && ((contact && *contact != kNoContact) || last != kNoContact)) {
            // After a hit, the rest of the step starts on that face: its
            // region answers (even for a bounce too high to remember it).
            q = colliders_.contact_hit(contact && *contact != kNoContact ? *contact : last, x, x1, hit);
            if (q != ContactQuery::Unknown && contact_queries) ++*contact_queries;
        }
        const bool found = q == ContactQuery::Unknown
                               ? colliders_.near_bounds(x, x1) &&
                                     colliders_.first_hit(x, x1, hit, &casts, broad_phase_passed && bounce == 0)
                               : q == ContactQuery::Hit;
        if (!found) {
            // A step without a hit keeps the contact while the region
            // answered it (a hop over the face); one the region could not
            // tell (the drop left it) forgets it: the broad phase rejects
            // flights away from the face more cheaply.
            if (contact && bounce == 0 && q == ContactQuery::Unknown) *contact = kNoContact;
            x = x1;
            v = flight.velocity(T);
            settle(slow_tangential(v, support_n, support_decel * T), support_n, support_decel);
            return FTN_FATE_STAY;
        }
        ++hits;
        const Vec3& n = hit.normal;
        const Vec3 seg = x1 - x;
        const Vec3 p_hit = x + hit.fraction * seg;
        // The new position stays on the part of the segment already tested
        // (so it cannot have crossed anything), surface_offset off the plane.
        const double approach = -seg.dot(n);  // normal distance covered per unit fraction
        const double safe = approach > 0.0 ? std::max(hit.fraction - p_.surface_offset / approach, 0.0) : 0.0;
        const double guess = quadratic_guess(n.dot(x - p_hit), n.dot(v), n.dot(g_eff), T, hit.fraction * T);
        const double t_hit = crossing_time(flight, n, p_hit, T, guess);
        Vec3 vh = flight.velocity(t_hit);
        slow_tangential(vh, support_n, support_decel * t_hit);
        x += safe * seg;
        T -= t_hit;

        const Material& mat = colliders_.material(hit.collider);
        if (mat.sink) {
            v = vh;
            return FTN_FATE_DRAINED;
        }
        // Bounce: restitution on the normal speed; Coulomb friction limited
        // by the normal impulse. If gravity would bring the particle back
        // within the step anyway, it rests: the surface carries gravity's
        // normal part for the rest of the step (and friction acts on it).
        const double vn = std::min(vh.dot(n), 0.0);
        Vec3 vt = vh - vh.dot(n) * n;
        const double gn = g.dot(n);
        double vn_out = -mat.restitution * vn;
        const bool resting = gn < 0.0 && vn_out < -gn * T;
        if (resting) vn_out = 0.0;
        const double impulse = vn_out - vn;
        const double st = vt.norm();
        if (st > 0.0) vt *= std::max(st - mat.friction * impulse, 0.0) / st;
        v = vn_out * n + vt;
        // Remembered if the drop stays in touch (leaves no faster than
        // gravity's speed over a step), or hops off the face and back within
        // its region (its flight and landing are answered there without a
        // cast); one bouncing farther flies past the broad phase more
        // cheaply than through the region's tests.
        last = colliders_.contact_of(hit);
        if (contact) {
            const uint32_t t = last;
            bool near = vn_out <= g.norm() * dt;
            if (!near && gn < 0.0) {
                // The hop's time back to the plane, its height, its reach
                // along the plane (gravity's pull along it included).
                const double hop = 2.0 * vn_out / -gn;
                near = colliders_.regions().holds(t, x, 0.25 * vn_out * hop,
                                                  vt.norm() * hop + 0.5 * (g - gn * n).norm() * hop * hop);
            }
            *contact = near ? t : kNoContact;
        }
        if (resting) {
            g_eff = g - gn * n;
            support_n = n;
            support_decel = mat.friction * -gn;
            if (run == kRun) std::copy(run_t + 1, run_t + kRun, run_t), std::copy(run_n + 1, run_n + kRun, run_n),
                             std::copy(run_mu + 1, run_mu + kRun, run_mu), --run;
            run_t[run] = colliders_.contact_of(hit), run_n[run] = n, run_mu[run] = mat.friction, ++run;
        } else {
            g_eff = g;
            support_n.setZero();
            support_decel = 0.0;
            run = 0;
        }
        if (bounce + 1 >= p_.max_bounces || T <= 0.0) {  // waits here until next step
            settle(false, support_n, support_decel);
            return FTN_FATE_STAY;
        }
    }
}

FOUNTAIN_SPRAY_HOT void Stepper::step_one(const StepParams& sp, const ParticleArrays& a, size_t i, Counts& c, bool broad_phase_passed,
                       const Hit* first) const {
    double* xp = a.position + 3 * i;
    double* vp = a.velocity + 3 * i;
    Vec3 x(xp[0], xp[1], xp[2]), v(vp[0], vp[1], vp[2]);
    a.position_prev[3 * i] = x[0];
    a.position_prev[3 * i + 1] = x[1];
    a.position_prev[3 * i + 2] = x[2];
    // NaN and inf survive the sum; one test covers all seven values.
    if (!std::isfinite(x.sum() + v.sum() + a.mass[i])) {
        c.bad = std::min(c.bad, i);
        return;
    }
    Drag drag = p_.drag;
    Vec3 wind = Vec3::Zero();
    if (drag.linear != 0.0 || drag.quadratic != 0.0) {
        double s = a.drag_scale ? a.drag_scale[i] : 1.0;
        if (a.breakup_age && a.age[i] < a.breakup_age[i]) s = 0.0;  // still a coherent column
        drag.linear *= s;
        drag.quadratic *= s;
        if (sp.wind && s != 0.0) ftn_wind_at(sp.wind, x.data(), sp.time, wind.data());
    }
    uint32_t fate = advance(x, v, sp.dt, sp.gravity, drag, wind, c.casts, c.hits, broad_phase_passed,
                            contact_slot(a, i), &c.contact_queries, &c.supported, first);
    a.age[i] += sp.dt;
    if (fate == FTN_FATE_DRAINED) {
        ++c.drained;
    } else if (outside(x, sp)) {
        fate = FTN_FATE_CULLED;
        ++c.bounds;
    } else if (sp.max_age > 0.0 && a.age[i] > sp.max_age) {
        fate = FTN_FATE_CULLED;
        ++c.age;
    }
    if (fate != FTN_FATE_STAY) a.fate[i] = fate;
    xp[0] = x[0], xp[1] = x[1], xp[2] = x[2];
    vp[0] = v[0], vp[1] = v[1], vp[2] = v[2];
}

FOUNTAIN_SPRAY_HOT void Stepper::step_range(const StepParams& sp, const ParticleArrays& a, const FreeFlight* fly, size_t begin,
                         size_t end, Counts& c) const {
    size_t i = begin;
    const bool skip_asleep = a.contact && p_.keep_contact && !sp.particles_edited;
    // Chunks through the vectorised flight (without drag); the particles it
    // flags take the full path, except those only near the colliders'
    // bounds that their contact region or the broad phase clears: their
    // flight stands.
    while (fly && i + 4 <= end) {
        const size_t n = std::min(FreeFlight::kChunk, (end - i) / 4 * 4);
        double v_old[3 * FreeFlight::kChunk];
        uint8_t flag[FreeFlight::kChunk / 4], still[FreeFlight::kChunk / 4], kept[FreeFlight::kChunk / 4];
        // The unmoved asleep drops (see asleep()) are kept where they are by
        // the flight itself, which leaves them unwritten.
        fly->fly(n, a.position + 3 * i, a.velocity + 3 * i, a.position_prev + 3 * i, v_old, a.mass + i, flag,
                 still, skip_asleep ? a.contact + i : nullptr, kept);
        for (size_t p = 0; p < n; ++p) {
            const size_t k = i + p;
            // (The number of bits in the four: popcount is a library call
            // on x86-64's baseline.)
            if (p % 4 == 0 && skip_asleep) c.supported += size_t(0x4332322132212110ull >> 4 * kept[p / 4] & 0xFu);
            // The other unmoved asleep drops of these four (near the
            // colliders, inside the scene bounds; unmoved but not to the bit,
            // as -0 for 0) stay where they are too: their flight is undone,
            // as at_rest would have it. Drops in flight have moved: their
            // contact words are not read here.
            unsigned rest = p % 4 == 0 ? unsigned(still[p / 4] & flag[p / 4] & ~(flag[p / 4] >> 4)) & 0xFu : 0u;
            if (rest && skip_asleep) {
                rest &= unsigned(asleep(a.contact[k])) | unsigned(asleep(a.contact[k + 1])) << 1 |
                        unsigned(asleep(a.contact[k + 2])) << 2 | unsigned(asleep(a.contact[k + 3])) << 3;
                flag[p / 4] &= uint8_t(~rest);
                for (; rest; rest &= rest - 1) {
                    const size_t r = k + size_t(__builtin_ctz(rest));
                    for (int d = 0; d < 3; ++d) {
                        a.position[3 * r + d] = a.position_prev[3 * r + d];
                        a.velocity[3 * r + d] = 0.0;
                    }
                    ++c.supported;
                }
            }
            if (p % 4 == 0 && flag[p / 4] == 0 && !(sp.max_age > 0.0)) {  // four in free flight (or at rest)
                for (size_t q = 0; q < 4; ++q) a.age[k + q] += sp.dt;
                p += 3;
                continue;
            }
            const unsigned f = flag[p / 4] >> (p % 4);  // bit 0: near; bit 4: outside or not finite
            bool passed = false;                         // through the broad phase
            bool full = (f & 0x10u) != 0;
            Hit hit;  // the first hit, when the contact cache has found it
            bool known = false;
            if ((f & 0x11u) == 1u) {
                const double *x0 = a.position_prev + 3 * k, *x1 = a.position + 3 * k;
                const Vec3 a0(x0[0], x0[1], x0[2]), a1(x1[0], x1[1], x1[2]);
                const uint32_t contact = a.contact ? a.contact[k] : kNoContact;
                if (is_supported(contact)) {
                    // At rest on its face: nothing changes but its age.
                    const double* v0 = v_old + 3 * p;
                    if (p_.keep_contact && at_rest(contact, a0, Vec3(v0[0], v0[1], v0[2]))) {
                        for (int d = 0; d < 3; ++d) {
                            a.position[3 * k + d] = x0[d];
                            a.velocity[3 * k + d] = 0.0;
                        }
                        ++c.supported;
                    } else {
                        full = true;  // sliding on it: the full path starts with its support
                    }
                } else {
                    // Its contact region first: a miss lets the flight stand
                    // (a hop over the face), a hit goes on to the full path.
                    const ContactQuery q = contact != kNoContact && p_.contact_cache
                                               ? colliders_.contact_hit(contact, a0, a1, hit)
                                               : ContactQuery::Unknown;
                    if (q != ContactQuery::Unknown) {
                        ++c.contact_queries;
                        full = known = q == ContactQuery::Hit;
                    } else {
                        // The region cannot tell (or there is none): the
                        // drop left it and forgets it, the broad phase asks
                        // (with the cache, the grid's lists answer where
                        // they can tell: a miss lets the flight stand, a hit
                        // goes on to the full path with it).
                        if (contact != kNoContact) a.contact[k] = kNoContact;
                        if (p_.contact_cache) {
                            const ContactQuery g = colliders_.grid_hit(a0, a1, hit, &c.grid_queries);
                            full = g != ContactQuery::Miss;
                            known = g == ContactQuery::Hit;
                            passed = g == ContactQuery::Unknown;
                        } else {
                            full = passed = colliders_.may_hit(a0, a1);
                        }
                    }
                }
            }
            if (full) {
                for (int d = 0; d < 3; ++d) {
                    a.position[3 * k + d] = a.position_prev[3 * k + d];
                    a.velocity[3 * k + d] = v_old[3 * p + d];
                }
                step_one(sp, a, k, c, passed, known ? &hit : nullptr);
                continue;
            }
            a.age[k] += sp.dt;
            if (sp.max_age > 0.0 && a.age[k] > sp.max_age) {
                a.fate[k] = FTN_FATE_CULLED;
                ++c.age;
            }
        }
        i += n;
    }
    for (; i < end; ++i) step_one(sp, a, i, c);
}

StepTally Stepper::step(const StepParams& sp, const ParticleArrays& a) const {
    std::atomic<size_t> drained{0}, culled_bounds{0}, culled_age{0}, casts{0}, hits{0}, contact_queries{0},
        supported{0}, grid_queries{0}, first_bad{StepTally::none};
    const bool drag = p_.drag.linear != 0.0 || p_.drag.quadratic != 0.0;
    const FreeFlight fly(sp.gravity, sp.dt, colliders_.lo(), colliders_.hi(), sp.bounds_min, sp.bounds_max,
                         FreeFlight::Kernel::Widest, kSupported | kAsleep);
    // Blocks of equal size, two per thread (at least 1024 particles): a
    // short step is not left waiting for one thread's odd remainder. The
    // split does not change any result (particles are independent).
    const size_t threads = size_t(std::max(tbb::this_task_arena::max_concurrency(), 1));
    const size_t grain = std::max<size_t>(1024, (a.count + 2 * threads - 1) / (2 * threads));
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, a.count, grain),
        [&](const tbb::blocked_range<size_t>& r) {
            Counts c;
            step_range(sp, a, drag ? nullptr : &fly, r.begin(), r.end(), c);
            drained += c.drained;
            culled_bounds += c.bounds;
            culled_age += c.age;
            casts += c.casts;
            hits += c.hits;
            contact_queries += c.contact_queries;
            supported += c.supported;
            grid_queries += c.grid_queries;
            size_t cur = first_bad.load();
            while (c.bad < cur && !first_bad.compare_exchange_weak(cur, c.bad)) {
            }
        },
        tbb::simple_partitioner());
    StepTally t;
    t.drained = drained;
    t.culled_bounds = culled_bounds;
    t.culled_age = culled_age;
    t.casts = casts;
    t.hits = hits;
    t.contact_queries = contact_queries;
    t.supported = supported;
    t.grid_queries = grid_queries;
    t.first_bad = first_bad;
    return t;
}

}  // namespace fountain::spray
