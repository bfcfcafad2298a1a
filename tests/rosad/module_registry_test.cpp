// Which modules rosad hosts: the configuration and the command line switch them, unknown
// names and modules not built in are errors or reports, never silently ignored.
#include <gtest/gtest.h>

#include "rosa/rosad/daemon.h"
#include "rosa/rosad/module_registry.h"
#include "support.h"

namespace rosa::rosad {
namespace {

class NamedModule final : public Module {
  public:
    explicit NamedModule(std::string name) : name_(std::move(name)) {}
    std::string name() const override { return name_; }
    std::vector<std::uint16_t> handledMajors() const override { return {}; }
    void start(ModuleContext&) override {}
    void handle(const hub::Message&) override {}
    void tick(TimePoint) override {}
    void stop() override {}

  private:
    std::string name_;
};

// "marker" and "mobility" built in (counting what they made), "camera" not.
struct Registry {
    ModuleRegistry registry;
    std::vector<std::string> made;
    Registry() {
        for (const char* name : {"marker", "mobility"}) {
            registry.add(name, [this, name](const DaemonConfig&) {
                made.push_back(name);
                return std::make_unique<NamedModule>(name);
            });
        }
        registry.addNotBuilt("camera");
    }
};

DaemonConfig parsed(const char* text) {
    return configFromJson(nlohmann::json::parse(text));
}

std::string selectionError(const ModuleRegistry& registry, const DaemonConfig& config) {
    try {
        registry.select(config);
    } catch (const ModuleSelectionError& error) {
        return error.what();
    }
    return "accepted";
}

TEST(RosadModuleRegistry, EveryBuiltModuleIsOnUnlessItsSectionSaysOff) {
    Registry r;
    const auto all = r.registry.select(parsed("{}"));
    EXPECT_EQ(all.enabled, (std::vector<std::string>{"marker", "mobility"}));
    EXPECT_EQ(all.notBuilt, std::vector<std::string>{"camera"});  // reported, for the log

    const auto some = r.registry.select(parsed(R"({"modules": {"marker": {"enabled": false}}})"));
    EXPECT_EQ(some.enabled, std::vector<std::string>{"mobility"});
    EXPECT_EQ(some.disabled, std::vector<std::string>{"marker"});
    EXPECT_EQ(r.registry.names(), (std::vector<std::string>{"marker", "mobility", "camera"}));
    EXPECT_EQ(r.registry.builtNames(), (std::vector<std::string>{"marker", "mobility"}));
}

TEST(RosadModuleRegistry, AnUnknownModuleNameIsAnErrorNamingTheKnownOnes) {
    Registry r;
    const std::string fromFile =
        selectionError(r.registry, parsed(R"({"modules": {"camra": {"device": 0}}})"));
    EXPECT_NE(fromFile.find("unknown module \"modules.camra\""), std::string::npos) << fromFile;
    EXPECT_NE(fromFile.find("marker, mobility, camera (not built)"), std::string::npos) << fromFile;

    DaemonConfig fromFlag;  // --disable mobilty
    setModuleEnabled(fromFlag, "mobilty", false);
    EXPECT_NE(selectionError(r.registry, fromFlag).find("\"modules.mobilty\""), std::string::npos);
}

TEST(RosadModuleRegistry, AModuleAskedForButNotBuiltInIsAnError) {
    Registry r;
    const std::string configured =
        selectionError(r.registry, parsed(R"({"modules": {"camera": {"device": 0}}})"));
    EXPECT_NE(configured.find("built without it (built in: marker, mobility)"), std::string::npos)
        << configured;
    DaemonConfig enabled;  // --enable camera
    setModuleEnabled(enabled, "camera", true);
    EXPECT_NE(selectionError(r.registry, enabled).find("\"camera\""), std::string::npos);
    // Switched off, it is no error.
    EXPECT_EQ(selectionError(r.registry, parsed(R"({"modules": {"camera": {"enabled": false}}})")),
              "accepted");
}

TEST(RosadModuleRegistry, AddsExactlyTheEnabledModulesToTheDaemon) {
    Registry r;
    DaemonConfig config;
    setModuleEnabled(config, "mobility", false);
    Daemon daemon(config, testing::kSecret);
    const auto selection = r.registry.addTo(daemon);
    EXPECT_EQ(r.made, std::vector<std::string>{"marker"});
    EXPECT_EQ(selection.enabled, std::vector<std::string>{"marker"});
}

TEST(RosadModuleRegistry, RefusesRepeatedNamesAndAFactoryThatMakesAnotherModule) {
    ModuleRegistry registry;
    registry.add("marker", [](const DaemonConfig&) { return std::make_unique<NamedModule>("x"); });
    EXPECT_THROW(registry.addNotBuilt("marker"), std::invalid_argument);
    EXPECT_THROW(registry.add("", [](const DaemonConfig&) { return nullptr; }),
                 std::invalid_argument);
    Daemon daemon(DaemonConfig{}, testing::kSecret);
    // Its section would be looked up under the wrong name.
    EXPECT_THROW(registry.addTo(daemon), std::logic_error);
}

}  // namespace
}  // namespace rosa::rosad
