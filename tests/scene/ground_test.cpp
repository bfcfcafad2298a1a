// The one ground of the simulated site (rosa/scene/ground.h): the lander cameras and the
// rover camera render it from the same formula. The checksums below were taken from the
// renders before the two copies of the formula became one; the same inputs must still give
// the very same bytes (change them only with a deliberate change of the look, and say so).
#include "rosa/scene/ground.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "rosa/scene/renderer.h"
#include "rosa/scene/rover_camera.h"
#include "rosa/testing/thesis_calibration.h"

using namespace rosa;
using capture::Camera;

namespace {

// FNV-1a over the pixel bytes, row by row (rows may be padded).
std::uint64_t checksum(const cv::Mat& image) {
    std::uint64_t h = 1469598103934665603ULL;
    const int rowBytes = image.cols * static_cast<int>(image.elemSize());
    for (int v = 0; v < image.rows; ++v) {
        const auto* p = image.ptr<std::uint8_t>(v);
        for (int i = 0; i < rowBytes; ++i) {
            h ^= p[i];
            h *= 1099511628211ULL;
        }
    }
    return h;
}

}  // namespace

TEST(Ground, LanderCameraRendersAreTheSameBytesAsBeforeTheFormulaWasShared) {
    const scene::Renderer renderer(rosa::testing::thesisCalibration());
    scene::RoverPose pose;
    pose.xMm = -4000;
    pose.yMm = 600;
    const frames::PtuAngles down{10, -25}, ahead{-20, -8};
    const scene::LedStates lit{{Led::Middle, {true, 0.5}}};
    const std::uint64_t sums[] = {
        checksum(renderer.render(Camera::Left, down, pose, {}, 7)),
        checksum(renderer.render(Camera::Right, down, pose, lit, 8)),
        checksum(renderer.render(Camera::Left, ahead, pose, {}, 9)),
    };
    const std::uint64_t before[] = {5477586792161794079ULL, 8557011222641172162ULL,
                                    1134570395703124287ULL};
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(sums[i], before[i]) << "render " << i;
}

TEST(Ground, RoverCameraRendersAreTheSameBytesAsBeforeTheFormulaWasShared) {
    const scene::RoverCameraRenderer renderer;
    const std::uint64_t sums[] = {
        checksum(renderer.render({-2000, 0, 180}, 1)),
        checksum(renderer.render({-5300, 1200, 35}, 2)),
        checksum(renderer.render({-800, -400, 0}, 3)),  // facing the lander
    };
    const std::uint64_t before[] = {13759282490478525721ULL, 15239367380630174601ULL,
                                    6708429789088744850ULL};
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(sums[i], before[i]) << "render " << i;
}
