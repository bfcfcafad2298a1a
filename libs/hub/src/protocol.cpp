#include "rosa/hub/protocol.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <algorithm>
#include <cstring>

namespace rosa::hub::wire {

namespace {

constexpr std::uint8_t kFrameTypes[] = {1,  2,  3,  4,  10, 11, 12, 20, 21, 30, 31,
                                        32, 40, 41, 42, 43, 44, 50, 51, 60, 61};

std::uint32_t readU32(const std::uint8_t* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}

Mac hmac(const std::string& secret, const std::string& label, const Nonce& first,
         const Nonce& second) {
    std::vector<std::uint8_t> data(label.begin(), label.end());
    data.insert(data.end(), first.begin(), first.end());
    data.insert(data.end(), second.begin(), second.end());
    Mac mac{};
    unsigned int length = 0;
    if (HMAC(EVP_sha256(), secret.data(), static_cast<int>(secret.size()), data.data(), data.size(),
             mac.data(), &length) == nullptr ||
        length != kMacBytes) {
        throw std::runtime_error("HMAC-SHA256 failed (OpenSSL)");
    }
    return mac;
}

// A count for a u16 field: one that does not fit is refused, never wrapped.
std::uint16_t count16(std::size_t n, const char* what) {
    if (n > 0xFFFF)
        throw std::length_error(std::to_string(n) + " " + what + " do not fit a u16 count");
    return static_cast<std::uint16_t>(n);
}

void writeService(Writer& w, const Service& s) {
    w.u16(s.major).u16(s.minor).u8(static_cast<std::uint8_t>(s.role)).str16(s.description);
}

Service readService(Reader& r) {
    Service s;
    s.major = r.u16("service major");
    s.minor = r.u16("service minor");
    const std::uint8_t role = r.u8("service role");
    if (role > 1)
        throw ProtocolError("service role " + std::to_string(role) + " is not 0 or 1");
    s.role = static_cast<Service::Role>(role);
    s.description = r.str16("service description");
    return s;
}

}  // namespace

bool isKnownFrameType(std::uint8_t type) {
    return std::find(std::begin(kFrameTypes), std::end(kFrameTypes), type) != std::end(kFrameTypes);
}

const char* toString(FrameType type) {
    switch (type) {
        case FrameType::Hello:
            return "Hello";
        case FrameType::Challenge:
            return "Challenge";
        case FrameType::Auth:
            return "Auth";
        case FrameType::AuthResult:
            return "AuthResult";
        case FrameType::Register:
            return "Register";
        case FrameType::Registered:
            return "Registered";
        case FrameType::Error:
            return "Error";
        case FrameType::Message:
            return "Message";
        case FrameType::SendResult:
            return "SendResult";
        case FrameType::Subscribe:
            return "Subscribe";
        case FrameType::Unsubscribe:
            return "Unsubscribe";
        case FrameType::Ack:
            return "Ack";
        case FrameType::DeclareServices:
            return "DeclareServices";
        case FrameType::ListModules:
            return "ListModules";
        case FrameType::ModuleList:
            return "ModuleList";
        case FrameType::StatsRequest:
            return "StatsRequest";
        case FrameType::StatsReply:
            return "StatsReply";
        case FrameType::Ping:
            return "Ping";
        case FrameType::Pong:
            return "Pong";
        case FrameType::Heartbeat:
            return "Heartbeat";
        case FrameType::Bye:
            return "Bye";
    }
    return "?";
}

std::vector<std::uint8_t> encodeFrame(FrameType type, const std::vector<std::uint8_t>& body) {
    std::vector<std::uint8_t> out;
    out.reserve(kHeaderBytes + body.size());
    const auto n = static_cast<std::uint32_t>(body.size());
    out.push_back(kMagic0);
    out.push_back(kMagic1);
    out.push_back(kVersion);
    out.push_back(static_cast<std::uint8_t>(type));
    out.push_back(static_cast<std::uint8_t>(n >> 24));
    out.push_back(static_cast<std::uint8_t>(n >> 16));
    out.push_back(static_cast<std::uint8_t>(n >> 8));
    out.push_back(static_cast<std::uint8_t>(n));
    out.insert(out.end(), body.begin(), body.end());
    return out;
}

void FrameDecoder::feed(const std::uint8_t* data, std::size_t size) {
    if (consumed_ > 0 && consumed_ == buffer_.size()) {
        // Give back the room a large frame took, so an idle connection holds little.
        if (buffer_.capacity() > kKeptCapacity)
            std::vector<std::uint8_t>().swap(buffer_);
        buffer_.clear();
        consumed_ = 0;
    } else if (consumed_ > 65536 && consumed_ * 2 > buffer_.size()) {
        buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(consumed_));
        consumed_ = 0;
    }
    // Check the header as soon as it is complete, before growing for the body.
    const std::size_t before = buffered();
    if (before < kHeaderBytes && before + size >= kHeaderBytes) {
        const std::size_t headerPart = kHeaderBytes - before;
        buffer_.insert(buffer_.end(), data, data + headerPart);
        checkHeader();
        data += headerPart;
        size -= headerPart;
    }
    buffer_.insert(buffer_.end(), data, data + size);
    if (before >= kHeaderBytes || buffered() >= kHeaderBytes)
        checkHeader();
}

