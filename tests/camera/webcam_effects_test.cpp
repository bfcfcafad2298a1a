// A field world's webcams (scene::WebcamEffects applied by camera::SimulatedCamera): JPEG
// round trip, blur while the head moves, dropped and late frames, jittered timestamps; and
// the PTU simulator's encoder zeros. The cameras run on the steady clock as the world's do
// (the sampler needs a clock that advances by itself), at a low frame rate so that a loaded
// machine still reads every frame.
#include "rosa/camera/simulated_camera.h"
#include "rosa/ptu/simulator.h"
#include "rosa/scene/field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "rosa/testing/camera_world.h"
#include "rosa/testing/thesis_calibration.h"

using namespace rosa;
using namespace std::chrono_literals;
using capture::Camera;

namespace {

struct StillWorld {
    scene::RoverPose pose;
    frames::PtuAngles angles;
    camera::WorldState probe() const {
        return rosa::testing::middleLedWorld(pose, angles, true, 0.05);
    }
};

struct Rig {
    calib::Calibration calibration = rosa::testing::thesisCalibration();
    std::shared_ptr<scene::Renderer> renderer = std::make_shared<scene::Renderer>(calibration);
    StillWorld world;
    std::unique_ptr<camera::WorldSampler> sampler;
    Rig() {
        world.pose.xMm = -3000;
        world.angles = scene::aimAt(calibration, scene::ledPositionBase(world.pose, Led::Middle));
        sampler = std::make_unique<camera::WorldSampler>([this] { return world.probe(); },
                                                         SteadyClock::instance(), 5ms);
    }
    camera::SimulatedCameraOptions options(const scene::WebcamEffects& webcam) const {
        camera::SimulatedCameraOptions o;
        o.framesPerSecond = 8;
        o.latencyFrames = 0.5;
        o.seed = 3;
        o.webcam = webcam;
        return o;
    }
};

double periodS() {
    return 1.0 / 8;
}

}  // namespace

TEST(WebcamEffects, AFieldCameraCompressesEachFrameAsJpeg) {
    Rig rig;
    scene::WebcamEffects w;
    w.jpegQuality = 75;
    camera::SimulatedCamera cam(Camera::Left, rig.renderer, *rig.sampler, rig.options(w));
    const camera::Frame f = cam.nextFrame(2s);
    // The very frame the nominal camera renders for this number, through a JPEG round trip.
    const cv::Mat raw =
        rig.renderer->render(Camera::Left, rig.world.angles, rig.world.pose, rig.world.probe().leds,
                             3 * 1000003ULL + f.sequence * 2);
    EXPECT_EQ(cv::norm(f.image, camera::jpegRoundTrip(raw, 75), cv::NORM_INF), 0);
    EXPECT_GT(cv::norm(f.image, raw, cv::NORM_INF), 0);                 // lossy
    EXPECT_LT(cv::norm(f.image, raw, cv::NORM_L1) / raw.total(), 3.0);  // but close
    EXPECT_THROW(camera::jpegRoundTrip(raw, 0), std::invalid_argument);
}

TEST(WebcamEffects, ADroppedFrameNeverArrives) {
    Rig rig;
    scene::WebcamEffects w;
    w.seed = 17;
    w.dropProbability = 0.3;
    camera::SimulatedCamera cam(Camera::Left, rig.renderer, *rig.sampler, rig.options(w));
    std::set<std::uint64_t> read;
    for (int i = 0; i < 8; ++i)
        read.insert(cam.nextFrame(2s).sequence);
    int droppedInRange = 0;
    for (std::uint64_t k = *read.begin(); k <= *read.rbegin(); ++k) {
        if (w.dropped(k)) {
            ++droppedInRange;
            EXPECT_EQ(read.count(k), 0u) << "frame " << k << " was dropped, yet read";
        }
    }
    for (std::uint64_t k : read)
        EXPECT_FALSE(w.dropped(k));
    EXPECT_GE(droppedInRange, 1);
    // The same seed drops the same frames.
    scene::WebcamEffects again = w;
    for (std::uint64_t k = 1; k < 100; ++k)
        EXPECT_EQ(again.dropped(k), w.dropped(k));
}

