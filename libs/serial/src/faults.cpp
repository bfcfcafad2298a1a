#include <charconv>
#include <stdexcept>

#include "rosa/serial/fault_stream.h"
#include "rosa/serial/faults.h"

namespace rosa::serial {

namespace {

// What a device that was just reset leaves in the line: half a reply, an async stop, noise.
constexpr std::string_view kJunk = "!T!T!P!P*\r\n* 1\x85\xff\x01\r\nTP * Current Ti";

int parseNumber(std::string_view word, std::string_view value) {
    int n = 0;
    const auto [end, err] = std::from_chars(value.data(), value.data() + value.size(), n);
    if (err != std::errc() || end != value.data() + value.size() || n < 0) {
        throw std::invalid_argument("fault '" + std::string(word) + "': '" + std::string(value) +
                                    "' is not a non-negative whole number");
    }
    return n;
}

}  // namespace

FaultPlan parseFaults(const std::string& spec) {
    FaultPlan plan;
    std::string_view rest = spec;
    while (!rest.empty()) {
        const auto comma = rest.find(',');
        std::string_view word = rest.substr(0, comma);
        rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
        while (!word.empty() && word.front() == ' ')
            word.remove_prefix(1);
        while (!word.empty() && word.back() == ' ')
            word.remove_suffix(1);
        if (word.empty())
            continue;
        const auto eq = word.find('=');
        const std::string_view name = word.substr(0, eq);
        const std::string_view value =
            eq == std::string_view::npos ? std::string_view{} : word.substr(eq + 1);
        const bool hasValue = eq != std::string_view::npos;
        if (name == "junk" && !hasValue) {
            plan.junkAtStart = std::string(kJunk);
        } else if (name == "split" && !hasValue) {
            plan.splitReply = true;
        } else if (name == "slow" && hasValue) {
            plan.slowReply = std::chrono::milliseconds(parseNumber(word, value));
        } else if (name == "drop" && hasValue) {
            const int n = parseNumber(word, value);
            if (n < 1)
                throw std::invalid_argument("fault 'drop=N': N must be at least 1");
            plan.dropByteEvery = n;
        } else {
            throw std::invalid_argument("unknown fault '" + std::string(word) +
                                        "' (known: junk, slow=MS, split, drop=N)");
        }
    }
    return plan;
}

FaultStream::FaultStream(ByteStream& out, FaultPlan plan, Clock& clock)
    : out_(out), plan_(std::move(plan)), clock_(clock) {}

void FaultStream::send(std::string_view bytes) {
    if (!junkSent_) {
        junkSent_ = true;
        if (!plan_.junkAtStart.empty())
            out_.write(plan_.junkAtStart);
    }
    if (plan_.dropByteEvery <= 0) {
        out_.write(bytes);
        bytesSent_ += bytes.size();
        return;
    }
    std::string kept;
    kept.reserve(bytes.size());
    for (const char c : bytes) {
        ++bytesSent_;
        if (bytesSent_ % static_cast<std::uint64_t>(plan_.dropByteEvery) != 0)
            kept.push_back(c);
    }
    if (!kept.empty())
        out_.write(kept);
}

void FaultStream::write(std::string_view bytes) {
    std::lock_guard lock(mutex_);
    if (plan_.slowReply.count() > 0)
        clock_.sleepFor(plan_.slowReply);
    if (plan_.splitReply && bytes.size() > 1) {
        const std::size_t half = bytes.size() / 2;
        send(bytes.substr(0, half));
        clock_.sleepFor(std::chrono::milliseconds(60));
        send(bytes.substr(half));
        return;
    }
    send(bytes);
}

void FaultStream::writeImmediate(std::string_view bytes) {
    std::lock_guard lock(mutex_);
    send(bytes);
}

std::string FaultStream::read(std::size_t maxBytes, std::chrono::milliseconds timeout) {
    return out_.read(maxBytes, timeout);
}

void FaultStream::discardInput() {
    out_.discardInput();
}

std::string FaultStream::description() const {
    return out_.description() + " with faults";
}

void FaultStream::rearmJunk() {
    std::lock_guard lock(mutex_);
    junkSent_ = false;
}

}  // namespace rosa::serial
