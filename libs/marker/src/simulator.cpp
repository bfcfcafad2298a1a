#include "rosa/marker/simulator.h"

#include <spdlog/spdlog.h>

namespace rosa::marker {

BoardSimulator::BoardSimulator(serial::ByteStream& line, Clock& clock, SimulatorOptions options)
    : line_(line, options.faults, clock), clock_(clock), options_(std::move(options)) {}

int BoardSimulator::poll(std::chrono::milliseconds timeout) {
    const std::string bytes = line_.read(64, timeout);
    int answered = 0;
    for (const LineAssembler::Line& received : assembler_.feed(bytes)) {
        if (received.text.empty() && !received.overflowed) {
            continue;  // a bare CR resynchronises the host and the board: no reply
        }
        Reply reply;
        {
            std::lock_guard lock(mutex_);
            reply = received.overflowed ? Reply{ErrorReply{ErrorCode::TooLong}}
                                        : model_.applyLine(received.text);
        }
        const std::string replyBytes = encodeReply(reply);
        if (options_.paceLine) {
            // The pty moved the bytes at once; a 2400 baud line would still be carrying
            // the command in and the reply out.
            clock_.sleepFor(kByteTime *
                            static_cast<long>(received.text.size() + 1 + replyBytes.size()));
        }
        spdlog::debug("marker-sim: \"{}\" -> \"{}\"", quoteBytes(received.text),
                      quoteBytes(replyBytes));
        // Counted before the reply goes out: the host may read the reply and look at the
        // count before this thread runs again (a test asserting on it raced before).
        ++answered;
        ++answered_;
        line_.write(replyBytes);
    }
    return answered;
}

BoardState BoardSimulator::state() const {
    std::lock_guard lock(mutex_);
    return model_.state();
}

PtyBoardSimulator::PtyBoardSimulator(std::optional<std::filesystem::path> link,
                                     SimulatorOptions options, Clock* clock)
    : pty_(std::move(link)),
      simulator_(pty_.master(), clock ? *clock : SteadyClock::instance(), std::move(options)) {
    thread_ = std::thread([this] {
        try {
            while (!stop_.load()) {
                simulator_.poll(std::chrono::milliseconds(20));
            }
        } catch (const std::exception& error) {
            spdlog::error("marker-sim: stopped: {}", error.what());
        }
    });
}

PtyBoardSimulator::~PtyBoardSimulator() {
    stop_.store(true);
    thread_.join();
}

}  // namespace rosa::marker
