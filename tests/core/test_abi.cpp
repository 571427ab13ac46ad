// The C ABI: same layout in C and C++, fixed offsets (a change here is an
// ABI break: bump FTN_ABI_MAJOR), and the C++ helper's descriptors.
#include <fountain/module.hpp>
#include <fountain/random.h>
#include <fountain/wind.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>

extern "C" size_t ftn_c_layout(int which);
extern "C" uint32_t ftn_c_scalar_size(uint32_t scalar);
extern "C" double ftn_c_random(void);
extern "C" double ftn_c_wind(void);

// Layout on LP64 (the platforms Fountain builds for).
static_assert(offsetof(ftn_plugin_entry, abi) == 4);
static_assert(offsetof(ftn_create_info, wind) == 128 && sizeof(ftn_create_info) == 176);  // 1.2 appended wind
static_assert(offsetof(ftn_plugin_entry, name) == 16);
static_assert(sizeof(ftn_version) == 12);
static_assert(offsetof(ftn_particles, count) == 8);
static_assert(offsetof(ftn_particles, position) == 16);
static_assert(sizeof(ftn_particles) == 88);
static_assert(offsetof(ftn_module_desc, id) == 8);
static_assert(offsetof(ftn_module_desc, create) == 104);
static_assert(offsetof(ftn_module_desc, capabilities) == 176);  // 1.3 appended capabilities
static_assert(sizeof(ftn_module_desc) == 184);  // 1.1 appended save_state, load_state; 1.3 capabilities
static_assert(sizeof(ftn_param_desc) == 80);
static_assert(sizeof(ftn_host) == 120);
static_assert(offsetof(ftn_mesh, vertices) == 24);
static_assert(FTN_FATE_PORT(0) == 1u && FTN_FATE_STAY == 0u);

namespace {

TEST(Abi, CAndCppAgreeOnLayout) {
    EXPECT_EQ(ftn_c_layout(0), sizeof(ftn_plugin_entry));
    EXPECT_EQ(ftn_c_layout(1), sizeof(ftn_module_desc));
    EXPECT_EQ(ftn_c_layout(2), sizeof(ftn_particles));
    EXPECT_EQ(ftn_c_layout(3), sizeof(ftn_host));
    EXPECT_EQ(ftn_c_layout(4), sizeof(ftn_mesh));
    EXPECT_EQ(ftn_c_layout(5), sizeof(ftn_param_desc));
    EXPECT_EQ(ftn_c_layout(6), offsetof(ftn_module_desc, create));
    EXPECT_EQ(ftn_c_layout(7), offsetof(ftn_particles, channels));
    EXPECT_EQ(ftn_c_layout(8), sizeof(ftn_heightfield));
    EXPECT_EQ(ftn_c_layout(9), sizeof(ftn_wetmap));
}

TEST(Abi, ScalarSizesAreTheTypesSizesInCAndCpp) {
    EXPECT_EQ(ftn_scalar_size(FTN_F32), sizeof(float));
    EXPECT_EQ(ftn_scalar_size(FTN_F64), sizeof(double));
    EXPECT_EQ(ftn_scalar_size(FTN_U32), sizeof(uint32_t));
    EXPECT_EQ(ftn_scalar_size(FTN_I32), sizeof(int32_t));
    EXPECT_EQ(ftn_scalar_size(FTN_U64), sizeof(uint64_t));
    EXPECT_EQ(ftn_scalar_size(0), 0u);
    EXPECT_EQ(ftn_scalar_size(6), 0u);
    for (uint32_t s = 0; s <= 6; ++s) EXPECT_EQ(ftn_c_scalar_size(s), ftn_scalar_size(s)) << s;
}

TEST(Abi, RandomIsAPureFunctionOfItsKey) {
    EXPECT_EQ(ftn_c_random(), ftn_random_uniform(1, 2, 3, 4, 5));
    EXPECT_NE(ftn_random_uniform(1, 2, 3, 4, 5), ftn_random_uniform(1, 2, 3, 4, 6));
    double mean = 0, var = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        double u = ftn_random_uniform(9, 0, i, 0, 0);
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        mean += u / n;
        double g = ftn_random_normal(9, 1, i, 0, 0);
        var += g * g / n;
    }
    EXPECT_NEAR(mean, 0.5, 0.005);
    EXPECT_NEAR(var, 1.0, 0.02);
}

