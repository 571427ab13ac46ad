// Declares the same module type as test_ballistic: loading both must fail.
#include <fountain/module.hpp>

namespace {
struct Duplicate {
    static fountain::sdk::ModuleInfo info() {
        fountain::sdk::ModuleInfo i;
        i.id = "org.fountain.test.ballistic";
        i.type = "test_ballistic";
        return i;
    }
    Duplicate(const fountain::sdk::Host&, const ftn_create_info&) {}
    void step(const ftn_step_info&, fountain::sdk::Particles&) {}
};
}  // namespace

FOUNTAIN_PLUGIN("fountain-test-duplicate", 1, 0, 0, fountain::sdk::module_descriptor<Duplicate>())