void FrameDecoder::checkHeader() {
    const std::uint8_t* h = buffer_.data() + consumed_;
    if (h[0] != kMagic0 || h[1] != kMagic1) {
        throw ProtocolError("bad magic bytes (not a rosa hub peer)");
    }
    if (h[2] != kVersion) {
        throw ProtocolError("protocol version " + std::to_string(h[2]) + " (this end speaks " +
                            std::to_string(kVersion) + ")");
    }
    if (!isKnownFrameType(h[3])) {
        throw ProtocolError("unknown frame type " + std::to_string(h[3]));
    }
    const std::uint32_t length = readU32(h + 4);
    if (length > maxBody_) {
        throw ProtocolError("frame body of " + std::to_string(length) + " bytes exceeds the " +
                            std::to_string(maxBody_) + "-byte limit");
    }
}

bool FrameDecoder::midFrame() const {
    const std::size_t n = buffered();
    if (n == 0)
        return false;
    if (n < kHeaderBytes)
        return true;
    return n < kHeaderBytes + std::size_t{readU32(buffer_.data() + consumed_ + 4)};
}

void FrameDecoder::clear() {
    std::vector<std::uint8_t>().swap(buffer_);
    consumed_ = 0;
}

std::optional<Frame> FrameDecoder::next() {
    if (buffered() < kHeaderBytes)
        return std::nullopt;
    checkHeader();
    const std::uint8_t* h = buffer_.data() + consumed_;
    const std::uint32_t length = readU32(h + 4);
    if (buffered() < kHeaderBytes + length)
        return std::nullopt;
    Frame frame;
    frame.type = static_cast<FrameType>(h[3]);
    frame.body.assign(h + kHeaderBytes, h + kHeaderBytes + length);
    consumed_ += kHeaderBytes + length;
    return frame;
}

