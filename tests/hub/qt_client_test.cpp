// The Qt adapter: hub messages and link changes arrive as signals in the Qt event loop.
#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QElapsedTimer>

#include "hub_test_util.h"
#include "rosa/hub_qt/qt_client.h"

namespace rosa::hub {
namespace {

using namespace testing;

QCoreApplication& app() {
    static int argc = 1;
    static char name[] = "test_hub_qt";
    static char* argv[] = {name, nullptr};
    static QCoreApplication instance(argc, argv);
    return instance;
}

// Runs the event loop until `condition` holds or `timeout` passes.
bool processUntil(const std::function<bool()>& condition, int timeoutMs = 5000) {
    QElapsedTimer timer;
    timer.start();
    while (!condition() && timer.elapsed() < timeoutMs) {
        QCoreApplication::processEvents(QEventLoop::AllEvents | QEventLoop::WaitForMoreEvents, 20);
    }
    return condition();
}

TEST(HubQtClient, MessagesArriveAsSignalsInTheEventLoop) {
    app();
    Server server(fastServerOptions());
    server.start();
    auto gui = connectClient(server.port(), "marker-gui");
    auto rover = connectClient(server.port(), "rosad");
    ASSERT_TRUE(gui->subscribe({101, std::nullopt, ""}));
    Filter onlyState;
    onlyState.major = 101;
    hub_qt::QtClient adapter(*gui, onlyState);
    std::vector<Message> received;
    QObject::connect(&adapter, &hub_qt::QtClient::messageReceived,
                     [&](const Message& m) { received.push_back(m); });

    ASSERT_TRUE(rover->publish(101, 0, Message::bytes("rear on"), Delivery::Reliable));
    ASSERT_TRUE(rover->publish(101, 0, Message::bytes("rear off"), Delivery::Reliable));
    ASSERT_EQ(rover->send("marker-gui", 100, 0, Message::bytes("not for the adapter")),
              SendStatus::Queued);
    ASSERT_TRUE(processUntil([&] { return received.size() == 2; }));
    EXPECT_EQ(received[0].payloadText(), "rear on");
    EXPECT_EQ(received[1].payloadText(), "rear off");
    EXPECT_EQ(received[1].senderName, "rosad");
    ASSERT_TRUE(eventually([&] { return gui->pending() == 1; }));
    EXPECT_EQ(gui->tryReceive()->major, 100) << "the filter left other messages in the inbox";
}

TEST(HubQtClient, LinkChangesAreSignalled) {
    app();
    auto server = std::make_unique<Server>(fastServerOptions());
    server->start();
    const std::uint16_t port = server->port();
    auto gui = connectClient(port, "marker-gui");
    hub_qt::QtClient adapter(*gui);
    std::vector<LinkState> states;
    QObject::connect(&adapter, &hub_qt::QtClient::linkStateChanged,
                     [&](LinkState s) { states.push_back(s); });
    server->stop();
    ASSERT_TRUE(processUntil([&] { return !states.empty(); }));
    EXPECT_EQ(states.back(), LinkState::Reconnecting);
    ServerOptions again = fastServerOptions();
    again.listen.port = port;
    server = std::make_unique<Server>(again);
    server->start();
    ASSERT_TRUE(processUntil([&] { return states.back() == LinkState::Connected; }, 10000));
}

}  // namespace
}  // namespace rosa::hub