struct Probe {
    static fountain::sdk::ModuleInfo info() {
        fountain::sdk::ModuleInfo i;
        i.id = "org.test.probe";
        i.type = "probe";
        i.params = {fountain::sdk::Param::number("k", "2", "kg/s", "a number").range(0, 5)};
        i.ports = {{"out", FTN_PORT_EXIT, "spray", ""}};
        return i;
    }
    Probe(const fountain::sdk::Host&, const ftn_create_info&) { throw fountain::sdk::Error("bad probe"); }
    void step(const ftn_step_info&, fountain::sdk::Particles&) {}
};

TEST(Abi, HelperBuildsDescriptorAndCatchesExceptions) {
    const ftn_module_desc* d = fountain::sdk::module_descriptor<Probe>();
    EXPECT_EQ(d->struct_size, sizeof(ftn_module_desc));
    EXPECT_STREQ(d->type, "probe");
    ASSERT_EQ(d->param_count, 1u);
    EXPECT_STREQ(d->params[0].default_yaml, "2");
    EXPECT_EQ(d->params[0].has_range, 1u);
    EXPECT_EQ(d->insert, nullptr);
    EXPECT_EQ(d->claim, nullptr);
    char err[64] = {0};
    void* inst = nullptr;
    ftn_create_info info{};
    info.struct_size = sizeof info;
    EXPECT_EQ(d->create(nullptr, &info, &inst, err, sizeof err), FTN_ERROR);
    EXPECT_STREQ(err, "bad probe");
    EXPECT_EQ(d->create(nullptr, nullptr, &inst, err, sizeof err), FTN_ERROR);  // refused, never dereferenced
    EXPECT_STREQ(err, "create called without create info");
}

}  // namespace

TEST(Abi, WindIsTheSameInCAndCppAndHasItsAmplitude) {
    ftn_wind w = {{1.0, 0.0, 0.0}, 0.5, 3.0, 2.0};
    ftn_wind_field f;
    ftn_wind_prepare(&w, 7, &f);
    double x[3] = {0.5, 0.25, 1.0}, out[3];
    ftn_wind_at(&f, x, 1.5, out);
    EXPECT_EQ(ftn_c_wind(), out[0] + out[1] + out[2]);
    // The RMS gust speed over space and time is the amplitude.
    double sum = 0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
        double p[3] = {37 * ftn_random_uniform(2, 0, i, 0, 0), 37 * ftn_random_uniform(2, 0, i, 0, 1),
                       37 * ftn_random_uniform(2, 0, i, 0, 2)};
        ftn_wind_at(&f, p, 100 * ftn_random_uniform(2, 0, i, 0, 3), out);
        sum += (out[0] - 1.0) * (out[0] - 1.0) + out[1] * out[1] + out[2] * out[2];
    }
    EXPECT_NEAR(std::sqrt(sum / n), 0.5, 0.025);
    // Still air is no wind at all.
    ftn_wind calm{};
    EXPECT_FALSE(ftn_wind_any(&calm));
}

// A struct handed out to a caller that knows only its first fields (an
// older host): those are copied, the rest of the caller's struct is left
// alone, and struct_size says what was written.
TEST(Abi, HandOutCopiesWhatTheCallerKnows) {
    ftn_field_mass full{};
    full.struct_size = sizeof full;
    full.held = 2.5;
    full.drained = 1.25;
    ftn_field_mass older{};
    older.struct_size = uint32_t(offsetof(ftn_field_mass, drained));
    older.drained = -7;
    EXPECT_EQ(fountain::sdk::hand_out(full, &older), FTN_OK);
    EXPECT_EQ(older.struct_size, offsetof(ftn_field_mass, drained));
    EXPECT_EQ(older.held, 2.5);
    EXPECT_EQ(older.drained, -7);

    ftn_field_mass current{};  // struct_size 0: the caller knows all of it
    fountain::sdk::hand_out(full, &current);
    EXPECT_EQ(current.struct_size, sizeof full);
    EXPECT_EQ(current.drained, 1.25);
}
