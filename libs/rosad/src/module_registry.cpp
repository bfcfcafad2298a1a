#include "rosa/rosad/module_registry.h"

#include "rosa/rosad/daemon.h"

namespace rosa::rosad {

void ModuleRegistry::add(std::string name, Factory factory, Check check) {
    if (!factory) {
        throw std::invalid_argument("module \"" + name + "\" registered without a factory");
    }
    if (name.empty() || find(name)) {
        throw std::invalid_argument("module name \"" + name + "\" is empty or registered twice");
    }
    entries_.push_back({std::move(name), std::move(factory), std::move(check)});
}

void ModuleRegistry::addNotBuilt(std::string name) {
    if (name.empty() || find(name)) {
        throw std::invalid_argument("module name \"" + name + "\" is empty or registered twice");
    }
    entries_.push_back({std::move(name), {}, {}});
}

const ModuleRegistry::Entry* ModuleRegistry::find(const std::string& name) const {
    for (const Entry& entry : entries_) {
        if (entry.name == name) {
            return &entry;
        }
    }
    return nullptr;
}

std::vector<std::string> ModuleRegistry::names() const {
    std::vector<std::string> names;
    for (const Entry& entry : entries_) {
        names.push_back(entry.name);
    }
    return names;
}

std::vector<std::string> ModuleRegistry::builtNames() const {
    std::vector<std::string> names;
    for (const Entry& entry : entries_) {
        if (entry.factory) {
            names.push_back(entry.name);
        }
    }
    return names;
}

std::string ModuleRegistry::knownList() const {
    std::string list;
    for (const Entry& entry : entries_) {
        list += (list.empty() ? "" : ", ") + entry.name + (entry.factory ? "" : " (not built)");
    }
    return list.empty() ? "none" : list;
}

ModuleRegistry::Selection ModuleRegistry::select(const DaemonConfig& config) const {
    for (const auto& item : config.modules.items()) {
        if (!find(item.key())) {
            throw ModuleSelectionError("unknown module \"modules." + item.key() +
                                       "\" (known: " + knownList() + ")");
        }
    }
    Selection selection;
    for (const Entry& entry : entries_) {
        const bool configured = config.modules.contains(entry.name);
        if (!config.moduleEnabled(entry.name)) {
            selection.disabled.push_back(entry.name);
        } else if (entry.factory) {
            selection.enabled.push_back(entry.name);
        } else if (configured) {
            std::string built;
            for (const std::string& name : builtNames()) {
                built += (built.empty() ? "" : ", ") + name;
            }
            throw ModuleSelectionError(
                "module \"" + entry.name + "\" is configured (\"modules." + entry.name +
                "\") but this rosad was built without it (built in: " +
                (built.empty() ? "none" : built) + "); set \"modules." + entry.name +
                ".enabled\": false or pass --disable " + entry.name);
        } else {
            selection.notBuilt.push_back(entry.name);
        }
    }
    return selection;
}

void ModuleRegistry::check(const DaemonConfig& config, const Selection& selection) const {
    for (const std::string& name : selection.enabled) {
        const Entry* entry = find(name);
        if (!entry || !entry->check) {
            continue;
        }
        try {
            entry->check(config.moduleSection(name));
        } catch (const std::exception& error) {
            throw ModuleConfigError("modules." + name + ": " + error.what());
        }
    }
}

ModuleRegistry::Selection ModuleRegistry::addTo(Daemon& daemon) const {
    Selection selection = select(daemon.config());
    for (const std::string& name : selection.enabled) {
        std::unique_ptr<Module> module = find(name)->factory(daemon.config());
        if (!module || module->name() != name) {
            // Its section is looked up by Module::name(): a mismatch would read another's.
            throw std::logic_error("the factory of module \"" + name + "\" made " +
                                   (module ? "module \"" + module->name() + "\"" : "nothing"));
        }
        daemon.addModule(std::move(module));
    }
    return selection;
}

void setModuleEnabled(DaemonConfig& config, const std::string& name, bool enabled) {
    config.modules[name]["enabled"] = enabled;
}

}  // namespace rosa::rosad
