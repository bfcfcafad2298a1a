#include <gtest/gtest.h>

#include "rosa/core/endpoint.h"

TEST(Endpoint, ParsesHostAndPort) {
    const auto e = rosa::parseEndpoint("127.0.0.1:5600");
    EXPECT_EQ(e.host, "127.0.0.1");
    EXPECT_EQ(e.port, 5600);
    EXPECT_EQ(rosa::parseEndpoint("[::1]:0").host, "::1");
    EXPECT_EQ(rosa::parseEndpoint("[::1]:7").toString(), "[::1]:7");
}

TEST(Endpoint, RejectsMalformedText) {
    for (const char* bad : {"", "localhost", ":5600", "host:", "host:65536", "host:12a"}) {
        EXPECT_THROW(rosa::parseEndpoint(bad), std::invalid_argument) << bad;
    }
}
