// `rosa hubctl`: the hub from the shell, for operators, scripts and tests.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "hub_commands.h"
#include "rosa/core/atomic_file.h"
#include "rosa/core/log.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"
#include "rosa/hub_program/hub_program.h"

namespace rosa::cli {

namespace {

struct CtlArgs {
    std::string hub = "127.0.0.1:5600";
    std::string secretFile;
    std::string name;
    double timeout = 3;
};

struct PayloadArgs {
    std::uint16_t major = 0;
    std::uint16_t minor = 0;
    std::string data;
    std::string file;
    std::string delivery;
};

std::atomic<bool> interrupted{false};

bool isUtf8(const std::vector<std::uint8_t>& bytes) {
    std::size_t i = 0;
    while (i < bytes.size()) {
        const std::uint8_t c = bytes[i];
        std::size_t extra = 0;
        std::uint32_t cp = 0;
        if (c < 0x80) {
            ++i;
            continue;
        } else if ((c & 0xE0) == 0xC0) {
            extra = 1;
            cp = c & 0x1F;
        } else if ((c & 0xF0) == 0xE0) {
            extra = 2;
            cp = c & 0x0F;
        } else if ((c & 0xF8) == 0xF0) {
            extra = 3;
            cp = c & 0x07;
        } else {
            return false;
        }
        if (i + extra >= bytes.size())
            return false;
        for (std::size_t k = 1; k <= extra; ++k) {
            if ((bytes[i + k] & 0xC0) != 0x80)
                return false;
            cp = (cp << 6) | (bytes[i + k] & 0x3F);
        }
        const std::uint32_t minimum[] = {0, 0x80, 0x800, 0x10000};
        if (cp < minimum[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
        i += extra + 1;
    }
    return true;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
        out += table[v >> 18];
        out += table[(v >> 12) & 63];
        out += table[(v >> 6) & 63];
        out += table[v & 63];
    }
    if (i + 1 == bytes.size()) {
        const std::uint32_t v = bytes[i] << 16;
        out += table[v >> 18];
        out += table[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == bytes.size()) {
        const std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8);
        out += table[v >> 18];
        out += table[(v >> 12) & 63];
        out += table[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

// A flag of seconds, checked as used (the hub's own rule: finite, at most 24 h, at least
// 1 ms once converted; 1e308 or nan would not fit, 1e-300 would be 0).
Duration secondsFlag(const std::string& flag, double seconds) {
    try {
        return hub_program::secondsOption(flag, seconds);
    } catch (const hub_program::UsageError& e) {
        throw UsageError(e.what());
    }
}

// `reconnect`: a long-running command (subscribe) comes back after a hub restart and the
// client library replays its subscription; one-shot commands fail instead.
std::unique_ptr<hub::Client> connect(const CtlArgs& args, bool reconnect = false) {
    initLogging("rosa hubctl", "warn");
    hub::ClientOptions options;
    try {
        options.hub = parseEndpoint(args.hub);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--hub: ") + e.what());
    }
    options.connectTimeout = secondsFlag("--timeout", args.timeout);
    options.requestTimeout = options.connectTimeout;
    options.secret = hub::readSecretFile(args.secretFile);
    options.moduleName = args.name.empty() ? "hubctl-" + std::to_string(getpid()) : args.name;
    options.autoReconnect = reconnect;
    try {
        auto client = std::make_unique<hub::Client>(options);
        client->connect();
        return client;
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--name: ") + e.what());
    }
}

std::vector<std::uint8_t> payloadOf(const PayloadArgs& p) {
    if (!p.data.empty() && !p.file.empty())
        throw UsageError("give --data or --file, not both");
    if (!p.file.empty()) {
        const std::string content = readFile(p.file);
        return std::vector<std::uint8_t>(content.begin(), content.end());
    }
    return hub::Message::bytes(p.data);
}

hub::Delivery deliveryOf(const std::string& text, hub::Delivery fallback) {
    if (text.empty())
        return fallback;
    if (text == "reliable")
        return hub::Delivery::Reliable;
    if (text == "latest-only")
        return hub::Delivery::LatestOnly;
    throw UsageError("--delivery must be 'reliable' or 'latest-only', not '" + text + "'");
}

const char* roleName(hub::Service::Role role) {
    return role == hub::Service::Role::Provides ? "provides" : "accepts";
}

int runList(const CtlArgs& args, bool json) {
    auto client = connect(args);
    const auto modules = client->listModules();
    if (json) {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& m : modules) {
            nlohmann::json services = nlohmann::json::array();
            for (const auto& s : m.services) {
                services.push_back({{"major", s.major},
                                    {"minor", s.minor},
                                    {"role", roleName(s.role)},
                                    {"description", s.description}});
            }
            list.push_back({{"name", m.name}, {"id", m.id}, {"services", services}});
        }
        printJson({{"modules", list}});
        return 0;
    }
    std::cout << std::left << std::setw(6) << "ID" << std::setw(24) << "NAME"
              << "SERVICES\n";
    for (const auto& m : modules) {
        std::ostringstream services;
        for (const auto& s : m.services) {
            services << (services.tellp() > 0 ? ", " : "") << roleName(s.role) << " " << s.major
                     << "/" << s.minor << (s.description.empty() ? "" : " (" + s.description + ")");
        }
        std::cout << std::left << std::setw(6) << m.id << std::setw(24) << m.name
                  << (services.str().empty() ? "-" : services.str()) << "\n";
    }
    return 0;
}

int runStats(const CtlArgs& args, bool json) {
    auto client = connect(args);
    const nlohmann::json stats = client->hubStats();
    if (json) {
        printJson(stats);
        return 0;
    }
    const auto& totals = stats["totals"];
    std::cout << "hub on port " << stats["port"] << ", up " << std::fixed << std::setprecision(1)
              << stats["uptime_s"].get<double>() << " s, " << stats["modules"] << " modules\n"
              << "messages in " << totals["messages_in"] << ", frames out " << totals["frames_out"]
              << "; drops: latest-only replaced " << totals["dropped_latest_only"]
              << ", queue full " << totals["rejected_queue_full"] << ", reliable publish dropped "
              << totals["dropped_reliable_publish"] << ", no such target "
              << totals["no_such_target"] << "\n";
    // The hub's memory budget (docs/hub-protocol.md): what it holds against it, in MiB.
    const auto& memory = stats["memory"];
    auto mib = [](const nlohmann::json& bytes) {
        return static_cast<double>(bytes.get<std::uint64_t>()) / (1024.0 * 1024.0);
    };
    std::cout << "memory " << mib(memory["held_bytes"]) << " of " << mib(memory["budget_bytes"])
              << " MiB (peak " << mib(memory["peak_bytes"])
              << "); over budget: latest-only dropped " << memory["dropped_latest_only"]
              << ", connections shed " << memory["connections_shed"] << "\n";
    std::cout << std::left << std::setw(6) << "ID" << std::setw(20) << "NAME" << std::right
              << std::setw(9) << "QUEUED" << std::setw(10) << "IN/s" << std::setw(10) << "OUT/s"
              << std::setw(10) << "DROPPED" << std::setw(10) << "REFUSED"
              << "\n";
    for (const auto& m : stats["per_module"]) {
        std::cout << std::left << std::setw(6) << m["id"].get<std::uint32_t>() << std::setw(20)
                  << m["name"].get<std::string>() << std::right << std::setw(9)
                  << m["queued_reliable"].get<int>() + m["queued_latest_only"].get<int>()
                  << std::setw(10) << std::setprecision(1) << m["rate_in_per_s"].get<double>()
                  << std::setw(10) << m["rate_out_per_s"].get<double>() << std::setw(10)
                  << m["dropped_latest_only"].get<std::uint64_t>() +
                         m["dropped_reliable_publish"].get<std::uint64_t>()
                  << std::setw(10) << m["rejected_queue_full"].get<std::uint64_t>() << "\n";
    }
    return 0;
}

int runPing(const CtlArgs& args, const std::string& target, int count, bool json) {
    auto client = connect(args);
    nlohmann::json rtts = nlohmann::json::array();
    int answered = 0;
    for (int i = 0; i < count; ++i) {
        const auto rtt = client->ping(target, secondsFlag("--timeout", args.timeout));
        if (rtt) {
            ++answered;
            rtts.push_back(toSeconds(*rtt) * 1000.0);
            if (!json) {
                std::cout << target << ": " << std::fixed << std::setprecision(3)
                          << toSeconds(*rtt) * 1000.0 << " ms\n";
            }
        } else if (!json) {
            std::cout << target << ": no answer\n";
        }
    }
    if (json)
        printJson({{"target", target}, {"rtt_ms", rtts}, {"answered", answered}});
    if (answered == 0) {
        std::cerr << "rosa hubctl: no module '" << target << "' answered\n";
        return 1;
    }
    return 0;
}

int runSend(const CtlArgs& args, const std::string& to, const PayloadArgs& p, bool json) {
    const auto payload = payloadOf(p);
    const auto delivery = deliveryOf(p.delivery, hub::Delivery::Reliable);
    const bool numeric = !to.empty() && to.find_first_not_of("0123456789") == std::string::npos;
    // An ID is 1..0xFFFFFFFF: 4294967297 must not become ID 1, nor 0 "none".
    hub::ModuleId id = hub::kNoModule;
    if (numeric) {
        try {
            id = static_cast<hub::ModuleId>(hub_program::countOption("--to", to, 1, 0xFFFFFFFFu));
        } catch (const hub_program::UsageError& e) {
            throw UsageError(e.what());
        }
    }
    auto client = connect(args);
    const hub::SendStatus status = numeric ? client->send(id, p.major, p.minor, payload, delivery)
                                           : client->send(to, p.major, p.minor, payload, delivery);
    if (json) {
        printJson({{"to", to},
                   {"status", hub::toString(status)},
                   {"queued", status == hub::SendStatus::Queued}});
    } else {
        std::cout << "to " << to << ": " << hub::toString(status) << "\n";
    }
    if (status != hub::SendStatus::Queued) {
        std::cerr << "rosa hubctl: message to '" << to << "' not queued: " << hub::toString(status)
                  << "\n";
        return 1;
    }
    return 0;
}

int runPublish(const CtlArgs& args, const PayloadArgs& p, bool json) {
    const auto payload = payloadOf(p);
    const auto delivery = deliveryOf(p.delivery, hub::Delivery::Reliable);
    auto client = connect(args);
    if (!client->publish(p.major, p.minor, payload, delivery)) {
        std::cerr << "rosa hubctl: publish failed: not connected\n";
        return 1;
    }
    // A ping to the hub answers after the hub has routed everything sent before it.
    if (!client->ping("", secondsFlag("--timeout", args.timeout))) {
        std::cerr << "rosa hubctl: the hub did not confirm the publish\n";
        return 1;
    }
    if (json) {
        printJson({{"published", true},
                   {"major", p.major},
                   {"minor", p.minor},
                   {"bytes", payload.size()}});
    } else {
        std::cout << "published " << payload.size() << " bytes as " << p.major << "/" << p.minor
                  << "\n";
    }
    return 0;
}

int runSubscribe(const CtlArgs& args, std::uint16_t major, const std::optional<int>& minor,
                 const std::string& from, int count, double waitSeconds) {
    if (minor && (*minor < 0 || *minor > 65535))
        throw UsageError("--minor must be 0..65535");
    if (!(waitSeconds >= 0))
        throw UsageError("--wait must be 0 (never) or a number of seconds");
    const Duration wait = waitSeconds > 0 ? secondsFlag("--wait", waitSeconds) : Duration::zero();
    secondsFlag("--timeout", args.timeout);  // refused before anything is opened
    auto client = connect(args, true);
    hub::Subscription subscription{major, std::nullopt, from};
    if (minor)
        subscription.minor = static_cast<std::uint16_t>(*minor);
    if (!client->subscribe(subscription)) {
        std::cerr << "rosa hubctl: the hub did not confirm the subscription\n";
        return 1;
    }
    std::cerr << "rosa hubctl: subscribed to major " << major << std::endl;
    struct sigaction action {};
    action.sa_handler = [](int) { interrupted = true; };
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    const TimePoint deadline =
        SteadyClock::instance().now() + (wait > Duration::zero() ? wait : Duration::max() / 2);
    int printed = 0;
    bool reconnecting = false;
    std::uint64_t reconnectsSeen = client->stats().reconnects;
    while ((count == 0 || printed < count) && !interrupted) {
        if (SteadyClock::instance().now() >= deadline) {
            std::cerr << "rosa hubctl: " << printed << " of " << count
                      << " messages before the time-out\n";
            return 1;
        }
        auto m = client->receive(hub::Filter{}, std::chrono::milliseconds(100));
        // The library reconnects and replays the subscription before it says Connected.
        const hub::LinkState state = client->linkState();
        if (state == hub::LinkState::Disconnected) {
            std::cerr << "rosa hubctl: disconnected from the hub\n";
            return 1;
        }
        if (state == hub::LinkState::Reconnecting && !reconnecting) {
            std::cerr << "rosa hubctl: lost the hub; reconnecting" << std::endl;
        }
        reconnecting = state == hub::LinkState::Reconnecting;
        if (const auto reconnects = client->stats().reconnects; reconnects != reconnectsSeen) {
            reconnectsSeen = reconnects;
            std::cerr << "rosa hubctl: resubscribed to major " << major << std::endl;
        }
        if (!m)
            continue;
        nlohmann::json line;
        line["major"] = m->major;
        line["minor"] = m->minor;
        line["sender"] = m->senderName;
        if (isUtf8(m->payload)) {
            line["data"] = m->payloadText();
        } else {
            line["data_base64"] = base64(m->payload);
        }
        std::cout << line.dump() << std::endl;
        ++printed;
    }
    return 0;
}

}  // namespace

void registerHubctlCommand(CLI::App& app) {
    auto args = std::make_shared<CtlArgs>();
    CLI::App* ctl = app.add_subcommand("hubctl", "Talk to a running hub from the shell");
    ctl->add_option("--hub", args->hub, "The hub's address, HOST:PORT")->capture_default_str();
    ctl->add_option("--secret-file", args->secretFile, "File holding the deployment's secret")
        ->required();
    ctl->add_option("--name", args->name, "Module name to register as (default hubctl-PID)");
    ctl->add_option("--timeout", args->timeout, "Seconds to wait for the hub's answers")
        ->capture_default_str();
    ctl->require_subcommand(1);

    CLI::App* list = ctl->add_subcommand("list", "Modules with name, ID and services");
    bool* listJson = addJsonFlag(list);
    setAction(list, [args, listJson] { return runList(*args, *listJson); });

    CLI::App* stats = ctl->add_subcommand("stats", "Queues, drops and rates per module");
    bool* statsJson = addJsonFlag(stats);
    setAction(stats, [args, statsJson] { return runStats(*args, *statsJson); });

    auto target = std::make_shared<std::string>();
    auto pingCount = std::make_shared<int>(1);
    CLI::App* ping = ctl->add_subcommand("ping", "Round-trip time to a module through the hub");
    ping->add_option("NAME", *target, "Module name")->required();
    ping->add_option("--count", *pingCount, "Pings to send")->check(CLI::PositiveNumber);
    bool* pingJson = addJsonFlag(ping);
    setAction(ping, [args, target, pingCount, pingJson] {
        return runPing(*args, *target, *pingCount, *pingJson);
    });

    auto addPayload = [](CLI::App* cmd, PayloadArgs& p) {
        cmd->add_option("--major", p.major, "Major type (rosa/core/message_types.h)")->required();
        cmd->add_option("--minor", p.minor, "Minor type")->required();
        auto* data = cmd->add_option("--data", p.data, "Payload as text");
        auto* file = cmd->add_option("--file", p.file, "Payload read from a file");
        data->excludes(file);
        cmd->add_option("--delivery", p.delivery, "reliable (default) or latest-only");
    };
    auto sendArgs = std::make_shared<PayloadArgs>();
    auto to = std::make_shared<std::string>();
    CLI::App* send = ctl->add_subcommand("send", "Send a message to one module (name or ID)");
    send->add_option("--to", *to, "Target module name or numeric ID")->required();
    addPayload(send, *sendArgs);
    bool* sendJson = addJsonFlag(send);
    setAction(send,
              [args, to, sendArgs, sendJson] { return runSend(*args, *to, *sendArgs, *sendJson); });

    auto publishArgs = std::make_shared<PayloadArgs>();
    CLI::App* publish = ctl->add_subcommand("publish", "Publish a message to its subscribers");
    addPayload(publish, *publishArgs);
    bool* publishJson = addJsonFlag(publish);
    setAction(publish, [args, publishArgs, publishJson] {
        return runPublish(*args, *publishArgs, *publishJson);
    });

    auto subMajor = std::make_shared<std::uint16_t>(0);
    auto subMinor = std::make_shared<std::optional<int>>();
    auto subFrom = std::make_shared<std::string>();
    auto subCount = std::make_shared<int>(0);
    auto subWait = std::make_shared<double>(0);
    CLI::App* subscribe =
        ctl->add_subcommand("subscribe",
                            "Print messages of a type, one JSON object per line: "
                            "{\"major\", \"minor\", \"sender\", \"data\" | \"data_base64\"}");
    subscribe->add_option("--major", *subMajor, "Major type")->required();
    subscribe->add_option("--minor", *subMinor, "Only this minor type");
    subscribe->add_option("--from", *subFrom, "Only from this module");
    subscribe->add_option("--count", *subCount, "Stop after K messages (0: until interrupted)")
        ->check(CLI::NonNegativeNumber);
    subscribe->add_option("--wait", *subWait, "Give up (exit 1) after this many seconds (0: never)")
        ->check(CLI::NonNegativeNumber);
    addJsonFlag(subscribe);  // accepted for uniformity: the output is always JSON lines
    setAction(subscribe, [args, subMajor, subMinor, subFrom, subCount, subWait] {
        return runSubscribe(*args, *subMajor, *subMinor, *subFrom, *subCount, *subWait);
    });
}

}  // namespace rosa::cli
