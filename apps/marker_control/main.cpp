// Marker Control: the marker board's LEDs from the ground station, on a serial port or
// through the hub and rosad. docs/operator/marker-control.md.
#include <QApplication>
#include <QCommandLineParser>
#include <QPushButton>

#include "marker_window.h"

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setApplicationName("Marker Control");
    QCommandLineParser parser;
    parser.setApplicationDescription("Marker Control: the ROSA marker board's LEDs");
    parser.addHelpOption();
    const QCommandLineOption port("port", "Serial port to fill in.", "PATH");
    const QCommandLineOption hub("hub", "Use the hub at HOST:PORT (through rosad).", "HOST:PORT");
    const QCommandLineOption secret("secret-file", "The hub's secret file.", "FILE");
    const QCommandLineOption connectNow("connect", "Connect at start.");
    parser.addOptions({port, hub, secret, connectNow});
    parser.process(app);

    rosa::marker_control::MarkerController controller;
    if (parser.isSet(port)) {
        controller.setPort(parser.value(port));
    }
    if (parser.isSet(hub)) {
        const QString value = parser.value(hub);
        const int colon = value.lastIndexOf(':');
        controller.setMode(rosa::marker_control::MarkerController::Mode::Hub);
        controller.setHubHost(value.left(colon));
        controller.setHubPort(value.mid(colon + 1).toInt());
    }
    if (parser.isSet(secret)) {
        controller.setSecretFile(parser.value(secret));
    }
    rosa::marker_control::MarkerWindow window(controller);
    window.show();
    if (parser.isSet(connectNow)) {
        window.connectButton()->click();
    }
    return app.exec();
}
