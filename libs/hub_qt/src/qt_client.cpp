#include "rosa/hub_qt/qt_client.h"

namespace rosa::hub_qt {

QtClient::QtClient(hub::Client& client, hub::Filter filter, QObject* parent)
    : QObject(parent),
      client_(client),
      filter_(std::move(filter)),
      notifier_(client.eventFd(), QSocketNotifier::Read),
      lastState_(client.linkState()) {
    qRegisterMetaType<rosa::hub::Message>();
    qRegisterMetaType<rosa::hub::LinkState>();
    connect(&notifier_, &QSocketNotifier::activated, this, [this] { drain(); });
}

QtClient::~QtClient() {
    notifier_.setEnabled(false);
}

void QtClient::drain() {
    // Reset the fd first: anything arriving while we drain signals it again.
    client_.clearEvents();
    const hub::LinkState state = client_.linkState();
    if (state != lastState_) {
        lastState_ = state;
        emit linkStateChanged(state);
    }
    while (auto message = client_.tryReceive(filter_))
        emit messageReceived(*message);
}

}  // namespace rosa::hub_qt
