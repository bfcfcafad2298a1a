// Table-driven tests of the hub's wire codec: exact bytes for each body, round trips, and
// every way a frame can be malformed.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rosa/hub/protocol.h"

namespace rosa::hub::wire {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes header(std::uint8_t type, std::uint32_t length) {
    return {0x52,
            0x48,
            0x01,
            type,
            static_cast<std::uint8_t>(length >> 24),
            static_cast<std::uint8_t>(length >> 16),
            static_cast<std::uint8_t>(length >> 8),
            static_cast<std::uint8_t>(length)};
}

TEST(HubCodec, FrameHeaderIsMagicVersionTypeAndBigEndianLength) {
    const Bytes frame = encodeFrame(FrameType::Heartbeat, {});
    EXPECT_EQ(frame, header(60, 0));
    const Bytes withBody = encodeFrame(FrameType::Ack, encode(AckBody{0x01020304}));
    EXPECT_EQ(withBody, (Bytes{0x52, 0x48, 1, 32, 0, 0, 0, 4, 1, 2, 3, 4}));
}

struct BodyCase {
    const char* name;
    Bytes encoded;
    Bytes expected;
};

TEST(HubCodec, BodiesEncodeToTheDocumentedBytes) {
    Message m;
    m.major = 100;
    m.minor = 2;
    m.routing = Routing::Unicast;
    m.delivery = Delivery::Reliable;
    m.senderId = 7;
    m.senderName = "gs";
    m.targetId = 0;
    m.targetName = "rosad";
    m.payload = {0xAA, 0xBB};
    const std::vector<BodyCase> cases = {
        {"Message", encode(MessageBody{5, m}), {0,   0,   0,   5,   0,   100, 0, 2, 0, 0,    0,
                                                0,   0,   7,   2,   'g', 's', 0, 0, 0, 0,    5,
                                                'r', 'o', 's', 'a', 'd', 0,   0, 0, 2, 0xAA, 0xBB}},
        {"SendResult",
         encode(SendResultBody{9, SendStatus::QueueFull, 3}),
         {0, 0, 0, 9, 1, 0, 0, 0, 3}},
        {"Subscribe any minor",
         encode(SubscribeBody{1, Subscription{301, std::nullopt, ""}}),
         {0, 0, 0, 1, 0x01, 0x2D, 0, 0, 0, 0}},
        {"Subscribe minor+sender",
         encode(SubscribeBody{1, Subscription{101, 4, "m"}}),
         {0, 0, 0, 1, 0, 101, 1, 0, 4, 1, 'm'}},
        {"Ping", encode(PingBody{2, 0, "x"}), {0, 0, 0, 2, 0, 0, 0, 0, 1, 'x'}},
        {"Pong", encode(PongBody{2, 6, PingStatus::NoSuchTarget}), {0, 0, 0, 2, 0, 0, 0, 6, 1}},
        {"Services",
         encode(ServicesBody{3, {Service{100, 0, Service::Role::Accepts, "led"}}}),
         {0, 0, 0, 3, 0, 1, 0, 100, 0, 0, 1, 0, 3, 'l', 'e', 'd'}},
        {"Error",
         encode(ErrorBody{4, ErrorCode::NameTaken, "no"}),
         {0, 0, 0, 4, 2, 0, 2, 'n', 'o'}},
    };
    for (const BodyCase& c : cases)
        EXPECT_EQ(c.encoded, c.expected) << c.name;
}

TEST(HubCodec, BodiesRoundTrip) {
    Message m;
    m.major = 301;
    m.minor = 65535;
    m.routing = Routing::Publish;
    m.delivery = Delivery::LatestOnly;
    m.senderId = 0xFFFFFFFF;
    m.senderName = std::string(64, 'n');
    m.payload = Bytes(100000, 0x5A);
    const MessageBody back = decodeMessage(encode(MessageBody{77, m}));
    EXPECT_EQ(back.requestId, 77u);
    EXPECT_EQ(back.message.major, 301);
    EXPECT_EQ(back.message.minor, 65535);
    EXPECT_EQ(back.message.routing, Routing::Publish);
    EXPECT_EQ(back.message.delivery, Delivery::LatestOnly);
    EXPECT_EQ(back.message.senderId, 0xFFFFFFFFu);
    EXPECT_EQ(back.message.senderName, m.senderName);
    EXPECT_EQ(back.message.payload, m.payload);

    ModuleListBody list{8,
                        {ModuleInfo{3, "rosad", {Service{100, 1, Service::Role::Provides, "d"}}},
                         ModuleInfo{4, "gs", {}}}};
    const ModuleListBody listBack = decodeModuleList(encode(list));
    ASSERT_EQ(listBack.modules.size(), 2u);
    EXPECT_EQ(listBack.modules[0].name, "rosad");
    EXPECT_EQ(listBack.modules[0].services, list.modules[0].services);
    EXPECT_EQ(listBack.modules[1].id, 4u);

    RegisterBody reg{1, "marker", 12, randomArray<kTokenBytes>()};
    const RegisterBody regBack = decodeRegister(encode(reg));
    EXPECT_EQ(regBack.name, "marker");
    EXPECT_EQ(regBack.reclaimId, 12u);
    EXPECT_EQ(regBack.token, reg.token);

    EXPECT_EQ(decodeStatsReply(encode(StatsReplyBody{5, "{\"a\":1}"})).json, "{\"a\":1}");
}

struct MalformedCase {
    const char* what;
    FrameType type;
    Bytes body;
    const char* messagePart;
};

TEST(HubCodec, MalformedBodiesAreRefusedNamingTheField) {
    Bytes message = encode(MessageBody{1, Message{}});
    Bytes longPayload = message;
    longPayload[longPayload.size() - 1] = 9;  // payload length 9, no bytes follow
    Bytes badRouting = message;
    badRouting[8] = 3;
    Bytes longName = encode(RegisterBody{1, "a", 0, {}});
    longName[4] = 65;
    const std::vector<MalformedCase> cases = {
        {"empty Hello", FrameType::Hello, {}, "client nonce"},
        {"short Auth", FrameType::Auth, Bytes(31, 0), "client mac"},
        {"Hello with extra", FrameType::Hello, Bytes(33, 0), "left over"},
        {"payload longer than frame", FrameType::Message, longPayload, "payload"},
        {"routing 3", FrameType::Message, badRouting, "routing"},
        {"name of 65 bytes", FrameType::Register, longName, "limit is 64"},
        {"truncated Subscribe", FrameType::Subscribe, {0, 0, 0, 1, 0}, "major"},
        {"has-minor 2", FrameType::Subscribe, {0, 0, 0, 1, 0, 1, 2, 0, 0, 0}, "has-minor"},
        {"service role 2",
         FrameType::DeclareServices,
         {0, 0, 0, 1, 0, 1, 0, 1, 0, 0, 2, 0, 0},
         "role"},
        {"AuthResult flag 7", FrameType::AuthResult, Bytes(33, 7), "accepted"},
        {"error code 0", FrameType::Error, {0, 0, 0, 1, 0, 0, 0}, "error code"},
        {"Heartbeat with body", FrameType::Heartbeat, {1}, "left over"},
        {"module count lies", FrameType::ModuleList, {0, 0, 0, 1, 0xFF, 0xFF}, "module id"},
    };
    for (const MalformedCase& c : cases) {
        try {
            validateBody(Frame{c.type, c.body});
            ADD_FAILURE() << c.what << ": accepted";
        } catch (const ProtocolError& e) {
            EXPECT_NE(std::string(e.what()).find(c.messagePart), std::string::npos)
                << c.what << ": " << e.what();
        }
    }
}

TEST(HubCodec, DecoderCutsAStreamFedByteByByte) {
    Bytes stream = encodeFrame(FrameType::Ack, encode(AckBody{1}));
    const Bytes second = encodeFrame(FrameType::Heartbeat, {});
    stream.insert(stream.end(), second.begin(), second.end());
    FrameDecoder decoder(1024);
    std::vector<Frame> frames;
    for (std::uint8_t b : stream) {
        decoder.feed(&b, 1);
        while (auto f = decoder.next())
            frames.push_back(*f);
    }
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0].type, FrameType::Ack);
    EXPECT_EQ(decodeAck(frames[0].body).requestId, 1u);
    EXPECT_EQ(frames[1].type, FrameType::Heartbeat);
    EXPECT_EQ(decoder.buffered(), 0u);
}

