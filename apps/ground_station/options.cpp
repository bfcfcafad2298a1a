#include "options.h"

#include <QCommandLineParser>

namespace rosa::ground_station {

std::optional<Options> parseOptions(const QStringList& arguments,
                                    const ConnectionSettings& remembered, QString& error) {
    QCommandLineParser parser;
    parser.setApplicationDescription("ROSA Ground Station: drive the rover through the hub");
    parser.addHelpOption();
    parser.addOption({"hub", "The hub, HOST:PORT (default: the last one used).", "endpoint"});
    parser.addOption({"secret-file", "The deployment's hub secret file.", "file"});
    parser.addOption({"name", "This program's hub module name.", "name"});
    parser.addOption({"rover", "The rover daemon's hub module name.", "name"});
    parser.addOption({"connect", "Connect (and link to the rover) at start."});
    if (!parser.parse(arguments)) {
        error = parser.errorText();
        return std::nullopt;
    }
    if (parser.isSet("help")) {
        error = parser.helpText();
        return std::nullopt;
    }
    if (!parser.positionalArguments().isEmpty()) {
        error = "unexpected argument '" + parser.positionalArguments().front() + "'";
        return std::nullopt;
    }
    Options o;
    o.settings = remembered;
    if (parser.isSet("hub")) {
        const QString hub = parser.value("hub");
        const int colon = hub.lastIndexOf(':');
        bool portOk = false;
        const int port = colon > 0 ? hub.mid(colon + 1).toInt(&portOk) : 0;
        if (!portOk || port < 1 || port > 65535) {
            error = "--hub must be HOST:PORT, not '" + hub + "'";
            return std::nullopt;
        }
        o.settings.host = hub.left(colon);
        o.settings.port = static_cast<quint16>(port);
    }
    if (parser.isSet("secret-file"))
        o.settings.secretFile = parser.value("secret-file");
    if (parser.isSet("name"))
        o.settings.name = parser.value("name");
    if (parser.isSet("rover"))
        o.settings.rover = parser.value("rover");
    if (o.settings.name.trimmed().isEmpty() || o.settings.rover.trimmed().isEmpty()) {
        error = "--name and --rover must not be empty";
        return std::nullopt;
    }
    o.connect = parser.isSet("connect");
    return o;
}

}  // namespace rosa::ground_station
