// Marker Control: the marker board's LEDs from the ground station, on a serial port or
// through the hub and rosad. docs/operator/marker-control.md.
#include <QApplication>
#include <QCommandLineParser>
#include <QPushButton>
#include <QSettings>
#include <QStandardPaths>

#include <cstdio>

#include "marker_window.h"

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setOrganizationName("ROSA");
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
    // What worked last time, then the options given now.
    QSettings store(
        QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation) + "/settings.ini",
        QSettings::IniFormat);
    controller.load(store);
    controller.rememberIn(&store);
    if (parser.isSet(port)) {
        controller.setMode(rosa::marker_control::MarkerController::Mode::Serial);
        controller.setPort(parser.value(port));
    }
    if (parser.isSet(hub)) {
        const QString value = parser.value(hub);
        const int colon = value.lastIndexOf(':');
        bool ok = false;
        const int hubPort = colon > 0 ? value.mid(colon + 1).toInt(&ok) : 0;
        if (!ok || hubPort < 1 || hubPort > 65535) {
            std::fprintf(stderr, "marker_control: --hub must be HOST:PORT, not '%s'\n",
                         qPrintable(value));
            return 2;
        }
        controller.setMode(rosa::marker_control::MarkerController::Mode::Hub);
        controller.setHubHost(value.left(colon));
        controller.setHubPort(hubPort);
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
