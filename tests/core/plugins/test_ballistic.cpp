// Test plugin: particles under gravity with exact integration. Leaves
// through port "out" below exit_height; culled outside the bounds.
#include <fountain/module.hpp>

#include <cmath>
#include <string>

namespace {

using fountain::sdk::Param;

struct Ballistic {
    static fountain::sdk::ModuleInfo info() {
        fountain::sdk::ModuleInfo i;
        i.id = "org.fountain.test.ballistic";
        i.type = "test_ballistic";
        i.version = {1, 2, 3};
        i.doc = "test: free fall, exits below a height";
        i.flags = FTN_MODULE_WRITES_PREV;
        i.params = {
            Param::number("exit_height", "-1e30", "m", "particles below leave through 'out'"),
            Param::boolean("fail_create", "false", "create() reports an error"),
            Param::boolean("frozen", "false", "particles do not move"),
            Param::map("extra", "nested values for schema tests"),
            Param::number("extra.gain", "1", "", "a ranged number").range(0, 10),
            Param::integer("extra.count", "3", "a whole number"),
            Param::vector("extra.offset", 2, "[0, 0]", "m", "two numbers"),
            Param::make("extra.offset[]", FTN_TYPE_NUMBER, ""),
            Param::string("label", "a free string").defaults("none"),
            Param::string("geometry", "a geometry this module owns (hand-over tests)").defaults("none"),
            Param::string("expect_handover", "comma-separated geometry names create() must be handed, "
                                             "'-' for none, 'any' to skip the check")
                .defaults("any"),
        };
        i.channels = {{"age", FTN_F64, 1, 0.0, "seconds since insertion"}};
        i.ports = {{"out", FTN_PORT_EXIT, "test_ballistic", "below exit_height"}};
        return i;
    }

    Ballistic(const fountain::sdk::Host& host, const ftn_create_info& info) {
        if (host.boolean("fail_create")) throw fountain::sdk::Error("intentional failure at " + host.where("fail_create"));
        std::string expected = host.string("expect_handover"), got;
        for (uint32_t k = 0; k < info.handover_geometry_count; ++k)
            got += (k ? "," : "") + std::string(info.handover_geometries[k]);
        if (expected != "any" && (expected == "-" ? std::string() : expected) != got)
            throw fountain::sdk::Error("handed over geometries '" + got + "', expected '" + expected + "'");
        exit_height = host.number("exit_height");
        frozen = host.boolean("frozen");
    }

    // Restarts: all its state is in its particles.
    void save_state(fountain::sdk::StateWriter&) const {}
    void load_state(fountain::sdk::StateReader&) {}

    void step(const ftn_step_info& s, fountain::sdk::Particles& p) {
        size_t leaving = 0;
        double* x = p.position();
        double* v = p.velocity();
        double* prev = p.position_prev();
        double* age = p.channel<double>(0);
        for (size_t i = 0; i < p.size(); ++i) {
            for (int k = 0; k < 3; ++k) {
                prev[3 * i + k] = x[3 * i + k];
                if (!frozen) {
                    x[3 * i + k] += v[3 * i + k] * s.dt + 0.5 * s.gravity[k] * s.dt * s.dt;
                    v[3 * i + k] += s.gravity[k] * s.dt;
                }
            }
            age[i] += s.dt;
            bool outside = false;
            for (int k = 0; k < 3; ++k)
                outside |= x[3 * i + k] < s.bounds_min[k] || x[3 * i + k] > s.bounds_max[k];
            if (outside) {
                p.fate()[i] = FTN_FATE_CULLED;
                ++leaving;
            } else if (x[3 * i + 2] < exit_height) {
                p.fate()[i] = FTN_FATE_PORT(0);
                ++leaving;
            }
        }
        p.set_fate_count(leaving);
    }

    void insert(const ftn_insert_info&, fountain::sdk::Particles& p, size_t first, size_t count) {
        double* age = p.channel<double>(0);
        for (size_t i = first; i < first + count; ++i) age[i] = 0;
    }

    double exit_height = 0;
    bool frozen = false;
};

}  // namespace

FOUNTAIN_PLUGIN("fountain-test-ballistic", 1, 2, 3, fountain::sdk::module_descriptor<Ballistic>())
