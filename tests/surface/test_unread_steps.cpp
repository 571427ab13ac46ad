// Steps the host says nobody reads after (FTN_STEP_UNREAD: an output
// frame's steps before its last) leave the film deposit's momenta out. The
// particles and the thickness field come out the same to the bit, and the
// film velocity handed out after a read step is the same as when every
// step is read; after an unread step it is not handed out at all.
#include "film_setup.hpp"
#include "geometry/primitives.hpp"

#include <fountain/ext/film.h>
#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

using namespace fountain;
using namespace fountain::surface::testing;

namespace {

constexpr double kDt = 1.0 / 240;  // 10 steps in each of the default 24 frames a second

std::unique_ptr<Film> make_film(bool sharing) {
    FilmSetup host;
    host.set("model", "film");
    host.set("velocity_sharing", sharing);
    host.set("roughness.amplitude", 0.5);
    host.set("adhesion", 1e5);  // all stay: the indices do not move
    host.add_geometry("sphere", geometry::make_icosphere(1.0, 3));
    auto film = std::make_unique<Film>(host, kDt, Eigen::Vector3d(0, 0, -9.81), 5);
    for (int i = 0; i < 4000; ++i)
        film->emit(Eigen::Vector3d(ftn_random_normal(6, 0, i, 0, 0), ftn_random_normal(6, 0, i, 0, 2),
                                   ftn_random_normal(6, 0, i, 0, 4)),
                   Eigen::Vector3d(ftn_random_normal(6, 1, i, 0, 0), ftn_random_normal(6, 1, i, 0, 2), 0), 1e-5);
    return film;
}

ftn_film_field film_field(Film& film) {
    auto* api = static_cast<const ftn_film_api*>(film.module().capability(FTN_CAP_FILM));
    ftn_film_field f{};
    f.struct_size = sizeof f;
    EXPECT_EQ(api->get(&film.module(), &f), FTN_OK);
    return f;
}

// Everything the steps use and hand out but the velocity, as bits.
std::vector<double> state(Film& film) {
    std::vector<double> out;
    for (size_t i = 0; i < film.count(); ++i) {
        const Eigen::Vector3d p = film.position(i), v = film.velocity(i);
        out.insert(out.end(), {p.x(), p.y(), p.z(), v.x(), v.y(), v.z(), double(film.triangle(i)), film.u(i),
                               film.v(i), film.thickness(i)});
    }
    const auto& h = film.module().field().thickness();
    out.insert(out.end(), h.begin(), h.end());
    return out;
}

std::vector<float> velocity(Film& film) {
    const ftn_film_field f = film_field(film);
    if (!f.velocity) return {};
    return {f.velocity, f.velocity + 3 * size_t(f.triangle_count) * f.resolution * f.resolution};
}

TEST(UnreadSteps, SameResultsAndTheSameVelocityAfterEachReadStep) {
    for (bool sharing : {false, true}) {
        auto read = make_film(sharing), unread = make_film(sharing);
        std::string error;
        for (int frame = 0; frame < 3; ++frame) {
            for (int k = 0; k < 10; ++k) {
                const bool last = k == 9;
                ASSERT_EQ(read->step_unchecked(&error), FTN_OK) << error;
                ASSERT_EQ(unread->step_unchecked(&error, last ? 0u : FTN_STEP_UNREAD), FTN_OK) << error;
                ASSERT_TRUE(state(*read) == state(*unread)) << "sharing " << sharing << " frame " << frame << " step " << k;
                // Velocity sharing needs the momenta in every step: then the
                // velocity is there after unread steps too.
                if (last || sharing) EXPECT_TRUE(velocity(*read) == velocity(*unread)) << sharing << " " << frame;
                else EXPECT_EQ(film_field(*unread).velocity, nullptr);
            }
        }
        // The film moves: the velocities compared are not all zero.
        const std::vector<float> v = velocity(*read);
        size_t moving = 0;
        for (float x : v) moving += x != 0.0f;
        EXPECT_GT(moving, 1000u);
    }
}

// The host flags a frame's steps before its last (step_frame), so the
// velocity is known after each frame and the same as stepping one step at
// a time (every step read).
TEST(UnreadSteps, StepFrameReadsTheLastStepOfEachFrame) {
    auto by_frame = make_film(false), by_step = make_film(false);
    by_frame->sim().on_module_step = nullptr;  // no hooks: the host may flag the steps
    ASSERT_EQ(by_frame->sim().steps_per_frame(), 10);
    for (int frame = 0; frame < 2; ++frame) {
        by_frame->sim().step_frame();
        for (int k = 0; k < 10; ++k) by_step->sim().step();
        ASSERT_TRUE(state(*by_frame) == state(*by_step)) << frame;
        const std::vector<float> v = velocity(*by_frame);
        ASSERT_FALSE(v.empty());
        EXPECT_TRUE(v == velocity(*by_step)) << frame;
    }
}

// What the module is told: FTN_STEP_UNREAD on each frame's steps but the
// last (timing marks set or not), and on none with a hook that may read
// between steps.
struct Recorder {
    static std::vector<uint32_t>& seen() {
        static std::vector<uint32_t> flags;
        return flags;
    }
    static sdk::ModuleInfo info() {
        sdk::ModuleInfo i;
        i.id = "org.fountain.test.recorder";
        i.type = "recorder";
        i.version = {1, 0, 0};
        i.doc = "Records the flags of its steps.";
        i.kind = FTN_MODULE_PARTICLES;
        return i;
    }
    Recorder(const sdk::Host&, const ftn_create_info&) {}
    void step(const ftn_step_info& s, sdk::Particles&) { seen().push_back(s.flags & FTN_STEP_UNREAD); }
};

TEST(UnreadSteps, TheHostFlagsAFramesStepsButItsLast) {
    fountain::testing::SceneSettings scene;
    scene.dt = kDt;
    ModuleHost host(sdk::module_descriptor<Recorder>(), {}, {}, scene);
    auto hook = host.sim().on_module_step;
    host.sim().on_module_step = nullptr;
    // Timing marks read nothing: they flag nothing off.
    size_t marks = 0;
    host.sim().on_mark = [&marks](const Module*) { ++marks; };
    Recorder::seen().clear();
    host.sim().step_frame();
    host.sim().step();  // a step of its own: read after
    EXPECT_EQ(marks, 2u * 11);  // each step: after the script emitters, after the module
    const std::vector<uint32_t> frame = {FTN_STEP_UNREAD, FTN_STEP_UNREAD, FTN_STEP_UNREAD, FTN_STEP_UNREAD,
                                         FTN_STEP_UNREAD, FTN_STEP_UNREAD, FTN_STEP_UNREAD, FTN_STEP_UNREAD,
                                         FTN_STEP_UNREAD, 0u,              0u};
    EXPECT_EQ(Recorder::seen(), frame);
    // A hook may look between steps: nothing is flagged.
    host.sim().on_step = [](Simulation&) {};
    Recorder::seen().clear();
    host.sim().step_frame();
    EXPECT_EQ(Recorder::seen(), std::vector<uint32_t>(10, 0u));
    host.sim().on_module_step = hook;
}

}  // namespace
