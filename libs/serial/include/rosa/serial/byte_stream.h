#pragma once
// The byte-stream seam: every serial device (PTU, marker board) is driven through this
// interface, whether the bytes go to a real RS-232 port, a pseudo-terminal served by a
// simulator, or a scripted fake in a unit test.

#include <chrono>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rosa::serial {

enum class Parity { None, Odd, Even };
enum class FlowControl { None, XonXoff, RtsCts };

struct SerialSettings {
    int baud = 9600;
    int dataBits = 8;
    Parity parity = Parity::None;
    int stopBits = 1;
    FlowControl flow = FlowControl::None;
    std::string toString() const;  // "9600 8N1, no flow control"
};

// The device's settings (thesis 3.1.2 and 3.3).
SerialSettings ptuSerialSettings();     // 9600 8N1, no flow control
SerialSettings markerSerialSettings();  // 2400 8N1, no flow control

// The port cannot be opened or configured.
class OpenError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// The device went away (unplugged, the simulator stopped, the pty closed).
class LinkLostError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class ByteStream {
  public:
    virtual ~ByteStream() = default;

    // Writes every byte (blocking as the line needs); LinkLostError if the device is gone.
    virtual void write(std::string_view bytes) = 0;

    // Waits at most `timeout` for the first byte, then returns what is available, at most
    // `maxBytes`. An empty result means the time-out passed: it is never "zero bytes
    // read" from a live device. LinkLostError if the device is gone.
    virtual std::string read(std::size_t maxBytes, std::chrono::milliseconds timeout) = 0;

    // Discards bytes received but not yet read.
    virtual void discardInput() = 0;

    // Where the stream goes, for messages: "/dev/ttyUSB0 (9600 8N1)".
    virtual std::string description() const = 0;
};

struct PortInfo {
    std::string path;         // "/dev/ttyUSB0"
    std::string description;  // "FT232R USB UART" when the system knows it
};

// Ports on this machine (libserialport's list).
std::vector<PortInfo> listSerialPorts();

// Opens a serial device: through libserialport for real ports; through termios for
// pseudo-terminals and any path libserialport refuses (libserialport 0.1.1 cannot open a
// pty). Symlinks are followed. Throws OpenError naming the path and the reason.
std::unique_ptr<ByteStream> openSerialPort(const std::string& path, const SerialSettings& settings);

}  // namespace rosa::serial
