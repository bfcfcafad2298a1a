#pragma once
// The hub's wire protocol (docs/hub-protocol.md, byte by byte): frames with a fixed
// 8-byte header (magic "RH", version, type, big-endian body length), bodies of
// fixed-width big-endian fields and length-prefixed strings. Pure code: no sockets, so
// the codec tables, the fuzz targets, the server and the client share it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rosa/hub/message.h"
#include "rosa/hub/types.h"

namespace rosa::hub::wire {

constexpr std::uint8_t kMagic0 = 0x52;  // 'R'
constexpr std::uint8_t kMagic1 = 0x48;  // 'H'
constexpr std::uint8_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 8;
constexpr std::uint32_t kHandshakeMaxBody = 256;  // before registration
constexpr std::size_t kNonceBytes = 32;
constexpr std::size_t kMacBytes = 32;
constexpr std::size_t kTokenBytes = 16;
constexpr std::size_t kMaxNameBytes = 64;
// What one module may declare (DeclareServices): at most kMaxServices services, each
// description at most kMaxServiceDescriptionBytes. The hub answers a larger declaration
// with Error BadRequest and keeps the one it had, so a module list entry is at most
// kMaxModuleListEntryBytes and the whole ModuleList is bounded by the connection cap.
constexpr std::size_t kMaxServices = 32;
constexpr std::size_t kMaxServiceDescriptionBytes = 255;
constexpr std::size_t kMaxModuleListEntryBytes =
    4 + 1 + kMaxNameBytes + 2 + kMaxServices * (2 + 2 + 1 + 2 + kMaxServiceDescriptionBytes);

using Nonce = std::array<std::uint8_t, kNonceBytes>;
using Mac = std::array<std::uint8_t, kMacBytes>;
using Token = std::array<std::uint8_t, kTokenBytes>;

enum class FrameType : std::uint8_t {
    Hello = 1,        // client -> hub: client nonce
    Challenge = 2,    // hub -> client: hub nonce
    Auth = 3,         // client -> hub: HMAC over both nonces
    AuthResult = 4,   // hub -> client: accepted + the hub's own HMAC, or refused
    Register = 10,    // client -> hub: name, ID to reclaim, token
    Registered = 11,  // hub -> client: ID, token, heartbeat interval
    Error = 12,       // hub -> client: a request failed (code, text)
    Message = 20,     // both ways: a module message
    SendResult = 21,  // hub -> client: the fate of a unicast
    Subscribe = 30,
    Unsubscribe = 31,
    Ack = 32,  // hub -> client: a request without other answer succeeded
    DeclareServices = 40,
    ListModules = 41,
    ModuleList = 42,
    StatsRequest = 43,
    StatsReply = 44,
    Ping = 50,
    Pong = 51,
    Heartbeat = 60,
    Bye = 61,
};
bool isKnownFrameType(std::uint8_t type);
const char* toString(FrameType type);

// Malformed input: names what was wrong. The connection that sent it is closed.
class ProtocolError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct Frame {
    FrameType type = FrameType::Heartbeat;
    std::vector<std::uint8_t> body;
};

// Header + body, ready to write.
std::vector<std::uint8_t> encodeFrame(FrameType type, const std::vector<std::uint8_t>& body);

// Cuts a byte stream into frames. The header is checked (magic, version, known type,
// length <= the limit) before any body memory is reserved.
class FrameDecoder {
  public:
    explicit FrameDecoder(std::uint32_t maxBody) : maxBody_(maxBody) {}
    void setMaxBody(std::uint32_t maxBody) { maxBody_ = maxBody; }
    // Appends bytes; throws ProtocolError on a bad header.
    void feed(const std::uint8_t* data, std::size_t size);
    // The next complete frame, if any.
    std::optional<Frame> next();
    // Bytes of an incomplete frame held.
    std::size_t buffered() const { return buffer_.size() - consumed_; }
    // The memory the decoder holds (its buffer's capacity): what the hub's memory budget
    // counts for a connection's input.
    std::size_t heldBytes() const { return buffer_.capacity(); }
    // True while the frame at the head has begun to arrive but is not complete (the
    // unfinished-frame deadline runs); false when empty or when whole frames wait.
    bool midFrame() const;
    // Forgets every byte held and gives the memory back (the connection is being closed).
    void clear();