struct HeaderCase {
    const char* what;
    Bytes bytes;
    const char* messagePart;
};

TEST(HubCodec, BadHeadersAreRefusedBeforeTheBodyArrives) {
    const std::vector<HeaderCase> cases = {
        {"HTTP request", {'G', 'E', 'T', ' ', '/', ' ', 'H', 'T'}, "magic"},
        {"version 2", {0x52, 0x48, 2, 1, 0, 0, 0, 32}, "version 2"},
        {"type 99", header(99, 0), "unknown frame type 99"},
        {"4 GiB body", header(20, 0xFFFFFFFF), "exceeds the 1024-byte limit"},
        {"1025 bytes", header(20, 1025), "exceeds"},
    };
    for (const HeaderCase& c : cases) {
        FrameDecoder decoder(1024);
        try {
            decoder.feed(c.bytes.data(), c.bytes.size());
            decoder.next();
            ADD_FAILURE() << c.what << ": accepted";
        } catch (const ProtocolError& e) {
            EXPECT_NE(std::string(e.what()).find(c.messagePart), std::string::npos)
                << c.what << ": " << e.what();
        }
    }
}

TEST(HubCodec, HandshakeAcceptsTheSecretAndRefusesAnother) {
    const std::string secret = "0123456789abcdef-secret";
    HubHandshake hub(secret, randomArray<kNonceBytes>());
    ClientHandshake client(secret, randomArray<kNonceBytes>());
    FrameDecoder toHub(1024), toClient(1024);
    auto deliver = [](FrameDecoder& d, const Bytes& bytes) {
        d.feed(bytes.data(), bytes.size());
        return *d.next();
    };
    auto challenge = hub.onFrame(deliver(toHub, client.hello()));
    ASSERT_EQ(challenge.size(), 1u);
    auto auth = client.onFrame(deliver(toClient, challenge[0]));
    ASSERT_EQ(auth.size(), 1u);
    auto result = hub.onFrame(deliver(toHub, auth[0]));
    EXPECT_EQ(hub.verdict(), HubHandshake::Verdict::Accepted);
    client.onFrame(deliver(toClient, result[0]));
    EXPECT_EQ(client.verdict(), ClientHandshake::Verdict::Accepted);

    HubHandshake hub2(secret, randomArray<kNonceBytes>());
    ClientHandshake wrong("another-secret-of-enough-length", randomArray<kNonceBytes>());
    auto c2 = hub2.onFrame(deliver(toHub, wrong.hello()));
    auto a2 = wrong.onFrame(deliver(toClient, c2[0]));
    auto r2 = hub2.onFrame(deliver(toHub, a2[0]));
    EXPECT_EQ(hub2.verdict(), HubHandshake::Verdict::Refused);
    wrong.onFrame(deliver(toClient, r2[0]));
    EXPECT_EQ(wrong.verdict(), ClientHandshake::Verdict::Refused);
}

