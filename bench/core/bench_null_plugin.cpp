// Trivial modules for bench_core: they do as little as a module can, so a
// step of a scene made of them costs what the host costs (scheduling, fate
// routing, compaction, transitions, emission) plus one pass over the ages.
//   bench_null: particles; age += dt, culled after `lifetime`, and the
//               particles whose age crosses `exit_age` leave through "out".
//   bench_pool: a field with an entry port "catch" that claims the
//               candidates below `level` (one pass over z) and absorbs them.
#include <fountain/module.hpp>

#include <cmath>

namespace {

using fountain::sdk::Param;

struct Null {
    static fountain::sdk::ModuleInfo info() {
        fountain::sdk::ModuleInfo i;
        i.id = "org.fountain.bench.null";
        i.type = "bench_null";
        i.doc = "bench: does nothing but age and cull its particles";
        // The host skips its position_prev copy; this module does not move
        // particles, so position_prev == position holds anyway.
        i.flags = FTN_MODULE_WRITES_PREV;
        i.params = {
            Param::number("lifetime", ".inf", "s", "culled at this age"),
            Param::number("exit_age", ".inf", "s", "leave through 'out' at this age"),
        };
        i.channels = {{"age", FTN_F64, 1, 0.0, "s"}};
        i.ports = {{"out", FTN_PORT_EXIT, "", "particles reaching exit_age"}};
        return i;
    }
    Null(const fountain::sdk::Host& h, const ftn_create_info&)
        : lifetime(h.number("lifetime")), exit_age(h.number("exit_age")) {}

    void step(const ftn_step_info& s, fountain::sdk::Particles& p) {
        double* age = p.channel<double>(0);
        uint32_t* fate = p.fate();
        size_t leaving = 0;
        for (size_t i = 0; i < p.size(); ++i) {
            double a = age[i] + s.dt;
            if (a > lifetime) {
                fate[i] = FTN_FATE_CULLED;
                ++leaving;
            } else if (age[i] <= exit_age && a > exit_age) {
                fate[i] = FTN_FATE_PORT(0);
                ++leaving;
            }
            age[i] = a;
        }
        p.set_fate_count(leaving);
    }
    double lifetime, exit_age;
};

struct Pool {
    static fountain::sdk::ModuleInfo info() {
        fountain::sdk::ModuleInfo i;
        i.id = "org.fountain.bench.pool";
        i.type = "bench_pool";
        i.doc = "bench: a field that absorbs candidates below a level";
        i.kind = FTN_MODULE_FIELD;
        i.params = {Param::number("level", "-1e30", "m", "claims particles below")};
        i.ports = {{"catch", FTN_PORT_ENTRY, "", "claims particles below level"}};
        return i;
    }
    Pool(const fountain::sdk::Host& h, const ftn_create_info&) : level(h.number("level")) {}
    void step(const ftn_step_info&) {}
    size_t claim(const ftn_claim_info&, fountain::sdk::Particles& p, uint32_t* claims) {
        const double* x = p.position();
        const double* m = p.mass();
        size_t n = 0;
        for (size_t i = 0; i < p.size(); ++i)
            if (x[3 * i + 2] < level) {
                claims[i] = 1;
                held += m[i];
                ++n;
            }
        return n;
    }
    ftn_field_mass field_mass() const { return {sizeof(ftn_field_mass), held, 0.0}; }
    double level, held = 0;
};

}  // namespace

FOUNTAIN_PLUGIN("fountain-bench-null", 1, 0, 0, fountain::sdk::module_descriptor<Null>(),
                fountain::sdk::module_descriptor<Pool>())
