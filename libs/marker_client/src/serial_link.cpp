#include "rosa/marker_client/serial_link.h"

namespace rosa::marker_client {

SerialMarkerLink::SerialMarkerLink(SerialLinkOptions options, Clock& clock)
    : options_(std::move(options)), clock_(clock) {}

SerialMarkerLink::~SerialMarkerLink() {
    close();
}

void SerialMarkerLink::open() {
    close();
    marker::BoardWorker::Opener opener = options_.opener;
    if (!opener) {
        opener = [port = options_.port, baud = options_.baud, driver = options_.driver] {
            return marker::MarkerBoard::open(port, baud, driver);
        };
    }
    std::unique_ptr<marker::MarkerBoard> board;
    marker::BoardEvent first;
    try {
        board = opener();
        board->identify();
        first.leds = board->status();
    } catch (const std::exception& error) {
        throw LinkError("No marker board on " + options_.port + " at " +
                        std::to_string(options_.baud) + " baud: " + error.what());
    }
    first.kind = marker::BoardEvent::Kind::State;
    first.boardOk = true;
    first.port = options_.port;
    post(std::move(first));

    marker::WorkerOptions worker;
    worker.port = options_.port;
    worker.baud = options_.baud;
    worker.driver = options_.driver;
    worker.statusPeriod = options_.statusPeriod;
    worker.reportEveryStatus = true;  // every poll is a sign of life (statePeriod())
    // The worker starts with the board that just answered, and reopens the port after.
    auto opened = std::make_shared<std::unique_ptr<marker::MarkerBoard>>(std::move(board));
    worker_ = std::make_unique<marker::BoardWorker>(
        worker, clock_, [opened, opener]() -> std::unique_ptr<marker::MarkerBoard> {
            if (*opened)
                return std::move(*opened);
            return opener();
        });
    marker::BoardWorker* running = worker_.get();
    auto handOver = [this, running] {
        std::lock_guard lock(handOver_);  // one batch at a time keeps them in order
        for (marker::BoardEvent& event : running->takeEvents())
            post(std::move(event));
    };
    running->setNotify(handOver);
    handOver();  // what it reported before it could tell us
}

void SerialMarkerLink::close() {
    worker_.reset();  // joins its thread; the board keeps its LEDs as they are
}

std::string SerialMarkerLink::silenceHint() const {
    return "The board stopped answering on " + options_.port + ".";
}

void SerialMarkerLink::send(const marker::BoardRequest& request) {
    if (!worker_) {
        marker::BoardEvent failed;
        failed.kind = marker::BoardEvent::Kind::Result;
        failed.id = request.id;
        failed.ok = false;
        failed.error = "the serial link to " + options_.port + " is not open";
        post(std::move(failed));
        return;
    }
    worker_->submit(request);
}

void SerialMarkerLink::apply(rosa::Led led, bool on, std::optional<int> brightness) {
    if (!worker_)
        throw LinkError("marker board: the serial link to " + options_.port + " is not open");
    const marker::BoardRequest request = setRequest(led, on, brightness);
    worker_->submit(request);
    const auto result = awaitResult(request.id, options_.timeout);
    if (!result)
        throw LinkError("marker board: no answer on " + options_.port + " in time");
    if (!result->ok)
        throw LinkError(std::string("marker board refused ") + rosa::ledName(led) + ": " +
                        result->error);
}

}  // namespace rosa::marker_client
