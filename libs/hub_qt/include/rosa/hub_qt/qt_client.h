#pragma once
// Delivers a rosa::hub::Client's messages and link changes in the Qt event loop: a
// QSocketNotifier watches the client's eventFd(), so GUIs never block on the hub and
// receive on the GUI thread. QtCore only.

#include <QObject>
#include <QSocketNotifier>

#include "rosa/hub/client.h"

Q_DECLARE_METATYPE(rosa::hub::Message)
Q_DECLARE_METATYPE(rosa::hub::LinkState)

namespace rosa::hub_qt {

class QtClient : public QObject {
    Q_OBJECT
  public:
    // `client` must outlive this object. Messages matching `filter` are taken from its inbox
    // and emitted; others stay for the caller's own receive().
    explicit QtClient(hub::Client& client, hub::Filter filter = {}, QObject* parent = nullptr);
    ~QtClient() override;

    hub::Client& client() { return client_; }
    hub::LinkState linkState() const { return lastState_; }

  signals:
    void messageReceived(const rosa::hub::Message& message);
    void linkStateChanged(rosa::hub::LinkState state);

  private:
    void drain();

    hub::Client& client_;
    hub::Filter filter_;
    QSocketNotifier notifier_;
    hub::LinkState lastState_;
};

}  // namespace rosa::hub_qt