  private:
    static constexpr std::size_t kKeptCapacity = 256 * 1024;
    void checkHeader();
    std::uint32_t maxBody_;
    std::vector<std::uint8_t> buffer_;
    std::size_t consumed_ = 0;
};

// Big-endian field writer / reader. Reader throws ProtocolError naming the field when the
// body is short, a length is out of range, or bytes are left over.
class Writer {
  public:
    Writer& u8(std::uint8_t v);
    Writer& u16(std::uint16_t v);
    Writer& u32(std::uint32_t v);
    Writer& u64(std::uint64_t v);
    Writer& raw(const std::uint8_t* data, std::size_t size);
    template <std::size_t N>
    Writer& raw(const std::array<std::uint8_t, N>& a) {
        return raw(a.data(), N);
    }
    Writer& str8(const std::string& s);                   // u8 length + bytes
    Writer& str16(const std::string& s);                  // u16 length + bytes
    Writer& bytes32(const std::vector<std::uint8_t>& b);  // u32 length + bytes
    std::vector<std::uint8_t> take() { return std::move(out_); }

  private:
    std::vector<std::uint8_t> out_;
};

class Reader {
  public:
    explicit Reader(const std::vector<std::uint8_t>& body) : body_(body) {}
    std::uint8_t u8(const char* field);
    std::uint16_t u16(const char* field);
    std::uint32_t u32(const char* field);
    std::uint64_t u64(const char* field);
    template <std::size_t N>
    std::array<std::uint8_t, N> raw(const char* field) {
        need(N, field);
        std::array<std::uint8_t, N> a{};
        for (std::size_t i = 0; i < N; ++i)
            a[i] = body_[pos_ + i];
        pos_ += N;
        return a;
    }
    std::string str8(const char* field, std::size_t maxBytes = 255);
    std::string str16(const char* field);
    std::vector<std::uint8_t> bytes32(const char* field);
    void finish(const char* frame);  // throws if bytes are left over