Writer& Writer::u8(std::uint8_t v) {
    out_.push_back(v);
    return *this;
}
Writer& Writer::u16(std::uint16_t v) {
    out_.push_back(static_cast<std::uint8_t>(v >> 8));
    out_.push_back(static_cast<std::uint8_t>(v));
    return *this;
}
Writer& Writer::u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v >> 16));
    return u16(static_cast<std::uint16_t>(v));
}
Writer& Writer::u64(std::uint64_t v) {
    u32(static_cast<std::uint32_t>(v >> 32));
    return u32(static_cast<std::uint32_t>(v));
}
Writer& Writer::raw(const std::uint8_t* data, std::size_t size) {
    out_.insert(out_.end(), data, data + size);
    return *this;
}
Writer& Writer::str8(const std::string& s) {
    if (s.size() > 255)
        throw std::length_error("string over 255 bytes: " + s.substr(0, 32));
    u8(static_cast<std::uint8_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
    return *this;
}
Writer& Writer::str16(const std::string& s) {
    if (s.size() > 65535)
        throw std::length_error("string over 65535 bytes");
    u16(static_cast<std::uint16_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
    return *this;
}
Writer& Writer::bytes32(const std::vector<std::uint8_t>& b) {
    if (b.size() > 0xFFFFFFFFu)
        throw std::length_error("bytes over 4 GiB");
    u32(static_cast<std::uint32_t>(b.size()));
    out_.insert(out_.end(), b.begin(), b.end());
    return *this;
}

void Reader::need(std::size_t n, const char* field) {
    if (body_.size() - pos_ < n) {
        throw ProtocolError(std::string("frame ends inside field '") + field + "'");
    }
}
std::uint8_t Reader::u8(const char* field) {
    need(1, field);
    return body_[pos_++];
}
std::uint16_t Reader::u16(const char* field) {
    need(2, field);
    const auto v = static_cast<std::uint16_t>((body_[pos_] << 8) | body_[pos_ + 1]);
    pos_ += 2;
    return v;
}
std::uint32_t Reader::u32(const char* field) {
    need(4, field);
    const std::uint32_t v = readU32(body_.data() + pos_);
    pos_ += 4;
    return v;
}
std::uint64_t Reader::u64(const char* field) {
    const std::uint64_t high = u32(field);
    return (high << 32) | u32(field);
}
std::string Reader::str8(const char* field, std::size_t maxBytes) {
    const std::size_t n = u8(field);
    if (n > maxBytes) {
        throw ProtocolError(std::string("field '") + field + "' is " + std::to_string(n) +
                            " bytes, the limit is " + std::to_string(maxBytes));
    }
    need(n, field);
    std::string s(body_.begin() + static_cast<std::ptrdiff_t>(pos_),
                  body_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
    pos_ += n;
    return s;
}
std::string Reader::str16(const char* field) {
    const std::size_t n = u16(field);
    need(n, field);
    std::string s(body_.begin() + static_cast<std::ptrdiff_t>(pos_),
                  body_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
    pos_ += n;
    return s;
}
std::vector<std::uint8_t> Reader::bytes32(const char* field) {
    const std::size_t n = u32(field);
    need(n, field);  // checked against what arrived before allocating
    std::vector<std::uint8_t> b(body_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                body_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
    pos_ += n;
    return b;
}
void Reader::finish(const char* frame) {
    if (pos_ != body_.size()) {
        throw ProtocolError(std::string(frame) + " frame has " +
                            std::to_string(body_.size() - pos_) + " bytes left over");
    }
}

// ---- bodies ----
std::vector<std::uint8_t> encode(const HelloBody& b) {
    return Writer().raw(b.clientNonce).take();
}
std::vector<std::uint8_t> encode(const ChallengeBody& b) {
    return Writer().raw(b.hubNonce).take();
}
std::vector<std::uint8_t> encode(const AuthBody& b) {
    return Writer().raw(b.clientMac).take();
}
std::vector<std::uint8_t> encode(const AuthResultBody& b) {
    return Writer().u8(b.accepted ? 1 : 0).raw(b.hubMac).take();
}
std::vector<std::uint8_t> encode(const RegisterBody& b) {
    return Writer().u32(b.requestId).str8(b.name).u32(b.reclaimId).raw(b.token).take();
}
std::vector<std::uint8_t> encode(const RegisteredBody& b) {
    return Writer().u32(b.requestId).u32(b.id).raw(b.token).u32(b.heartbeatMs).take();
}
std::vector<std::uint8_t> encode(const ErrorBody& b) {
    return Writer().u32(b.requestId).u8(static_cast<std::uint8_t>(b.code)).str16(b.text).take();
}
std::vector<std::uint8_t> encode(const MessageBody& b) {
    const Message& m = b.message;
    Writer w;
    w.u32(b.requestId).u16(m.major).u16(m.minor);
    w.u8(static_cast<std::uint8_t>(m.routing)).u8(static_cast<std::uint8_t>(m.delivery));
    w.u32(m.senderId).str8(m.senderName).u32(m.targetId).str8(m.targetName);
    w.bytes32(m.payload);
    return w.take();
}
std::vector<std::uint8_t> encode(const SendResultBody& b) {
    return Writer().u32(b.requestId).u8(static_cast<std::uint8_t>(b.status)).u32(b.targetId).take();
}
std::vector<std::uint8_t> encode(const SubscribeBody& b) {
    const Subscription& s = b.subscription;
    return Writer()
        .u32(b.requestId)
        .u16(s.major)
        .u8(s.minor ? 1 : 0)
        .u16(s.minor.value_or(0))
        .str8(s.sender)
        .take();
}
std::vector<std::uint8_t> encode(const AckBody& b) {
    return Writer().u32(b.requestId).take();
}
std::vector<std::uint8_t> encode(const ServicesBody& b) {
    Writer w;
    w.u32(b.requestId).u16(count16(b.services.size(), "services"));
    for (const Service& s : b.services)
        writeService(w, s);
    return w.take();
}
std::vector<std::uint8_t> encode(const ModuleListBody& b) {
    Writer w;
    w.u32(b.requestId).u16(count16(b.modules.size(), "modules"));
    for (const ModuleInfo& m : b.modules) {
        w.u32(m.id).str8(m.name).u16(count16(m.services.size(), "services"));
        for (const Service& s : m.services)
            writeService(w, s);
    }
    return w.take();
}
std::vector<std::uint8_t> encode(const StatsReplyBody& b) {
    std::vector<std::uint8_t> text(b.json.begin(), b.json.end());
    return Writer().u32(b.requestId).bytes32(text).take();
}
std::vector<std::uint8_t> encode(const PingBody& b) {
    return Writer().u32(b.requestId).u32(b.originId).str8(b.target).take();
}
std::vector<std::uint8_t> encode(const PongBody& b) {
    return Writer().u32(b.requestId).u32(b.originId).u8(static_cast<std::uint8_t>(b.status)).take();
}

HelloBody decodeHello(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    HelloBody b{r.raw<kNonceBytes>("client nonce")};
    r.finish("Hello");
    return b;
}
ChallengeBody decodeChallenge(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    ChallengeBody b{r.raw<kNonceBytes>("hub nonce")};
    r.finish("Challenge");
    return b;
}
AuthBody decodeAuth(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    AuthBody b{r.raw<kMacBytes>("client mac")};
    r.finish("Auth");
    return b;
}
AuthResultBody decodeAuthResult(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    AuthResultBody b;
    const std::uint8_t accepted = r.u8("accepted");
    if (accepted > 1)
        throw ProtocolError("AuthResult accepted flag is not 0 or 1");
    b.accepted = accepted == 1;
    b.hubMac = r.raw<kMacBytes>("hub mac");
    r.finish("AuthResult");
    return b;
}
RegisterBody decodeRegister(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    RegisterBody b;
    b.requestId = r.u32("request id");
    b.name = r.str8("name", kMaxNameBytes);
    b.reclaimId = r.u32("reclaim id");
    b.token = r.raw<kTokenBytes>("token");
    r.finish("Register");
    return b;
}
RegisteredBody decodeRegistered(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    RegisteredBody b;
    b.requestId = r.u32("request id");
    b.id = r.u32("id");
    b.token = r.raw<kTokenBytes>("token");
    b.heartbeatMs = r.u32("heartbeat ms");
    r.finish("Registered");
    return b;
}
ErrorBody decodeError(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    ErrorBody b;
    b.requestId = r.u32("request id");
    const std::uint8_t code = r.u8("error code");
    if (code < 1 || code > 5)
        throw ProtocolError("unknown error code " + std::to_string(code));
    b.code = static_cast<ErrorCode>(code);
    b.text = r.str16("error text");
    r.finish("Error");
    return b;
}
MessageBody decodeMessage(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    MessageBody b;
    Message& m = b.message;
    b.requestId = r.u32("request id");
    m.major = r.u16("major");
    m.minor = r.u16("minor");
    const std::uint8_t routing = r.u8("routing");
    if (routing > 2)
        throw ProtocolError("routing " + std::to_string(routing) + " is not 0..2");
    m.routing = static_cast<Routing>(routing);
    const std::uint8_t delivery = r.u8("delivery");
    if (delivery > 1)
        throw ProtocolError("delivery " + std::to_string(delivery) + " is not 0..1");
    m.delivery = static_cast<Delivery>(delivery);
    m.senderId = r.u32("sender id");
    m.senderName = r.str8("sender name", kMaxNameBytes);
    m.targetId = r.u32("target id");
    m.targetName = r.str8("target name", kMaxNameBytes);
    m.payload = r.bytes32("payload");
    r.finish("Message");
    return b;
}
SendResultBody decodeSendResult(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    SendResultBody b;
    b.requestId = r.u32("request id");
    const std::uint8_t status = r.u8("status");
    if (status > 2)
        throw ProtocolError("send status " + std::to_string(status) + " is not 0..2");
    b.status = static_cast<SendStatus>(status);
    b.targetId = r.u32("target id");
    r.finish("SendResult");
    return b;
}
SubscribeBody decodeSubscribe(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    SubscribeBody b;
    b.requestId = r.u32("request id");
    b.subscription.major = r.u16("major");
    const std::uint8_t hasMinor = r.u8("has minor");
    if (hasMinor > 1)
        throw ProtocolError("has-minor flag is not 0 or 1");
    const std::uint16_t minor = r.u16("minor");
    if (hasMinor)
        b.subscription.minor = minor;
    b.subscription.sender = r.str8("sender", kMaxNameBytes);
    r.finish("Subscribe");
    return b;
}
AckBody decodeAck(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    AckBody b{r.u32("request id")};
    r.finish("Ack");
    return b;
}
ServicesBody decodeServices(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    ServicesBody b;
    b.requestId = r.u32("request id");
    const std::uint16_t count = r.u16("service count");
    for (std::uint16_t i = 0; i < count; ++i)
        b.services.push_back(readService(r));
    r.finish("DeclareServices");
    return b;
}
ModuleListBody decodeModuleList(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    ModuleListBody b;
    b.requestId = r.u32("request id");
    const std::uint16_t count = r.u16("module count");
    for (std::uint16_t i = 0; i < count; ++i) {
        ModuleInfo m;
        m.id = r.u32("module id");
        m.name = r.str8("module name", kMaxNameBytes);
        const std::uint16_t services = r.u16("service count");
        for (std::uint16_t j = 0; j < services; ++j)
            m.services.push_back(readService(r));
        b.modules.push_back(std::move(m));
    }
    r.finish("ModuleList");
    return b;
}
StatsReplyBody decodeStatsReply(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    StatsReplyBody b;
    b.requestId = r.u32("request id");
    const auto text = r.bytes32("json");
    b.json.assign(text.begin(), text.end());
    r.finish("StatsReply");
    return b;
}
PingBody decodePing(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    PingBody b;
    b.requestId = r.u32("request id");
    b.originId = r.u32("origin id");
    b.target = r.str8("target", kMaxNameBytes);
    r.finish("Ping");
    return b;
}
PongBody decodePong(const std::vector<std::uint8_t>& body) {
    Reader r(body);
    PongBody b;
    b.requestId = r.u32("request id");
    b.originId = r.u32("origin id");
    const std::uint8_t status = r.u8("status");
    if (status > 2)
        throw ProtocolError("pong status " + std::to_string(status) + " is not 0..2");
    b.status = static_cast<PingStatus>(status);
    r.finish("Pong");
    return b;
}

void validateBody(const Frame& frame) {
    const auto& b = frame.body;
    switch (frame.type) {
        case FrameType::Hello:
            decodeHello(b);
            return;
        case FrameType::Challenge:
            decodeChallenge(b);
            return;
        case FrameType::Auth:
            decodeAuth(b);
            return;
        case FrameType::AuthResult:
            decodeAuthResult(b);
            return;
        case FrameType::Register:
            decodeRegister(b);
            return;
        case FrameType::Registered:
            decodeRegistered(b);
            return;
        case FrameType::Error:
            decodeError(b);
            return;
        case FrameType::Message:
            decodeMessage(b);
            return;
        case FrameType::SendResult:
            decodeSendResult(b);
            return;
        case FrameType::Subscribe:
        case FrameType::Unsubscribe:
            decodeSubscribe(b);
            return;
        case FrameType::Ack:
        case FrameType::ListModules:
        case FrameType::StatsRequest:
            decodeAck(b);
            return;
        case FrameType::DeclareServices:
            decodeServices(b);
            return;
        case FrameType::ModuleList:
            decodeModuleList(b);
            return;
        case FrameType::StatsReply:
            decodeStatsReply(b);
            return;
        case FrameType::Ping:
            decodePing(b);
            return;
        case FrameType::Pong:
            decodePong(b);
            return;
        case FrameType::Heartbeat:
        case FrameType::Bye:
            Reader(b).finish(toString(frame.type));
            return;
    }
}

bool isValidModuleName(const std::string& name) {
    if (name.empty() || name.size() > kMaxNameBytes)
        return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               c == '_' || c == '.' || c == '-';
    });
}

Mac clientProof(const std::string& secret, const Nonce& clientNonce, const Nonce& hubNonce) {
    return hmac(secret, "rosa-hub/1 client", clientNonce, hubNonce);
}
Mac hubProof(const std::string& secret, const Nonce& clientNonce, const Nonce& hubNonce) {
    return hmac(secret, "rosa-hub/1 hub", hubNonce, clientNonce);
}
bool macEqual(const Mac& a, const Mac& b) {
    return CRYPTO_memcmp(a.data(), b.data(), kMacBytes) == 0;
}

void randomBytes(std::uint8_t* out, std::size_t size) {
    if (RAND_bytes(out, static_cast<int>(size)) != 1) {
        throw std::runtime_error("no random bytes from OpenSSL RAND_bytes");
    }
}

HubHandshake::HubHandshake(std::string secret, Nonce hubNonce)
    : secret_(std::move(secret)), hubNonce_(hubNonce) {}

std::vector<std::vector<std::uint8_t>> HubHandshake::onFrame(const Frame& frame) {
    if (verdict_ != Verdict::InProgress) {
        throw ProtocolError(std::string(toString(frame.type)) + " after the handshake ended");
    }
    if (!sawHello_) {
        if (frame.type != FrameType::Hello) {
            throw ProtocolError(std::string("expected Hello, got ") + toString(frame.type));
        }
        clientNonce_ = decodeHello(frame.body).clientNonce;
        sawHello_ = true;
        return {encodeFrame(FrameType::Challenge, encode(ChallengeBody{hubNonce_}))};
    }
    if (frame.type != FrameType::Auth) {
        throw ProtocolError(std::string("expected Auth, got ") + toString(frame.type));
    }
    const AuthBody auth = decodeAuth(frame.body);
    AuthResultBody result;
    if (macEqual(auth.clientMac, clientProof(secret_, clientNonce_, hubNonce_))) {
        verdict_ = Verdict::Accepted;
        result.accepted = true;
        result.hubMac = hubProof(secret_, clientNonce_, hubNonce_);
    } else {
        verdict_ = Verdict::Refused;
        refusal_ = "wrong secret (authentication code does not match)";
    }
    return {encodeFrame(FrameType::AuthResult, encode(result))};
}

ClientHandshake::ClientHandshake(std::string secret, Nonce clientNonce)
    : secret_(std::move(secret)), clientNonce_(clientNonce) {}

std::vector<std::uint8_t> ClientHandshake::hello() const {
    return encodeFrame(FrameType::Hello, encode(HelloBody{clientNonce_}));
}

std::vector<std::vector<std::uint8_t>> ClientHandshake::onFrame(const Frame& frame) {
    if (verdict_ != Verdict::InProgress) {
        throw ProtocolError(std::string(toString(frame.type)) + " after the handshake ended");
    }
    if (!sawChallenge_) {
        if (frame.type != FrameType::Challenge) {
            throw ProtocolError(std::string("expected Challenge, got ") + toString(frame.type));
        }
        hubNonce_ = decodeChallenge(frame.body).hubNonce;
        if (hubNonce_ == clientNonce_) {
            // A hub echoing our nonce could be reflecting our own proof back at us.
            verdict_ = Verdict::Refused;
            refusal_ = "the hub echoed the client nonce";
            return {};
        }
        sawChallenge_ = true;
        return {encodeFrame(FrameType::Auth,
                            encode(AuthBody{clientProof(secret_, clientNonce_, hubNonce_)}))};
    }
    if (frame.type != FrameType::AuthResult) {
        throw ProtocolError(std::string("expected AuthResult, got ") + toString(frame.type));
    }
    const AuthResultBody result = decodeAuthResult(frame.body);
    if (!result.accepted) {
        verdict_ = Verdict::Refused;
        refusal_ = "the hub refused the secret";
    } else if (!macEqual(result.hubMac, hubProof(secret_, clientNonce_, hubNonce_))) {
        verdict_ = Verdict::Refused;
        refusal_ = "the hub did not prove it knows the secret";
    } else {
        verdict_ = Verdict::Accepted;
    }
    return {};
}

}  // namespace rosa::hub::wire
