// PTU Control: the operator's window for the pan-tilt unit (thesis 3.1.2, Figure 17).

#include <QApplication>
#include <QComboBox>
#include <QCommandLineParser>
#include <QHBoxLayout>
#include <QPushButton>
#include <QVBoxLayout>
#include <QWidget>

#include "rosa/ptu_control/ptu_controller.h"
#include "rosa/ptu_widgets/ptu_panel.h"

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("ROSA"));
    QApplication::setApplicationName(QStringLiteral("PTU Control"));

    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral("PTU Control: drive a PTU-46 pan-tilt unit"));
    parser.addHelpOption();
    QCommandLineOption portOption(
        QStringLiteral("port"), QStringLiteral("Connect to PATH at start"), QStringLiteral("PATH"));
    parser.addOption(portOption);
    parser.process(app);

    rosa::ptu::PtuController controller;
    QWidget window;
    auto* panel = new rosa::ptu::PtuPanel(&controller);
    auto* close = new QPushButton(QStringLiteral("Close"));
    QObject::connect(close, &QPushButton::clicked, &window, &QWidget::close);
    panel->buttonRow()->addWidget(close);
    auto* layout = new QVBoxLayout(&window);
    layout->addWidget(panel);
    // The state in the title, so that it shows in the task bar too.
    auto title = [&] {
        QString text = QStringLiteral("PTU Control — ") +
                       rosa::ptu::PtuController::stateText(controller.state());
        if (controller.state() != rosa::ptu::PtuController::State::Disconnected)
            text += QStringLiteral(" — ") + controller.portPath();
        window.setWindowTitle(text);
    };
    QObject::connect(&controller, &rosa::ptu::PtuController::stateChanged, &window, title);
    title();
    window.resize(940, 600);
    window.show();
    if (parser.isSet(portOption)) {
        panel->portBox()->setCurrentText(parser.value(portOption));
        controller.connectTo(parser.value(portOption));
    }
    return app.exec();
}