  private:
    void need(std::size_t n, const char* field);
    const std::vector<std::uint8_t>& body_;
    std::size_t pos_ = 0;
};

// ---- bodies ----
struct HelloBody {
    Nonce clientNonce{};
};
struct ChallengeBody {
    Nonce hubNonce{};
};
struct AuthBody {
    Mac clientMac{};
};
struct AuthResultBody {
    bool accepted = false;
    Mac hubMac{};  // zero when refused
};
struct RegisterBody {
    std::uint32_t requestId = 0;
    std::string name;
    ModuleId reclaimId = kNoModule;
    Token token{};  // all zero: no token
};
struct RegisteredBody {
    std::uint32_t requestId = 0;
    ModuleId id = kNoModule;
    Token token{};
    std::uint32_t heartbeatMs = 0;
};
enum class ErrorCode : std::uint8_t {
    BadRequest = 1,
    NameTaken = 2,
    BadName = 3,
    NotRegistered = 4,
    TooManyRequests = 5,
};
struct ErrorBody {
    std::uint32_t requestId = 0;
    ErrorCode code = ErrorCode::BadRequest;
    std::string text;
};
struct MessageBody {
    std::uint32_t requestId = 0;  // a unicast wanting a SendResult; 0 otherwise
    rosa::hub::Message message;
};
struct SendResultBody {
    std::uint32_t requestId = 0;
    SendStatus status = SendStatus::Queued;
    ModuleId targetId = kNoModule;
};
struct SubscribeBody {
    std::uint32_t requestId = 0;
    Subscription subscription;
};
struct AckBody {
    std::uint32_t requestId = 0;
};
struct ServicesBody {
    std::uint32_t requestId = 0;
    std::vector<Service> services;
};
struct ModuleListBody {
    std::uint32_t requestId = 0;
    std::vector<ModuleInfo> modules;
};
struct StatsReplyBody {
    std::uint32_t requestId = 0;
    std::string json;
};
// Busy: the hub holds as many of this origin's pings for the target as it allows
// (ServerOptions::pingsInFlightPerOrigin); the ping was not forwarded.
enum class PingStatus : std::uint8_t { Ok = 0, NoSuchTarget = 1, Busy = 2 };
struct PingBody {
    std::uint32_t requestId = 0;
    ModuleId originId = kNoModule;  // filled in by the hub when forwarding
    std::string target;             // empty: the hub answers itself
};
struct PongBody {
    std::uint32_t requestId = 0;
    ModuleId originId = kNoModule;
    PingStatus status = PingStatus::Ok;
};

std::vector<std::uint8_t> encode(const HelloBody& b);
std::vector<std::uint8_t> encode(const ChallengeBody& b);
std::vector<std::uint8_t> encode(const AuthBody& b);
std::vector<std::uint8_t> encode(const AuthResultBody& b);
std::vector<std::uint8_t> encode(const RegisterBody& b);
std::vector<std::uint8_t> encode(const RegisteredBody& b);
std::vector<std::uint8_t> encode(const ErrorBody& b);
std::vector<std::uint8_t> encode(const MessageBody& b);
std::vector<std::uint8_t> encode(const SendResultBody& b);
std::vector<std::uint8_t> encode(const SubscribeBody& b);
std::vector<std::uint8_t> encode(const AckBody& b);
std::vector<std::uint8_t> encode(const ServicesBody& b);
std::vector<std::uint8_t> encode(const ModuleListBody& b);
std::vector<std::uint8_t> encode(const StatsReplyBody& b);
std::vector<std::uint8_t> encode(const PingBody& b);
std::vector<std::uint8_t> encode(const PongBody& b);

HelloBody decodeHello(const std::vector<std::uint8_t>& body);
ChallengeBody decodeChallenge(const std::vector<std::uint8_t>& body);
AuthBody decodeAuth(const std::vector<std::uint8_t>& body);
AuthResultBody decodeAuthResult(const std::vector<std::uint8_t>& body);
RegisterBody decodeRegister(const std::vector<std::uint8_t>& body);
RegisteredBody decodeRegistered(const std::vector<std::uint8_t>& body);
ErrorBody decodeError(const std::vector<std::uint8_t>& body);
MessageBody decodeMessage(const std::vector<std::uint8_t>& body);
SendResultBody decodeSendResult(const std::vector<std::uint8_t>& body);
SubscribeBody decodeSubscribe(const std::vector<std::uint8_t>& body);
AckBody decodeAck(const std::vector<std::uint8_t>& body);
ServicesBody decodeServices(const std::vector<std::uint8_t>& body);
ModuleListBody decodeModuleList(const std::vector<std::uint8_t>& body);
StatsReplyBody decodeStatsReply(const std::vector<std::uint8_t>& body);
PingBody decodePing(const std::vector<std::uint8_t>& body);
PongBody decodePong(const std::vector<std::uint8_t>& body);

// Decodes any frame's body by its type, to check it is well-formed (fuzzing, tests).
void validateBody(const Frame& frame);

// A module name is 1..64 of [A-Za-z0-9_.-].
bool isValidModuleName(const std::string& name);

// ---- handshake ----
// client -> hub: HMAC-SHA256(secret, "rosa-hub/1 client" | clientNonce | hubNonce)
// hub -> client: HMAC-SHA256(secret, "rosa-hub/1 hub" | hubNonce | clientNonce)
Mac clientProof(const std::string& secret, const Nonce& clientNonce, const Nonce& hubNonce);
Mac hubProof(const std::string& secret, const Nonce& clientNonce, const Nonce& hubNonce);
bool macEqual(const Mac& a, const Mac& b);              // constant time
void randomBytes(std::uint8_t* out, std::size_t size);  // OpenSSL RAND_bytes; throws
template <std::size_t N>
std::array<std::uint8_t, N> randomArray() {
    std::array<std::uint8_t, N> a{};
    randomBytes(a.data(), N);
    return a;
}

// The hub's side of the handshake as a state machine fed with frames: Hello -> Challenge,
// Auth -> AuthResult. Verdict Accepted once the client proved the secret.
class HubHandshake {
  public:
    enum class Verdict { InProgress, Accepted, Refused };
    HubHandshake(std::string secret, Nonce hubNonce);
    // The frames to send back (encoded); sets verdict(). Throws ProtocolError on a frame
    // that does not belong in the handshake.
    std::vector<std::vector<std::uint8_t>> onFrame(const Frame& frame);
    Verdict verdict() const { return verdict_; }
    const std::string& refusal() const { return refusal_; }

  private:
    std::string secret_;
    Nonce hubNonce_;
    Nonce clientNonce_{};
    bool sawHello_ = false;
    Verdict verdict_ = Verdict::InProgress;
    std::string refusal_;
};

// The client's side: hello() first, then onFrame() with the hub's frames.
class ClientHandshake {
  public:
    enum class Verdict { InProgress, Accepted, Refused };
    ClientHandshake(std::string secret, Nonce clientNonce);
    std::vector<std::uint8_t> hello() const;
    std::vector<std::vector<std::uint8_t>> onFrame(const Frame& frame);
    Verdict verdict() const { return verdict_; }
    const std::string& refusal() const { return refusal_; }

  private:
    std::string secret_;
    Nonce clientNonce_;
    Nonce hubNonce_{};
    bool sawChallenge_ = false;
    Verdict verdict_ = Verdict::InProgress;
    std::string refusal_;
};

}  // namespace rosa::hub::wire
