// The built plugin loads with dlopen and exports the spray module through
// the one entry symbol, with the ABI version it was built against.
#include <fountain/plugin.h>

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cstring>

TEST(PluginEntry, LoadsAndDescribesTheSprayModule) {
    void* lib = dlopen(FOUNTAIN_SPRAY_PLUGIN, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(lib, nullptr) << dlerror();
    const auto* entry = static_cast<const ftn_plugin_entry*>(dlsym(lib, FTN_ENTRY_SYMBOL));
    ASSERT_NE(entry, nullptr);
    EXPECT_EQ(entry->abi.major, uint32_t(FTN_ABI_MAJOR));
    EXPECT_LE(entry->abi.minor, uint32_t(FTN_ABI_MINOR));
    ASSERT_EQ(entry->module_count, 1u);
    const ftn_module_desc* d = entry->modules[0];
    EXPECT_STREQ(d->id, "org.fountain.spray");
    EXPECT_STREQ(d->type, "spray");
    EXPECT_GT(d->param_count, 5u);
    dlclose(lib);
}
