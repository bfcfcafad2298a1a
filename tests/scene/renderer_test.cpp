// The renderer is an honest camera: spots where the lens puts them, of the size and flux
// an 8 mm LED has at that range, with the noise it claims. Noise-free renders isolate the
// optics; one noisy pair checks the noise. Image-heavy, so few renders.
#include "rosa/scene/renderer.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/scene.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace rosa;
using capture::Camera;
using rosa::Led;
using rosa::testing::noiseFree;

namespace {

struct Moments {
    double flux = 0, x = 0, y = 0, varX = 0;
};

// Flux-weighted moments of (on - off) in a window around `centre` (no threshold).
Moments moments(const cv::Mat& off, const cv::Mat& on, const Eigen::Vector2d& centre, int half) {
    Moments m;
    double sx = 0, sy = 0, sxx = 0;
    for (int v = static_cast<int>(centre.y()) - half; v <= static_cast<int>(centre.y()) + half;
         ++v) {
        for (int u = static_cast<int>(centre.x()) - half; u <= static_cast<int>(centre.x()) + half;
             ++u) {
            const double w = on.at<uint8_t>(v, u) - off.at<uint8_t>(v, u);
            m.flux += w;
            sx += w * u;
            sy += w * v;
            sxx += w * u * u;
        }
    }
    m.x = sx / m.flux;
    m.y = sy / m.flux;
    m.varX = sxx / m.flux - m.x * m.x;
    return m;
}

}  // namespace

TEST(SceneRenderer, SpotSitsAtTheDistortedProjectionWithTheRightSizeAndFlux) {
    const scene::Realism realism = noiseFree();
    const scene::Renderer renderer(rosa::testing::thesisCalibration(), realism);
    scene::RoverPose pose;
    pose.xMm = -2500;
    pose.yMm = -600;  // off-centre in the right image, where the lens distorts
    const frames::PtuAngles angles = scene::aimAt(
        rosa::testing::thesisCalibration(), scene::ledPositionBase(pose, Led::Middle), {120, 90});
    const double brightness = 0.02;
    const scene::LedStates lit{{Led::Middle, {true, brightness}}};
    for (Camera camera : {Camera::Left, Camera::Right}) {
        const auto truth = renderer.truth(camera, angles, pose, Led::Middle);
        ASSERT_TRUE(truth.visible);
        const cv::Mat off = renderer.render(camera, angles, pose, {}, 1);
        const cv::Mat on = renderer.render(camera, angles, pose, lit, 1);
        const Moments m = moments(off, on, truth.pixel, 8);
        // Flux of a disc of the LED's apparent diameter: L b pi r^2. 8-bit rounding of
        // ~150 pixels changes it by at most ~150 * 0.5 / sqrt(3) grey levels, about 2 %.
        const double r = truth.diameterPx / 2;
        const double flux = realism.ledFullRadianceDn * brightness * M_PI * r * r;
        EXPECT_NEAR(m.flux, flux, 0.03 * flux);
        // Centroid at the distorted projection of the LED's centre: rounding noise of the
        // weighted mean is under 0.01 px here.
        EXPECT_NEAR(m.x, truth.pixel.x(), 0.02);
        EXPECT_NEAR(m.y, truth.pixel.y(), 0.02);
        // Width: disc (r^2/4) blurred by the PSF (sigma^2) and the pixel (1/12), +-15 %.
        const double var = r * r / 4 + realism.psfSigmaPx * realism.psfSigmaPx + 1.0 / 12;
        EXPECT_NEAR(m.varX, var, 0.15 * var);
        if (camera == Camera::Left) {
            // The ideal pinhole would put it elsewhere by well over the tolerance above.
            const Eigen::Vector2d ideal =
                rosa::testing::thesisCalibration().left.projectIdeal(truth.cameraMm);
            EXPECT_GT((ideal - truth.pixel).norm(), 0.5);
        }
    }
}

TEST(SceneRenderer, UnresolvedFluxFallsWithTheSquareOfRange) {
    const scene::Renderer renderer(rosa::testing::thesisCalibration(), noiseFree());
    double flux[2];
    for (int i = 0; i < 2; ++i) {
        scene::RoverPose pose;
        pose.xMm = i == 0 ? -5000 : -10000;
        const auto a = scene::aimAt(rosa::testing::thesisCalibration(),
                                    scene::ledPositionBase(pose, Led::Middle));
        const auto truth = renderer.truth(Camera::Left, a, pose, Led::Middle);
        const cv::Mat off = renderer.render(Camera::Left, a, pose, {}, 1);
        const cv::Mat on = renderer.render(Camera::Left, a, pose, {{Led::Middle, {true, 0.03}}}, 1);
        flux[i] = moments(off, on, truth.pixel, 6).flux;
        if (i == 0) {
            EXPECT_NEAR((truth.pixel - Eigen::Vector2d(320, 240)).norm(), 0, 1e-6);  // aimAt
        }
    }
    // (0.03 keeps the 5 m spot below saturation.) Twice the range, a quarter of the flux (the
    // ranges differ by 2.0 within 1 %).
    EXPECT_NEAR(flux[0] / flux[1], 4.0, 0.2);
}

TEST(SceneRenderer, NoiseIsWhatTheRealismSays) {
    scene::Realism realism;  // defaults
    realism.ambientChange = 0;
    const scene::Renderer renderer(rosa::testing::thesisCalibration(), realism);
    scene::RoverPose pose;
    const auto a =
        scene::aimAt(rosa::testing::thesisCalibration(), scene::ledPositionBase(pose, Led::Middle));
    const cv::Mat f1 = renderer.render(Camera::Left, a, pose, {}, 11);
    const cv::Mat f2 = renderer.render(Camera::Left, a, pose, {}, 12);
    EXPECT_EQ(cv::norm(f1, renderer.render(Camera::Left, a, pose, {}, 11), cv::NORM_INF), 0);
    cv::Mat d;
    cv::subtract(f1, f2, d, cv::noArray(), CV_32F);
    cv::Scalar mean, sd;
    cv::meanStdDev(d, mean, sd);
    cv::Scalar level = cv::mean(f1);
    // Difference of two frames: 2 (read^2 + level / e) + 2/12 for the 8-bit rounding.
    const double expected = std::sqrt(
        2 * (realism.readNoiseDn * realism.readNoiseDn + level[0] / realism.electronsPerDn) +
        2.0 / 12);
    EXPECT_NEAR(sd[0], expected, 0.1 * expected);
    EXPECT_NEAR(mean[0], 0, 0.05);
}