TEST(HubCodec, AHubWithoutTheSecretIsNotBelieved) {
    ClientHandshake client("0123456789abcdef-secret", randomArray<kNonceBytes>());
    client.onFrame(Frame{FrameType::Challenge, encode(ChallengeBody{randomArray<kNonceBytes>()})});
    // A fake hub says "accepted" but cannot compute the proof.
    client.onFrame(
        Frame{FrameType::AuthResult, encode(AuthResultBody{true, randomArray<kMacBytes>()})});
    EXPECT_EQ(client.verdict(), ClientHandshake::Verdict::Refused);
    EXPECT_NE(client.refusal().find("did not prove"), std::string::npos);
    // Nor is one that echoes the client's nonce back as its challenge.
    const Nonce mine = randomArray<kNonceBytes>();
    ClientHandshake echoed("0123456789abcdef-secret", mine);
    EXPECT_TRUE(echoed.onFrame(Frame{FrameType::Challenge, encode(ChallengeBody{mine})}).empty());
    EXPECT_EQ(echoed.verdict(), ClientHandshake::Verdict::Refused);
}

TEST(HubCodec, ACapturedAuthDoesNotOpenAnotherSession) {
    const std::string secret = "0123456789abcdef-secret";
    const Nonce clientNonce = randomArray<kNonceBytes>();
    HubHandshake first(secret, randomArray<kNonceBytes>());
    ClientHandshake client(secret, clientNonce);
    FrameDecoder d(1024);
    auto frameOf = [&](const Bytes& b) {
        d.feed(b.data(), b.size());
        return *d.next();
    };
    const Bytes hello = client.hello();
    auto challenge = first.onFrame(frameOf(hello));
    const Bytes auth = client.onFrame(frameOf(challenge[0]))[0];
    first.onFrame(frameOf(auth));
    ASSERT_EQ(first.verdict(), HubHandshake::Verdict::Accepted);
    // The eavesdropper replays Hello and Auth to a new session: a fresh hub nonce.
    HubHandshake second(secret, randomArray<kNonceBytes>());
    second.onFrame(frameOf(hello));
    second.onFrame(frameOf(auth));
    EXPECT_EQ(second.verdict(), HubHandshake::Verdict::Refused);
}

