// Plugin loading: good plugins, refused ABI versions, missing entry
// symbols, duplicate ids, bad paths. Each failure names what is wrong.
#include "plugin/plugin_loader.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace fountain;

namespace {

std::string load_error(const std::string& path) {
    try {
        PluginRegistry::global().load_path(path);
    } catch (const PluginError& e) {
        return e.what();
    }
    return "";
}

TEST(Loader, LoadsPluginAndReadsDescriptor) {
    PluginRegistry::global().load_file(test::plugin("test_ballistic"));
    const LoadedModuleType* t = PluginRegistry::global().find_type("test_ballistic");
    ASSERT_NE(t, nullptr);
    EXPECT_STREQ(t->desc.id, "org.fountain.test.ballistic");
    EXPECT_EQ(t->plugin_name, "fountain-test-ballistic");
    EXPECT_EQ(t->plugin_version.major, 1u);
    EXPECT_EQ(t->plugin_version.minor, 2u);
    EXPECT_EQ(t->desc.version.patch, 3u);
    EXPECT_EQ(t->channels.size(), 1u);
    ASSERT_EQ(t->ports.size(), 1u);
    EXPECT_STREQ(t->ports[0].name, "out");
    // Loading the same file again is a no-op, not a duplicate.
    EXPECT_NO_THROW(PluginRegistry::global().load_file(test::plugin("test_ballistic")));
}

TEST(Loader, PluginWrittenInC) {
    PluginRegistry::global().load_file(test::plugin("test_pool"));
    const LoadedModuleType* t = PluginRegistry::global().find_type("test_pool");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->desc.kind, static_cast<uint32_t>(FTN_MODULE_FIELD));
    EXPECT_EQ(t->params.size(), 3u);
}

TEST(Loader, RefusesOtherMajorNamingBothVersions) {
    std::string e = load_error(test::plugin("test_bad_abi"));
    EXPECT_NE(e.find("ABI " + std::to_string(FTN_ABI_MAJOR + 1) + ".0.0"), std::string::npos) << e;
    EXPECT_NE(e.find("ABI " + std::to_string(FTN_ABI_MAJOR) + "." + std::to_string(FTN_ABI_MINOR) + "." + std::to_string(FTN_ABI_PATCH)), std::string::npos) << e;
    EXPECT_NE(e.find("major"), std::string::npos) << e;
}

TEST(Loader, RefusesNewerMinor) {
    std::string e = load_error(test::plugin("test_newer_minor"));
    EXPECT_NE(e.find("ABI 1." + std::to_string(FTN_ABI_MINOR + 1) + ".0"), std::string::npos) << e;
    EXPECT_NE(e.find("newer minor"), std::string::npos) << e;
}

TEST(Loader, RefusesLibraryWithoutEntry) {
    std::string e = load_error(test::plugin("test_no_entry"));
    EXPECT_NE(e.find("fountain_plugin_entry"), std::string::npos) << e;
    EXPECT_NE(e.find("not a Fountain plugin"), std::string::npos) << e;
}

TEST(Loader, RefusesDuplicateModuleId) {
    PluginRegistry::global().load_file(test::plugin("test_ballistic"));
    std::string e = load_error(test::plugin("test_duplicate"));
    EXPECT_NE(e.find("org.fountain.test.ballistic"), std::string::npos) << e;
    EXPECT_NE(e.find("already provided"), std::string::npos) << e;
}

TEST(Loader, MissingPathAndGarbageFile) {
    EXPECT_NE(load_error("/nonexistent/plugin.so").find("not found"), std::string::npos);
    std::string e = load_error(std::string(FOUNTAIN_TEST_DATA_DIR) + "/tri.obj");
    EXPECT_NE(e.find("cannot load plugin"), std::string::npos) << e;
}

TEST(Loader, ListsTypesAsJson) {
    Options o = test::test_options();
    nlohmann::json j = module_types_json(o);
    bool found = false;
    for (const auto& t : j)
        if (t["type"] == "test_ballistic") {
            found = true;
            EXPECT_EQ(t["version"], "1.2.3");
            EXPECT_EQ(t["kind"], "particles");
            EXPECT_FALSE(t["parameters"].empty());
        }
    EXPECT_TRUE(found);
}

}  // namespace