TEST(WebcamEffects, ALateFrameArrivesLateAndHoldsUpTheOnesBehindIt) {
    Rig rig;
    scene::WebcamEffects w;
    w.seed = 5;
    w.lateProbability = 0.5;
    w.lateMaxFrames = 1.0;
    camera::SimulatedCamera cam(Camera::Left, rig.renderer, *rig.sampler, rig.options(w));
    int late = 0;
    std::uint64_t last = 0;
    for (int i = 0; i < 6; ++i) {
        const camera::Frame f = cam.nextFrame(2s);
        const TimePoint now = SteadyClock::instance().now();
        EXPECT_GT(f.sequence, last);  // in order
        last = f.sequence;
        const double lateness = w.latenessFrames(f.sequence);
        late += lateness > 0 ? 1 : 0;
        // Not before its exposure's end, the latency and its own lateness.
        EXPECT_GE(toSeconds(now - f.exposureEnd), (0.5 + lateness) * periodS() - 1e-3);
    }
    EXPECT_GE(late, 1);
}

TEST(WebcamEffects, TimestampsAreJitteredByTheDrawnAmount) {
    Rig rig;
    scene::WebcamEffects w;
    w.seed = 9;
    w.timestampJitterMs = 2.0;
    camera::SimulatedCamera jittered(Camera::Left, rig.renderer, *rig.sampler, rig.options(w));
    camera::SimulatedCamera exact(Camera::Right, rig.renderer, *rig.sampler, rig.options({}));
    int consecutive = 0;
    camera::Frame a = jittered.nextFrame(2s), e0 = exact.nextFrame(2s);
    for (int i = 0; i < 4; ++i) {
        const camera::Frame b = jittered.nextFrame(2s), e1 = exact.nextFrame(2s);
        if (b.sequence == a.sequence + 1) {
            ++consecutive;
            const double expected =
                periodS() + (w.jitterMs(b.sequence) - w.jitterMs(a.sequence)) / 1000;
            EXPECT_NEAR(toSeconds(b.exposureEnd - a.exposureEnd), expected, 2e-6);
            EXPECT_GT(std::fabs(w.jitterMs(b.sequence)), 0);
        }
        if (e1.sequence == e0.sequence + 1) {
            EXPECT_NEAR(toSeconds(e1.exposureEnd - e0.exposureEnd), periodS(), 2e-6);
        }
        a = b;
        e0 = e1;
    }
    EXPECT_GE(consecutive, 1);
    // Clipped at 3 sigma.
    for (std::uint64_t k = 1; k < 2000; ++k)
        EXPECT_LE(std::fabs(w.jitterMs(k)), 6.0 + 1e-9);
}

TEST(WebcamEffects, MotionBlurSmearsAlongTheMotionAndKeepsTheFlux) {
    cv::Mat dot(41, 41, CV_8U, cv::Scalar(0));
    dot.at<uint8_t>(20, 20) = 250;
    cv::Mat in;
    dot.convertTo(in, CV_32F);
    const cv::Mat out = camera::motionBlur(in, {10, 0});
    double flux = 0, sx = 0, sxx = 0, syy = 0;
    for (int v = 0; v < out.rows; ++v)
        for (int u = 0; u < out.cols; ++u) {
            const double w = out.at<float>(v, u);
            flux += w;
            sx += w * (u - 20);
            sxx += w * (u - 20) * (u - 20);
            syy += w * (v - 20) * (v - 20);
        }
    EXPECT_NEAR(flux, 250, 0.5);
    EXPECT_NEAR(sx / flux, 0, 0.05);
    // A 10 px segment: variance L^2/12 = 8.3 (plus the bilinear deposit's ~0.1).
    EXPECT_NEAR(sxx / flux, 100.0 / 12, 0.6);
    EXPECT_LT(syy / flux, 0.05);
    // Under half a pixel: untouched.
    EXPECT_EQ(cv::norm(camera::motionBlur(in, {0.3, 0.2}), in, cv::NORM_INF), 0);
}

