// ROSA Vision: the rover camera's images through the hub (thesis Figure 43).
// docs/operator/rosa-vision.md.
#include <QApplication>
#include <QCommandLineParser>
#include <QPushButton>

#include <cstdio>

#include "vision_window.h"

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setOrganizationName("ROSA");
    QApplication::setApplicationName("ROSA Vision");
    QCommandLineParser parser;
    parser.setApplicationDescription("ROSA Vision: the rover camera's images through the hub");
    parser.addHelpOption();
    const QCommandLineOption hub("hub", "The hub, HOST:PORT.", "HOST:PORT");
    const QCommandLineOption secret("secret-file", "The hub's secret file.", "FILE");
    const QCommandLineOption connectNow("connect", "Connect at start.");
    const QCommandLineOption startNow("start", "Connect and start receiving at start.");
    parser.addOptions({hub, secret, connectNow, startNow});
    parser.process(app);

    // What was used last time (QSettings), then the options given now.
    rosa::vision::VisionController controller;
    if (parser.isSet(hub)) {
        const QString value = parser.value(hub);
        const int colon = value.lastIndexOf(':');
        bool ok = false;
        const int port = colon > 0 ? value.mid(colon + 1).toInt(&ok) : 0;
        if (!ok || port < 1 || port > 65535) {
            std::fprintf(stderr, "rosa_vision: --hub must be HOST:PORT, not '%s'\n",
                         qPrintable(value));
            return 2;
        }
        controller.setHubHost(value.left(colon));
        controller.setHubPort(port);
    }
    if (parser.isSet(secret))
        controller.setSecretFile(parser.value(secret));
    rosa::vision::VisionWindow window(controller);
    window.resize(1180, 680);  // fits a 1280x800 screen with a title bar and a panel
    window.show();
    if (parser.isSet(connectNow) || parser.isSet(startNow))
        window.connectButton()->click();
    if (parser.isSet(startNow) && controller.isConnected())
        window.startButton()->click();
    return app.exec();
}