TEST(HubCodec, HandshakeRefusesFramesOutOfOrder) {
    HubHandshake hub("0123456789abcdef", randomArray<kNonceBytes>());
    EXPECT_THROW(hub.onFrame(Frame{FrameType::Auth, Bytes(32, 0)}), ProtocolError);
    HubHandshake hub2("0123456789abcdef", randomArray<kNonceBytes>());
    hub2.onFrame(Frame{FrameType::Hello, Bytes(32, 1)});
    EXPECT_THROW(hub2.onFrame(Frame{FrameType::Register, encode(RegisterBody{})}), ProtocolError);
}

TEST(HubCodec, ModuleNames) {
    EXPECT_TRUE(isValidModuleName("rosad.marker-1_x"));
    EXPECT_FALSE(isValidModuleName(""));
    EXPECT_FALSE(isValidModuleName("a b"));
    EXPECT_FALSE(isValidModuleName(std::string(65, 'a')));
    EXPECT_FALSE(isValidModuleName("caf\xc3\xa9"));
}

// A count too big for its u16 field is refused when encoding, never wrapped into a frame
// that says 0 services and carries 65536.
TEST(HubCodec, CountsThatDoNotFitTheirFieldAreRefusedNotWrapped) {
    const std::vector<Service> many(65536, Service{1, 0, Service::Role::Provides, ""});
    EXPECT_THROW(encode(ServicesBody{1, many}), std::length_error);
    ModuleListBody list{1, {}};
    list.modules.push_back(ModuleInfo{1, "m", many});
    EXPECT_THROW(encode(list), std::length_error);
    const std::vector<Service> most(65535, Service{1, 0, Service::Role::Provides, ""});
    EXPECT_EQ(decodeServices(encode(ServicesBody{1, most})).services.size(), 65535u);
}

// The decoder says when a frame has begun but is not whole (the hub's frame deadline), and
// gives its memory back when cleared.
TEST(HubCodec, TheDecoderTellsAnUnfinishedFrameFromWholeOnesAndGivesItsMemoryBack) {
    FrameDecoder decoder(1u << 20);
    EXPECT_FALSE(decoder.midFrame());
    const Bytes frame = encodeFrame(FrameType::Ack, encode(AckBody{7}));
    decoder.feed(frame.data(), 3);
    EXPECT_TRUE(decoder.midFrame()) << "inside the header";
    decoder.feed(frame.data() + 3, frame.size() - 4);
    EXPECT_TRUE(decoder.midFrame()) << "inside the body";
    decoder.feed(frame.data() + frame.size() - 1, 1);
    EXPECT_FALSE(decoder.midFrame()) << "a whole frame waiting owes nothing";
    ASSERT_TRUE(decoder.next());
    EXPECT_FALSE(decoder.midFrame());
    const Bytes big = encodeFrame(FrameType::Message, Bytes(100000, 1));
    decoder.feed(big.data(), 50000);
    EXPECT_GE(decoder.heldBytes(), 50000u);
    decoder.clear();
    EXPECT_EQ(decoder.heldBytes(), 0u);
    EXPECT_EQ(decoder.buffered(), 0u);
    EXPECT_FALSE(decoder.midFrame());
}

}  // namespace
}  // namespace rosa::hub::wire
