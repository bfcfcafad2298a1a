#pragma once
// Which modules a rosad hosts: the program lists every module it knows, each either built
// in (with the factory that creates it) or not built into this binary; the configuration
// (and the command line, through setModuleEnabled) switches them on and off. Selection is
// strict, so a switch never goes unnoticed: a section or switch for a name nobody knows is
// an error naming the known modules, and a module asked for explicitly but not built in is
// an error too. A module that is only on by default (no section) and not built in is
// reported in Selection::notBuilt, for the program to log.

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rosa/rosad/config.h"
#include "rosa/rosad/module.h"

namespace rosa::rosad {

class Daemon;

// A module name nobody knows, or a module asked for that this rosad was built without.
class ModuleSelectionError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

class ModuleRegistry {
  public:
    // Creates the module for the effective configuration (it reads its own section).
    using Factory = std::function<std::unique_ptr<Module>(const DaemonConfig&)>;
    // Checks a module's section as its start() will (throws std::invalid_argument naming
    // the key), without opening any device: --print-config and the start agree.
    using Check = std::function<void(const nlohmann::json& section)>;

    struct Selection {
        std::vector<std::string> enabled;   // to create, in registration order
        std::vector<std::string> disabled;  // switched off ("enabled": false)
        std::vector<std::string> notBuilt;  // on by default but not in this binary
    };

    // A built-in module. std::invalid_argument for an empty or repeated name.
    void add(std::string name, Factory factory, Check check = {});
    // A module this rosad knows of but was built without (apps/rosad's ROSAD_MODULES).
    void addNotBuilt(std::string name);

    std::vector<std::string> names() const;  // every known module, in registration order
    std::vector<std::string> builtNames() const;

    // Which modules the configuration turns on. ModuleSelectionError naming the key for an
    // unknown module ("modules.camra") or an explicitly enabled module not built in.
    Selection select(const DaemonConfig& config) const;
    // Runs the Check of every module `selection` enables; ModuleConfigError
    // ("modules.mobility: ...") for the first section that its module would refuse.
    void check(const DaemonConfig& config, const Selection& selection) const;
    // select(), then creates every enabled module and adds it to the daemon.
    Selection addTo(Daemon& daemon) const;

  private:
    struct Entry {
        std::string name;
        Factory factory;  // empty: not built in
        Check check;      // empty: nothing to check before start
    };
    const Entry* find(const std::string& name) const;
    std::string knownList() const;
    std::vector<Entry> entries_;
};

// A module's section its module would refuse.
class ModuleConfigError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// The command line's --enable / --disable: sets modules.<name>.enabled.
void setModuleEnabled(DaemonConfig& config, const std::string& name, bool enabled);

}  // namespace rosa::rosad
