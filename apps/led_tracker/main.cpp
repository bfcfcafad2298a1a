// The LED Tracker (thesis 5.3, Figure 54). docs/operator/led-tracker.md.
//   led_tracker                       real cameras by device id, PTU, hub: chosen in the window
//   led_tracker --sim [--route NAME]  an in-process simulated world (hub, rosad --sim, PTU,
//                                     the lander cameras); prints the hub for other programs
// Without --calib the calibration is the one chosen last, else the installed one
// (defaultCalibrationCandidates); with none the window opens saying so, with a way to
// choose one.

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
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
    const QCommandLineOption calib(
        "calib",
        "The lander's calibration file (default: the one chosen last, else the installed "
        "thesis-lander.yaml).",
        "FILE");
    const QCommandLineOption ptuPort("ptu", "Connect the PTU panel to this port at start.", "PORT");
    const QCommandLineOption replay(
        "replay", "Connect both cameras to this recorded run (a capture set folder).", "DIR");
    const QCommandLineOption secret("secret-file", "Simulation: where the hub's secret is written.",
                                    "FILE");
    const QCommandLineOption drive("drive", "Simulation: drive the route at once.");
    const QCommandLineOption track(
        "track", "Start tracking (P) once the PTU and both cameras are connected.");
    const QCommandLineOption shot("screenshot", "Save a screenshot of the screen and quit.", "PNG");
    const QCommandLineOption shotAfter("screenshot-after", "Seconds before --screenshot.", "S",
                                       "60");
    const QCommandLineOption shotFixes(
        "screenshot-fixes", "Take --screenshot once this many stops are tracked.", "N", "0");
    const QCommandLineOption tab("tab", "Show this system configuration tab (\"PTU\", ...).",
                                 "TITLE");
    parser.addOptions({sim, route, calib, ptuPort, replay, secret, drive, track, shot, shotAfter,
                       shotFixes, tab});
    parser.process(app);

    using rosa::led_tracker_control::LedTrackerController;
    LedTrackerController controller;
    QSettings settings;
    // The calibration: never a reason not to open the window (it says what is missing).
    QString calibProblem;
    if (parser.isSet(calib)) {
        if (!controller.loadCalibrationFile(parser.value(calib)))
            calibProblem = controller.lastError();
    } else {
        const QString last = settings.value("calibration/file").toString();
        if (last.isEmpty() || !QFileInfo::exists(last) || !controller.loadCalibrationFile(last)) {
            const auto candidates = rosa::led_tracker_control::defaultCalibrationCandidates(
                QCoreApplication::applicationDirPath().toStdString());
            if (const auto found = rosa::led_tracker_control::findCalibration(candidates)) {
                if (!controller.loadCalibrationFile(QString::fromStdString(found->string())))
                    calibProblem = controller.lastError();
            } else {
                QStringList looked;
                for (const auto& c : candidates)
                    looked << QString::fromStdString(c.lexically_normal().string());
                calibProblem = QStringLiteral(
                                   "No calibration found (looked for %1). Choose one, "
                                   "or start with --calib FILE.")
                                   .arg(looked.join(QStringLiteral(", ")));
            }
        }
    }
    if (!calibProblem.isEmpty())
        std::fprintf(stderr, "led_tracker: %s\n", calibProblem.toLocal8Bit().constData());
    if (parser.isSet(sim) && !controller.hasCalibration()) {
        calibProblem += QStringLiteral(" The simulation (--sim) needs one: not started.");
    } else if (parser.isSet(sim)) {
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
    if (parser.isSet(ptuPort))
        controller.ptu()->connectTo(parser.value(ptuPort));
    if (parser.isSet(replay)) {
        rosa::led_tracker_control::CameraChoice recorded;
        recorded.kind = rosa::led_tracker_control::CameraChoice::Kind::Replay;
        recorded.replayFolder = parser.value(replay);
        for (auto side :
             {rosa::led_tracker_control::Side::Left, rosa::led_tracker_control::Side::Right})
            if (!controller.connectCamera(side, recorded))
                std::fprintf(stderr, "led_tracker: --replay: %s\n",
                             controller.lastError().toLocal8Bit().constData());
    }
    rosa::led_tracker::MainWindow window(&controller, &settings);
    if (!calibProblem.isEmpty())
        window.setCalibrationProblem(calibProblem);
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
    if (parser.isSet(track)) {
        auto* wait = new QTimer(&window);
        QObject::connect(wait, &QTimer::timeout, &window, [&, wait] {
            if (controller.ptu()->state() != rosa::ptu::PtuController::State::Connected ||
                !controller.cameraConnected(rosa::led_tracker_control::Side::Left) ||
                !controller.cameraConnected(rosa::led_tracker_control::Side::Right))
                return;
            wait->stop();
            window.trackButton()->click();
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
