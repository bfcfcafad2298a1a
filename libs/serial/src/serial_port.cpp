// Real serial ports through libserialport, and the choice between it and termios.

#include <libserialport.h>

#include <filesystem>
#include <system_error>

#include "fd_stream.h"
#include "rosa/serial/byte_stream.h"

namespace rosa::serial {

std::string SerialSettings::toString() const {
    const char parityLetter = parity == Parity::None ? 'N' : parity == Parity::Odd ? 'O' : 'E';
    std::string flowText = flow == FlowControl::None      ? "no flow control"
                           : flow == FlowControl::XonXoff ? "XON/XOFF"
                                                          : "RTS/CTS";
    return std::to_string(baud) + " " + std::to_string(dataBits) + parityLetter +
           std::to_string(stopBits) + ", " + flowText;
}

SerialSettings ptuSerialSettings() {
    return SerialSettings{};
}

SerialSettings markerSerialSettings() {
    SerialSettings s;
    s.baud = 2400;
    return s;
}

namespace {

std::string lastError() {
    char* message = sp_last_error_message();
    std::string text = message != nullptr ? message : "unknown error";
    sp_free_error_message(message);
    return text;
}

class LibSerialPortStream final : public ByteStream {
  public:
    LibSerialPortStream(sp_port* port, std::string description)
        : port_(port), description_(std::move(description)) {}
    ~LibSerialPortStream() override {
        sp_close(port_);
        sp_free_port(port_);
    }
    LibSerialPortStream(const LibSerialPortStream&) = delete;
    LibSerialPortStream& operator=(const LibSerialPortStream&) = delete;

    void write(std::string_view bytes) override {
        const sp_return r = sp_blocking_write(port_, bytes.data(), bytes.size(), 0);
        if (r < 0 || static_cast<std::size_t>(r) != bytes.size()) {
            throw LinkLostError(description_ + ": link lost while writing (" + lastError() + ")");
        }
    }

    std::string read(std::size_t maxBytes, std::chrono::milliseconds timeout) override {
        std::string out(maxBytes, '\0');
        // 0 would mean "wait forever" to libserialport.
        const auto waitMs = static_cast<unsigned>(std::max<long long>(1, timeout.count()));
        sp_return r = sp_blocking_read(port_, out.data(), 1, waitMs);
        if (r < 0)
            throw LinkLostError(description_ + ": link lost (" + lastError() + ")");
        if (r == 0)
            return {};
        std::size_t got = 1;
        if (maxBytes > 1) {
            r = sp_nonblocking_read(port_, out.data() + 1, maxBytes - 1);
            if (r < 0)
                throw LinkLostError(description_ + ": link lost (" + lastError() + ")");
            got += static_cast<std::size_t>(r);
        }
        out.resize(got);
        return out;
    }

    void discardInput() override { sp_flush(port_, SP_BUF_INPUT); }
    std::string description() const override { return description_; }

  private:
    sp_port* port_;
    std::string description_;
};

// Opens through libserialport; returns null with `why` set when libserialport refuses.
std::unique_ptr<ByteStream> tryLibSerialPort(const std::string& path, const SerialSettings& s,
                                             std::string& why) {
    sp_port* port = nullptr;
    if (sp_get_port_by_name(path.c_str(), &port) != SP_OK) {
        why = "libserialport: " + lastError();
        return nullptr;
    }
    if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
        why = "libserialport: " + lastError();
        sp_free_port(port);
        return nullptr;
    }
    const sp_parity parity = s.parity == Parity::None  ? SP_PARITY_NONE
                             : s.parity == Parity::Odd ? SP_PARITY_ODD
                                                       : SP_PARITY_EVEN;
    const sp_flowcontrol flow = s.flow == FlowControl::None      ? SP_FLOWCONTROL_NONE
                                : s.flow == FlowControl::XonXoff ? SP_FLOWCONTROL_XONXOFF
                                                                 : SP_FLOWCONTROL_RTSCTS;
    if (sp_set_baudrate(port, s.baud) != SP_OK || sp_set_bits(port, s.dataBits) != SP_OK ||
        sp_set_parity(port, parity) != SP_OK || sp_set_stopbits(port, s.stopBits) != SP_OK ||
        sp_set_flowcontrol(port, flow) != SP_OK) {
        why = "libserialport: cannot configure " + s.toString() + ": " + lastError();
        sp_close(port);
        sp_free_port(port);
        return nullptr;
    }
    sp_flush(port, SP_BUF_BOTH);
    return std::make_unique<LibSerialPortStream>(port, path + " (" + s.toString() + ")");
}

bool isPseudoTerminal(const std::string& resolved) {
    return resolved.rfind("/dev/pts/", 0) == 0 || resolved == "/dev/ptmx" ||
           resolved.rfind("/dev/ttyp", 0) == 0;
}

}  // namespace

std::vector<PortInfo> listSerialPorts() {
    std::vector<PortInfo> ports;
    sp_port** list = nullptr;
    if (sp_list_ports(&list) != SP_OK)
        return ports;
    for (int i = 0; list[i] != nullptr; ++i) {
        PortInfo info;
        info.path = sp_get_port_name(list[i]);
        const char* description = sp_get_port_description(list[i]);
        if (description != nullptr)
            info.description = description;
        ports.push_back(std::move(info));
    }
    sp_free_port_list(list);
    return ports;
}

std::unique_ptr<ByteStream> openSerialPort(const std::string& path,
                                           const SerialSettings& settings) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        throw OpenError(path + ": cannot open (no such device or link)");
    }
    const std::string resolved = std::filesystem::canonical(path, ec).string();
    const std::string target = ec ? path : resolved;
    const std::string shown = target == path ? path : path + " -> " + target;
    if (isPseudoTerminal(target))
        return detail::openTermios(target, shown, settings);
    std::string why;
    if (auto stream = tryLibSerialPort(target, settings, why))
        return stream;
    try {
        return detail::openTermios(target, shown, settings);
    } catch (const OpenError& e) {
        throw OpenError(shown + ": cannot open (" + why + "; termios: " + e.what() + ")");
    }
}

}  // namespace rosa::serial
