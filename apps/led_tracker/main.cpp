// The LED Tracker (thesis 5.3, Figure 54). docs/operator/led-tracker.md.
//   led_tracker                       real cameras by device id, PTU, hub: chosen in the window
//   led_tracker --sim [--route NAME]  an in-process simulated world (hub, rosad --sim, PTU,
//                                     the lander cameras); prints the hub for other programs

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QElapsedTimer>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QStandardPaths>
#include <QTimer>

#include <cstdio>
#include <iostream>

#include "main_window.h"
#include "rosa/calib/calibration.h"
#include "rosa/mission/routes.h"
#include "rosa/mission/sim_world.h"
#include "rosa/ptu_control/ptu_controller.h"

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setOrganizationName("ROSA");
    QApplication::setApplicationName("led_tracker");
    QCommandLineParser parser;
    parser.setApplicationDescription(
        "ROSA LED Tracker: both lander cameras, the PTU, the marker "
        "board and the stereo fixes of the rover in one window.");
    parser.addHelpOption();
    const QCommandLineOption sim("sim", "Start an in-process simulated world and connect to it.");
    const QCommandLineOption route("route", "Simulation: the route the rover starts on and drives.",
                                   "NAME", "short");
    const QCommandLineOption calib("calib", "The lander's calibration file.", "FILE",
                                   "data/calib/thesis-lander.yaml");
    const QCommandLineOption secret("secret-file", "Simulation: where the hub's secret is written.",
                                    "FILE");
    const QCommandLineOption drive("drive", "Simulation: drive the route at once.");
    const QCommandLineOption shot("screenshot", "Save a screenshot of the screen and quit.", "PNG");
    const QCommandLineOption shotAfter("screenshot-after", "Seconds before --screenshot.", "S",
                                       "60");
    const QCommandLineOption shotFixes(
        "screenshot-fixes", "Take --screenshot once this many stops are tracked.", "N", "0");
    const QCommandLineOption tab("tab", "Show this system configuration tab (\"PTU\", ...).",
                                 "TITLE");
    parser.addOptions({sim, route, calib, secret, drive, shot, shotAfter, shotFixes, tab});
    parser.process(app);

    using rosa::led_tracker_control::LedTrackerController;
    LedTrackerController controller;
    try {
        controller.setCalibration(rosa::calib::loadCalibration(parser.value(calib).toStdString()));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "led_tracker: calibration: %s\n", e.what());
        return 1;
    }
    QSettings settings;
    if (parser.isSet(sim)) {
        try {
            const auto r = rosa::mission::routeByName(parser.value(route).toStdString());
            QString secretPath = parser.value(secret);
            if (secretPath.isEmpty())
                secretPath = QDir::temp().filePath(QStringLiteral("rosa-led-tracker-%1.secret")
                                                       .arg(QApplication::applicationPid()));
            controller.startSimulation(r, secretPath.toStdString());
            std::cout << "led_tracker --sim: hub " << controller.hubAddress().toStdString()
                      << ", secret file " << secretPath.toStdString() << ", PTU "
                      << controller.simWorld()->ptuDevice() << "\n"
                      << "  Ground Station:  ground_station --hub "
                      << controller.hubAddress().toStdString() << " --secret-file "
                      << secretPath.toStdString() << "\n"
                      << "  Marker Control:  marker_control --hub "
                      << controller.hubAddress().toStdString() << " --secret-file "
                      << secretPath.toStdString() << std::endl;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "led_tracker: --sim: %s\n", e.what());
            return 1;
        }
    }
    rosa::led_tracker::MainWindow window(&controller, &settings);
    window.selectRoute(parser.value(route));
    if (parser.isSet(tab))
        window.showConfigTab(parser.value(tab));
    window.resize(1280, 800);
    window.show();
    if (parser.isSet(drive)) {
        // Once the PTU answers (startSimulation pointed it at the rover).
        auto* wait = new QTimer(&window);
        QObject::connect(wait, &QTimer::timeout, &window, [&, wait] {
            if (controller.ptu()->state() != rosa::ptu::PtuController::State::Connected ||
                !controller.hubConnected())
                return;
            wait->stop();
            window.driveButton()->click();
        });
        wait->start(500);
    }
    if (parser.isSet(shot)) {
        const QString file = parser.value(shot);
        const int minStops = parser.value(shotFixes).toInt();
        auto* poll = new QTimer(&window);
        QElapsedTimer since;
        since.start();
        const qint64 limitMs = static_cast<qint64>(parser.value(shotAfter).toDouble() * 1000);
        QObject::connect(poll, &QTimer::timeout, &window, [&, file, minStops, limitMs, since] {
            if (controller.stopsTracked() < minStops && since.elapsed() < limitMs)
                return;
            QApplication::primaryScreen()->grabWindow(0).save(file);
            std::fprintf(stderr, "led_tracker: screenshot %s: PTU pan %.1f tilt %.1f; %s\n",
                         file.toLocal8Bit().constData(), controller.ptu()->panDeg(),
                         controller.ptu()->tiltDeg(),
                         controller.lastProblem().toLocal8Bit().constData());
            QApplication::quit();
        });
        poll->start(250);
    }
    return QApplication::exec();
}
