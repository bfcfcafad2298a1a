#include "rosa/calibrate/live_capture.h"

#include <cmath>

namespace rosa::calibrate {

LiveView captureView(camera::FrameSource& left, camera::FrameSource& right, ptu::Driver* ptu,
                     TimePoint after, CaptureSession& session, Duration timeout) {
    LiveView view;
    if (ptu) {
        const ptu::Angles a = ptu->position();
        view.angles = {a.panDeg, a.tiltDeg};
    }
    const camera::Frame l = left.frameExposedAfter(after, timeout);
    const camera::Frame r = right.frameExposedAfter(after, timeout);
    view.added = session.add(l.image, r.image, view.angles);
    view.status = session.status();
    return view;
}

std::vector<LiveView> capturePtuViews(camera::FrameSource& left, camera::FrameSource& right,
                                      ptu::Driver& ptu, const std::vector<frames::PtuAngles>& plan,
                                      CaptureSession& session, Clock& clock,
                                      const std::function<void(const LiveView&)>& progress) {
    std::vector<LiveView> views;
    for (const frames::PtuAngles& a : plan) {
        ptu.moveTo(a.panDeg, a.tiltDeg);  // LimitError before anything is sent if refused
        ptu.awaitMotion();
        views.push_back(captureView(left, right, &ptu, clock.now(), session));
        if (progress)
            progress(views.back());
    }
    return views;
}

std::vector<frames::PtuAngles> ptuPlan(double panFrom, double panTo, double panStep,
                                       double tiltFrom, double tiltTo, double tiltStep) {
    for (double v : {panFrom, panTo, panStep, tiltFrom, tiltTo, tiltStep})
        if (!std::isfinite(v))
            throw CalibrateError("the PTU plan's angles must be finite");
    if (!(panStep > 0) || !(tiltStep > 0) || panTo < panFrom || tiltTo < tiltFrom)
        throw CalibrateError("the PTU plan needs from <= to and positive steps");
    // Counted before anything is made: a tiny step must not run the machine out of memory.
    const double pans = std::floor((panTo - panFrom) / panStep + 1e-9) + 1;
    const double tilts = std::floor((tiltTo - tiltFrom) / tiltStep + 1e-9) + 1;
    if (!(pans * tilts <= 400))
        throw CalibrateError("the PTU plan would have " + std::to_string(pans * tilts) +
                             " views: at most 400");
    std::vector<frames::PtuAngles> plan;
    for (int j = 0; j < static_cast<int>(tilts); ++j)
        for (int i = 0; i < static_cast<int>(pans); ++i)
            plan.push_back({panFrom + i * panStep, tiltFrom + j * tiltStep});
    return plan;
}

SimulatedBoardCamera::SimulatedBoardCamera(const calib::Calibration& calibration,
                                           capture::Camera which, scene::ChessboardSpec board,
                                           Eigen::Isometry3d boardToBase,
                                           std::function<frames::PtuAngles()> ptuAngles,
                                           Clock& clock, double framesPerSecond)
    : calibration_(calibration),
      which_(which),
      board_(board),
      boardToBase_(boardToBase),
      ptuAngles_(std::move(ptuAngles)),
      clock_(clock),
      fps_(framesPerSecond),
      renderer_(which == capture::Camera::Left ? calibration.left : calibration.right),
      frames_(calibration.lander),
      origin_(clock.now()) {
    if (!(fps_ > 0 && fps_ <= 120))
        throw CalibrateError("simulated board camera: fps must be in (0, 120]");
}

std::string SimulatedBoardCamera::description() const {
    return std::string("simulated ") + capture::toString(which_) + " camera (chessboard)";
}

camera::Frame SimulatedBoardCamera::nextFrame(Duration timeout) {
    const Duration period = fromSeconds(1.0 / fps_);
    // The next frame boundary after now: its exposure is the frame before it.
    const double k = std::floor(toSeconds(clock_.now() - origin_) / toSeconds(period)) + 1;
    const TimePoint end = origin_ + fromSeconds(k * toSeconds(period));
    if (end - clock_.now() > timeout)
        throw camera::CameraError(description() + ": no frame within the time-out");
    clock_.sleepFor(end - clock_.now());
    const frames::PtuAngles angles = ptuAngles_();
    Eigen::Isometry3d cameraToBase = frames_.leftCameraToBase(angles);
    if (which_ == capture::Camera::Right) {
        Eigen::Isometry3d leftToRight = Eigen::Isometry3d::Identity();
        leftToRight.linear() = calibration_.stereo.R;
        leftToRight.translation() = calibration_.stereo.T;
        cameraToBase = cameraToBase * leftToRight.inverse();
    }
    camera::Frame frame;
    frame.sequence = ++sequence_;
    frame.exposureEnd = end;
    frame.exposure = period * 9 / 10;
    frame.image = renderer_.render(board_, cameraToBase.inverse() * boardToBase_,
                                   sequence_ * 2 + (which_ == capture::Camera::Left ? 0 : 1));
    return frame;
}

Eigen::Isometry3d worldBoardToBase(const calib::Calibration& calibration) {
    const frames::LanderFrames frames(calibration.lander);
    Eigen::Isometry3d boardToCamera = Eigen::Isometry3d::Identity();
    boardToCamera.linear() = calibration.lander.R1;
    boardToCamera.translation() = calibration.lander.T1;
    return frames.leftCameraToBase({0, 0}) * boardToCamera;
}

}  // namespace rosa::calibrate
