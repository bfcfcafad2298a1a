// Ground Station: the operator's window for driving ROSA through the hub (docs/operator/
// ground-station.md). Options pre-fill the connection dialog over what was remembered;
// --connect connects at start.
#include <QApplication>
#include <QScreen>
#include <QSettings>
#include <QStandardPaths>
#include <QTimer>

#include <cstdio>

#include "main_window.h"
#include "options.h"

int main(int argc, char** argv) {
    // Taken before QApplication, which removes "--name NAME" from argv under X11.
    QStringList arguments;
    for (int i = 0; i < argc; ++i)
        arguments << QString::fromLocal8Bit(argv[i]);
    QApplication app(argc, argv);
    QApplication::setOrganizationName("ROSA");
    QApplication::setApplicationName("ground_station");
    QSettings store(
        QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation) + "/settings.ini",
        QSettings::IniFormat);
    QString error;
    const auto options = rosa::ground_station::parseOptions(
        arguments, rosa::ground_station::ConnectionSettings::load(store), error);
    if (!options) {
        const bool help = arguments.contains("--help") || arguments.contains("-h");
        std::fprintf(help ? stdout : stderr, "%s%s\n",
                     help ? "" : "ground_station: ", qPrintable(error));
        return help ? 0 : 2;
    }

    rosa::ground_station::Controller controller;
    controller.rememberIn(&store);
    controller.setSettings(options->settings);  // pre-fills the connection dialog
    rosa::ground_station::MainWindow window(controller);
    // Fits a 1280x800 screen with its panel and title bar; the controls scroll if need be.
    const QRect screen = QGuiApplication::primaryScreen()->availableGeometry();
    window.resize(std::min(1180, screen.width() - 20), std::min(720, screen.height() - 40));
    window.show();
    if (options->connect) {
        QTimer::singleShot(0, [&] {
            if (controller.connectToHub(options->settings))
                controller.linkRover();
        });
    }
    return app.exec();
}