TEST(WebcamEffects, AFieldCameraBlursWhileThePtuPans) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    auto renderer = std::make_shared<scene::Renderer>(calibration);
    scene::RoverPose pose;
    pose.xMm = -3000;
    const frames::PtuAngles aim =
        scene::aimAt(calibration, scene::ledPositionBase(pose, Led::Middle));
    const TimePoint start = SteadyClock::instance().now();
    // The head pans at 4 deg/s: over a 8 fps frame's 0.11 s exposure, ~0.45 deg, ~6 px.
    auto probe = [&] {
        camera::WorldState s = rosa::testing::middleLedWorld(pose, aim, true, 0.05);
        s.ptu.panDeg += 4 * toSeconds(SteadyClock::instance().now() - start);
        return s;
    };
    camera::WorldSampler sampler(probe, SteadyClock::instance(), 5ms);
    camera::SimulatedCameraOptions o;
    o.framesPerSecond = 8;
    o.latencyFrames = 0.5;
    camera::SimulatedCameraOptions blurred = o;
    blurred.webcam.motionBlur = true;
    camera::SimulatedCamera a(Camera::Left, renderer, sampler, o);
    camera::SimulatedCamera b(Camera::Left, renderer, sampler, blurred);
    // Spot width along x: the blurred camera's is wider, its peak lower.
    auto widthAndPeak = [](const cv::Mat& image) {
        double peak = 0;
        cv::Point at;
        cv::minMaxLoc(image, nullptr, &peak, nullptr, &at);
        double flux = 0, sx = 0, sxx = 0;
        for (int u = at.x - 10; u <= at.x + 10; ++u) {
            const double w = std::max(0.0, image.at<uint8_t>(at.y, u) - 60.0);
            flux += w;
            sx += w * u;
            sxx += w * u * u;
        }
        const double mean = sx / flux;
        return std::make_pair(std::sqrt(sxx / flux - mean * mean), peak);
    };
    const auto [wa, pa] = widthAndPeak(a.nextFrame(2s).image);
    const auto [wb, pb] = widthAndPeak(b.nextFrame(2s).image);
    EXPECT_GT(wb, wa + 0.5);
    EXPECT_LT(pb, pa);
}

TEST(FieldPtu, EncoderZerosShowInThePhysicalAnglesNotOnTheWire) {
    ptu::SimulatorConfig config;
    config.panZeroDeg = 0.07;
    config.tiltZeroDeg = -0.04;
    ptu::Simulator sim(config, SteadyClock::instance());
    const ptu::SimulatorState s = sim.state();
    EXPECT_EQ(s.panPosition, 0);
    EXPECT_DOUBLE_EQ(s.panDeg, 0.07);
    EXPECT_DOUBLE_EQ(s.tiltDeg, -0.04);
    ptu::Simulator nominal(ptu::SimulatorConfig{}, SteadyClock::instance());
    EXPECT_EQ(nominal.state().panDeg, 0.0);
    config.panZeroDeg = 10;
    EXPECT_THROW(ptu::Simulator(config, SteadyClock::instance()), std::invalid_argument);
    config.panZeroDeg = NAN;
    EXPECT_THROW(ptu::Simulator(config, SteadyClock::instance()), std::invalid_argument);
}

TEST(FieldPtu, AFieldWorldsWebcamsAreDrawnFromItsSeed) {
    const scene::FieldWorld w =
        scene::drawFieldWorld(rosa::testing::thesisCalibration(), scene::FieldEffects{});
    EXPECT_NE(w.left.seed, w.right.seed);  // each camera its own fate
    EXPECT_EQ(w.left.jpegQuality, 75);
    EXPECT_TRUE(w.left.motionBlur);
    EXPECT_EQ(w.left.dropProbability, 0.02);
    scene::FieldEffects off = scene::FieldEffects::none();
    EXPECT_FALSE(scene::drawFieldWorld(rosa::testing::thesisCalibration(), off).left.any());
}
