#include "rosa/rosad_camera/frame_source.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>

#include "rosa/rosad/simulated_rover.h"
#include "rosa/scene/rover_camera.h"

namespace rosa::rosad_camera {
namespace {

class V4l2Source final : public FrameSource {
  public:
    explicit V4l2Source(int device) : device_(device) {}
    ~V4l2Source() override { close(); }

    std::string description() const override {
        return "V4L2 device " + std::to_string(device_) + " (/dev/video" + std::to_string(device_) +
               ")";
    }

    void open(int width, int height) override {
        close();
        capture_.open(device_, cv::CAP_V4L2);
        if (!capture_.isOpened())
            throw CameraError("cannot open " + description() +
                              ": no such camera, or it is busy or not readable");
        // MJPG first: the only format most USB webcams deliver at 640x480 and 15 fps.
        capture_.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'));
        capture_.set(cv::CAP_PROP_FRAME_WIDTH, width);
        capture_.set(cv::CAP_PROP_FRAME_HEIGHT, height);
        capture_.set(cv::CAP_PROP_BUFFERSIZE, 1);  // the newest frame, not a backlog
        const int gotWidth = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
        const int gotHeight = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
        refused_.clear();
        if (gotWidth != width || gotHeight != height)
            refused_ = "asked " + std::to_string(width) + "x" + std::to_string(height) +
                       ", the driver gives " + std::to_string(gotWidth) + "x" +
                       std::to_string(gotHeight);
    }

    std::string refused() const override { return refused_; }

    cv::Mat grab() override {
        cv::Mat frame;
        if (!capture_.isOpened() || !capture_.read(frame) || frame.empty())
            throw CameraError("no frame from " + description() + ": unplugged or stalled");
        if (frame.channels() == 1) {
            cv::Mat bgr;
            cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
            return bgr;
        }
        return frame;
    }

    void close() override {
        if (capture_.isOpened())
            capture_.release();
    }

  private:
    int device_;
    cv::VideoCapture capture_;
    std::string refused_;
};

class SimulatedSource final : public FrameSource {
  public:
    explicit SimulatedSource(const rosad::SimulatedRover& rover) : rover_(rover) {}

    std::string description() const override { return "simulated rover camera"; }

    void open(int width, int height) override {
        scene::RoverCameraOptions options;
        options.width = width;
        options.height = height;
        renderer_ = std::make_unique<scene::RoverCameraRenderer>(options);
    }

    cv::Mat grab() override {
        if (!renderer_)
            throw CameraError("the simulated camera is off");
        scene::RoverCameraPose pose{-3000, 0, 0};
        if (const auto truth = rover_.truePose())
            pose = {truth->xMm, truth->yMm, truth->headingDeg};
        return renderer_->render(pose, ++frames_);
    }

    void close() override { renderer_.reset(); }

  private:
    const rosad::SimulatedRover& rover_;
    std::unique_ptr<scene::RoverCameraRenderer> renderer_;
    std::uint64_t frames_ = 0;
};

class FaultySource final : public FrameSource {
  public:
    FaultySource(std::unique_ptr<FrameSource> inner, std::shared_ptr<CameraFaults> faults)
        : inner_(std::move(inner)), faults_(std::move(faults)) {}

    std::string description() const override { return inner_->description(); }
    void open(int width, int height) override {
        if (faults_->unplugged)
            throw CameraError("cannot open " + description() + ": no such device (unplugged)");
        inner_->open(width, height);
    }
    std::string refused() const override { return inner_->refused(); }
    cv::Mat grab() override {
        if (faults_->unplugged)
            throw CameraError("no frame from " + description() + ": unplugged");
        return inner_->grab();
    }
    void close() override { inner_->close(); }

  private:
    std::unique_ptr<FrameSource> inner_;
    std::shared_ptr<CameraFaults> faults_;
};

}  // namespace

std::unique_ptr<FrameSource> makeV4l2Source(int deviceId) {
    return std::make_unique<V4l2Source>(deviceId);
}

std::unique_ptr<FrameSource> makeSimulatedSource(const rosad::SimulatedRover& rover) {
    return std::make_unique<SimulatedSource>(rover);
}

std::unique_ptr<FrameSource> withFaults(std::unique_ptr<FrameSource> source,
                                        std::shared_ptr<CameraFaults> faults) {
    return std::make_unique<FaultySource>(std::move(source), std::move(faults));
}

}  // namespace rosa::rosad_camera
