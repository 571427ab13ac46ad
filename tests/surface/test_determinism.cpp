// Same inputs and seed give bit-identical results on 1 and 2 threads.
#include "film_setup.hpp"
#include "geometry/primitives.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>
#include <string>
#include <tbb/global_control.h>

using namespace fountain;
using namespace fountain::surface::testing;

namespace {

std::vector<double> run(int threads, const char* model) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    FilmSetup host;
    const bool separation = std::string(model) == "film_separation";  // the film model, edges on the film's velocity
    host.set("model", separation ? "film" : model);
    if (separation) host.set("film_separation", true);
    host.add_geometry("sphere", geometry::make_icosphere(1.0, 3));
    host.set("roughness.amplitude", 0.5);
    host.set("adhesion", 20.0);  // some detach, some fly off
    Film film(host, 1e-3, Eigen::Vector3d(0, 0, -9.81), 11);
    for (int i = 0; i < 10000; ++i)
        film.emit(Eigen::Vector3d(ftn_random_normal(2, 0, i, 0, 0), ftn_random_normal(2, 0, i, 0, 2),
                                  ftn_random_normal(2, 0, i, 0, 4)),
                  Eigen::Vector3d(ftn_random_normal(2, 1, i, 0, 0), ftn_random_normal(2, 1, i, 0, 2), 0), 1e-5);
    for (int n = 0; n < 100; ++n) film.step();
    std::vector<double> out;
    for (size_t i = 0; i < film.count(); ++i) {
        Eigen::Vector3d p = film.position(i), v = film.velocity(i);
        out.insert(out.end(), {p.x(), p.y(), p.z(), v.x(), v.y(), v.z(), double(film.triangle(i)), film.thickness(i)});
    }
    for (const Left& l : film.left()) out.insert(out.end(), {double(l.id), double(l.fate), l.position.x()});
    const auto& w = film.module().wet_map().texels();
    out.insert(out.end(), w.begin(), w.end());
    if (std::string(model) != "report") {  // the film's thickness field
        const auto& h = film.module().field().thickness();
        out.insert(out.end(), h.begin(), h.end());
    }
    return out;
}

TEST(Determinism, OneAndTwoThreadsAgreeBitForBit) {
    for (const char* model : {"report", "film", "film_separation"}) {
        std::vector<double> a = run(1, model), b = run(2, model);
        ASSERT_EQ(a.size(), b.size()) << model;
        EXPECT_TRUE(a == b) << model;
    }
}

// The step streams the previous positions in whole groups of particles
// (plain stores at a range's ends): every particle's previous position is
// its position before the step, for a count and ranges that are no
// multiple of the group, on 2 threads.
TEST(Determinism, PreviousPositionIsThePositionBeforeTheStep) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    for (const char* model : {"report", "film"}) {
        FilmSetup host;
        host.set("model", model);
        host.add_geometry("sphere", geometry::make_icosphere(1.0, 3));
        host.set("roughness.amplitude", 0.5);
        host.set("adhesion", 1e5);  // all stay: the indices do not move
        Film film(host, 1e-3, Eigen::Vector3d(0, 0, -9.81), 11);
        const size_t count = 10003;
        for (size_t i = 0; i < count; ++i)
            film.emit(Eigen::Vector3d(ftn_random_normal(3, 0, i, 0, 0), ftn_random_normal(3, 0, i, 0, 2),
                                      ftn_random_normal(3, 0, i, 0, 4)),
                      Eigen::Vector3d(ftn_random_normal(3, 1, i, 0, 0), ftn_random_normal(3, 1, i, 0, 2), 0), 1e-5);
        for (int n = 0; n < 3; ++n) {
            std::vector<Eigen::Vector3d> before(count);
            for (size_t i = 0; i < count; ++i) before[i] = film.position(i);
            film.step();
            ASSERT_EQ(film.count(), count) << model;
            size_t moved = 0, wrong = 0;
            for (size_t i = 0; i < count; ++i) {
                wrong += film.position_prev(i) != before[i];
                moved += film.position(i) != before[i];
            }
            EXPECT_EQ(wrong, 0u) << model << ", step " << n;
            EXPECT_GT(moved, count / 2) << model << ", step " << n;
        }
    }
}

}  // namespace
