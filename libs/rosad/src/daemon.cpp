#include "rosa/rosad/daemon.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <stdexcept>

namespace rosa::rosad {

using namespace std::chrono_literals;

namespace {
constexpr auto kConnectRetry = 1s;
}  // namespace

Daemon::Daemon(DaemonConfig config, std::string secret, Clock& clock)
    : config_(std::move(config)), clock_(clock) {
    clientOptions_.hub = config_.hub;
    clientOptions_.secret = std::move(secret);
    clientOptions_.moduleName = config_.name;
    client_ = std::make_unique<hub::Client>(clientOptions_);
    stopFd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (stopFd_ < 0) {
        throw std::runtime_error("rosad: cannot create an eventfd");
    }
}

Daemon::~Daemon() {
    stopModules();
    client_->close();
    ::close(stopFd_);
}

void Daemon::addModule(std::unique_ptr<Module> module) {
    for (std::uint16_t major : module->handledMajors()) {
        const auto [it, fresh] = byMajor_.emplace(major, module.get());
        if (!fresh) {
            throw std::invalid_argument("modules \"" + it->second->name() + "\" and \"" +
                                        module->name() + "\" both handle major type " +
                                        std::to_string(major));
        }
    }
    modules_.push_back(std::move(module));
}

void Daemon::requestStop() {
    const std::uint64_t one = 1;
    (void)!::write(stopFd_, &one, sizeof one);
}

bool Daemon::waitForStop(Duration timeout) {
    pollfd fd{stopFd_, POLLIN, 0};
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count();
    return ::poll(&fd, 1, static_cast<int>(ms)) > 0;
}

hub::LinkState Daemon::linkState() const {
    return client_->linkState();
}

DaemonStats Daemon::stats() const {
    std::lock_guard lock(statsMutex_);
    return stats_;
}

bool Daemon::connectUntilStopped() {
    std::string lastReason;
    while (true) {
        try {
            client_->connect();
            spdlog::info("connected to the hub at {} as \"{}\" (ID {})", config_.hub.toString(),
                         config_.name, client_->id());
            return true;
        } catch (const hub::HubError& error) {
            using Kind = hub::HubError::Kind;
            if (error.kind() != Kind::Unreachable && error.kind() != Kind::Timeout &&
                error.kind() != Kind::Closed) {
                throw;  // a wrong secret or a taken name does not fix itself
            }
            if (lastReason != error.what()) {
                spdlog::warn("hub at {} not reachable ({}); retrying every second",
                             config_.hub.toString(), error.what());
                lastReason = error.what();
            }
        }
        // A fresh client for the next attempt, so no state of the failed one carries over
        // (a client can also connect again: tests/hub HubClient.ConnectsAgain*).
        client_ = std::make_unique<hub::Client>(clientOptions_);
        if (waitForStop(kConnectRetry)) {
            return false;
        }
    }
}

void Daemon::startModules() {
    contexts_.reserve(modules_.size());  // contexts must not move: modules keep a reference
    std::vector<hub::Service> services;
    for (auto& module : modules_) {
        contexts_.push_back(ModuleContext{*client_, clock_, config_.moduleSection(module->name()),
                                          config_.simulate,
                                          config_.simulate ? &simulatedRover_ : nullptr});
        spdlog::info("starting module \"{}\"{}", module->name(),
                     config_.simulate ? " (simulated hardware)" : "");
        module->start(contexts_.back());
        started_.push_back(module.get());
        for (const hub::Service& service : module->services()) {
            services.push_back(service);
        }
    }
    if (!services.empty() && !client_->declareServices(services)) {
        spdlog::warn("the hub did not confirm rosad's services in time");
    }
}

void Daemon::stopModules() {
    while (!started_.empty()) {
        Module* module = started_.back();
        started_.pop_back();
        try {
            module->stop();
            spdlog::info("module \"{}\" stopped", module->name());
        } catch (const std::exception& error) {
            spdlog::error("module \"{}\" did not stop cleanly: {}", module->name(), error.what());
        }
    }
}

void Daemon::dispatch(const hub::Message& message) {
    const auto it = byMajor_.find(message.major);
    if (it == byMajor_.end()) {
        spdlog::debug("no module handles major {} (from \"{}\")", message.major,
                      message.senderName);
        std::lock_guard lock(statsMutex_);
        ++stats_.unhandled;
        return;
    }
    try {
        it->second->handle(message);
    } catch (const std::exception& error) {
        spdlog::error("module \"{}\" failed on a message {}/{} from \"{}\": {}", it->second->name(),
                      message.major, message.minor, message.senderName, error.what());
    }
    std::lock_guard lock(statsMutex_);
    ++stats_.dispatched;
}

void Daemon::loop() {
    hub::LinkState link = client_->linkState();
    TimePoint nextTick = clock_.now();
    pollfd fds[2] = {{stopFd_, POLLIN, 0}, {client_->eventFd(), POLLIN, 0}};
    while (true) {
        // Rounded up: a time-out rounded down would wake just before the tick and spin.
        const Duration untilTick = nextTick - clock_.now();
        const auto timeoutMs =
            std::max<long long>(0, std::chrono::ceil<std::chrono::milliseconds>(untilTick).count());
        fds[0].revents = fds[1].revents = 0;
        ::poll(fds, 2, static_cast<int>(timeoutMs));
        if (fds[0].revents & POLLIN) {
            return;
        }
        if (fds[1].revents & POLLIN) {
            client_->clearEvents();
            while (std::optional<hub::Message> message = client_->tryReceive()) {
                dispatch(*message);
            }
        }
        const hub::LinkState now = client_->linkState();
        const bool wasUp = link == hub::LinkState::Connected;
        const bool isUp = now == hub::LinkState::Connected;
        if (wasUp != isUp) {
            if (isUp) {
                spdlog::info("hub link back");
            } else {
                spdlog::warn("hub link lost: telling every module");
                std::lock_guard lock(statsMutex_);
                ++stats_.linkLosses;
            }
            for (Module* module : started_) {
                module->linkChanged(!isUp);
            }
        }
        link = now;
        const TimePoint time = clock_.now();
        if (time >= nextTick) {
            for (Module* module : started_) {
                try {
                    module->tick(time);
                } catch (const std::exception& error) {
                    spdlog::error("module \"{}\" failed in its tick: {}", module->name(),
                                  error.what());
                }
            }
            nextTick += config_.tickPeriod;
            if (nextTick < time) {
                nextTick = time + config_.tickPeriod;  // fell behind: don't burst
            }
            std::lock_guard lock(statsMutex_);
            ++stats_.ticks;
        }
    }
}

void Daemon::run() {
    if (!connectUntilStopped()) {
        return;
    }
    try {
        startModules();
    } catch (...) {
        stopModules();
        client_->close();
        throw;
    }
    running_.store(true);
    spdlog::info("rosad running with {} module(s)", started_.size());
    loop();
    running_.store(false);
    spdlog::info("rosad stopping");
    stopModules();
    client_->close();
}

}  // namespace rosa::rosad
