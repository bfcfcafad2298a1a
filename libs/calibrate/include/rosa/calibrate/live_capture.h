#pragma once
// Capturing calibration views live (docs/calibration.md, "Capturing the views"): frames
// from the lander's two cameras (real or simulated, through rosa::camera's seam) with the
// PTU's angles of each, into a CaptureSession, which says after each view whether the board
// was found and how well the views so far cover each image.

#include <functional>
#include <memory>
#include <vector>

#include "rosa/calibrate/views.h"
#include "rosa/camera/frame_source.h"
#include "rosa/capture/capture_set.h"
#include "rosa/ptu/driver.h"
#include "rosa/scene/chessboard.h"

namespace rosa::calibrate {

struct LiveView {
    frames::PtuAngles angles;
    CaptureSession::Added added;
    nlohmann::json status;  // the session's status after this view
};

// One view at the PTU's present orientation: a frame of each camera exposed wholly after
// `after` (the moment the PTU stopped), read back angles from `ptu` when given.
LiveView captureView(camera::FrameSource& left, camera::FrameSource& right, ptu::Driver* ptu,
                     TimePoint after, CaptureSession& session,
                     Duration timeout = std::chrono::seconds(3));

// For each orientation of `plan`: move the PTU there (never past its limits), wait for it to
// stop, take the view. `progress` hears each view as it is taken.
std::vector<LiveView> capturePtuViews(camera::FrameSource& left, camera::FrameSource& right,
                                      ptu::Driver& ptu, const std::vector<frames::PtuAngles>& plan,
                                      CaptureSession& session, Clock& clock,
                                      const std::function<void(const LiveView&)>& progress = {});

// A grid of PTU orientations for the PTU calibration: pans x tilts, e.g. pan -20..20 by 10
// and tilt -40..-20 by 10 (15 views), the board staying in view of both cameras.
std::vector<frames::PtuAngles> ptuPlan(double panFrom, double panTo, double panStep,
                                       double tiltFrom, double tiltTo, double tiltStep);

// The simulated stereo head in front of a chessboard fixed on the site (as the thesis laid
// its board on the ground for Table 4): each frame renders the board through the camera's
// true lens at the angles the PTU has really reached (asked of `ptuAngles`), at the
// camera's frame rate.
class SimulatedBoardCamera final : public camera::FrameSource {
  public:
    SimulatedBoardCamera(const calib::Calibration& calibration, capture::Camera which,
                         scene::ChessboardSpec board, Eigen::Isometry3d boardToBase,
                         std::function<frames::PtuAngles()> ptuAngles,
                         Clock& clock = SteadyClock::instance(), double framesPerSecond = 15);

    std::string description() const override;
    cv::Size frameSize() const override { return renderer_.camera().imageSize; }
    double framesPerSecond() const override { return fps_; }
    camera::Frame nextFrame(Duration timeout) override;

  private:
    calib::Calibration calibration_;
    capture::Camera which_;
    scene::ChessboardSpec board_;
    Eigen::Isometry3d boardToBase_;
    std::function<frames::PtuAngles()> ptuAngles_;
    Clock& clock_;
    double fps_;
    scene::ChessboardRenderer renderer_;
    frames::LanderFrames frames_;
    TimePoint origin_;
    std::uint64_t sequence_ = 0;
};

// Where the thesis's board lay for Table 4: the calibration's world frame (R1, T1: board to
// the left camera at the PTU's initial orientation), carried to the base frame.
Eigen::Isometry3d worldBoardToBase(const calib::Calibration& calibration);

}  // namespace rosa::calibrate
