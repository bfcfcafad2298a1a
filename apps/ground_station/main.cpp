// Ground Station: the operator's window for driving ROSA through the hub (docs/operator/
// ground-station.md). Options pre-fill the connection dialog; --connect connects at start.
#include <QApplication>
#include <QCommandLineParser>
#include <QTimer>

#include "main_window.h"

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setApplicationName("ground_station");
    QCommandLineParser parser;
    parser.setApplicationDescription("ROSA Ground Station: drive the rover through the hub");
    parser.addHelpOption();
    parser.addOption({"hub", "The hub, HOST:PORT.", "endpoint", "127.0.0.1:5600"});
    parser.addOption({"secret-file", "The deployment's hub secret file.", "file"});
    parser.addOption({"name", "This program's hub module name.", "name", "ground-station"});
    parser.addOption({"rover", "The rover daemon's hub module name.", "name", "rosad"});
    parser.addOption({"connect", "Connect (and link to the rover) at start."});
    parser.process(app);

    rosa::ground_station::ConnectionSettings settings;
    const QString hub = parser.value("hub");
    const int colon = hub.lastIndexOf(':');
    bool portOk = false;
    const int port = colon > 0 ? hub.mid(colon + 1).toInt(&portOk) : 0;
    if (!portOk || port < 1 || port > 65535) {
        fprintf(stderr, "ground_station: --hub must be HOST:PORT, not '%s'\n", qPrintable(hub));
        return 2;
    }
    settings.host = hub.left(colon);
    settings.port = static_cast<quint16>(port);
    settings.secretFile = parser.value("secret-file");
    settings.name = parser.value("name");
    settings.rover = parser.value("rover");

    rosa::ground_station::Controller controller;
    rosa::ground_station::MainWindow window(controller);
    window.resize(1180, 820);
    window.show();
    if (parser.isSet("connect")) {
        controller.setSettings(settings);
        QTimer::singleShot(0, [&] {
            if (controller.connectToHub(settings))
                controller.linkRover();
        });
    } else {
        controller.setSettings(settings);  // pre-fills the connection dialog
    }
    return app.exec();
}
