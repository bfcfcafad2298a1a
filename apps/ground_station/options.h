#pragma once
// The Ground Station's command line, apart from main() so that tests parse it too.

#include <QSettings>
#include <QStringList>

#include <optional>

#include "rosa/ground_station_control/controller.h"

namespace rosa::ground_station {

struct Options {
    ConnectionSettings settings;
    bool connect = false;
};

// Parses `arguments` (argv as given, program name first) over `remembered`: an option
// given replaces the remembered value. Empty with `error` set on a usage error.
// Call it on a copy of argv taken BEFORE QApplication exists: Qt's xcb platform takes
// "-name NAME" and "--name NAME" out of argv for itself (the X11 instance name), so the
// parser would never see --name.
std::optional<Options> parseOptions(const QStringList& arguments,
                                    const ConnectionSettings& remembered, QString& error);

}  // namespace rosa::ground_station
