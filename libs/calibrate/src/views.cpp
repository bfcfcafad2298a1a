#include "rosa/calibrate/views.h"

#include "rosa/capture/capture_set.h"

#include <cstdio>

namespace rosa::calibrate {

void writeCalibrationView(const std::filesystem::path& dir, const CalibrationView& view) {
    capture::CaptureSet set;
    set.manifest.panDeg = view.angles.panDeg;
    set.manifest.tiltDeg = view.angles.tiltDeg;
    nlohmann::json truth = view.truth.is_object() ? view.truth : nlohmann::json::object();
    truth["purpose"] = "calibration-view";
    set.manifest.truth = truth;
    bool sized = false;
    for (const auto& [camera, image, file] :
         {std::tuple{capture::Camera::Left, view.left, "left.png"},
          std::tuple{capture::Camera::Right, view.right, "right.png"}}) {
        if (image.empty()) {
            continue;
        }
        if (!sized) {
            set.manifest.imageSize = image.size();
            sized = true;
        }
        capture::Frame frame;
        frame.camera = camera;
        frame.file = file;
        set.manifest.frames.push_back(frame);
        set.images.push_back(image);
    }
    if (set.images.empty()) {
        throw CalibrateError(dir.string() + ": a calibration view needs at least one image");
    }
    try {
        capture::writeCaptureSet(dir, set);
    } catch (const capture::CaptureError& e) {
        throw CalibrateError(e.what());
    }
}

CalibrationView readCalibrationView(const std::filesystem::path& dir) {
    capture::CaptureSet set;
    try {
        set = capture::readCaptureSet(dir);
    } catch (const capture::CaptureError& e) {
        throw CalibrateError(e.what());
    }
    CalibrationView view;
    view.angles = {set.manifest.panDeg, set.manifest.tiltDeg};
    if (set.manifest.truth) {
        view.truth = *set.manifest.truth;
    }
    const auto left = set.exposures(capture::Camera::Left, {});
    const auto right = set.exposures(capture::Camera::Right, {});
    if (left.empty() && right.empty()) {
        throw CalibrateError(dir.string() + ": no frame with every LED off (the board views)");
    }
    const cv::Rect whole({0, 0}, set.manifest.imageSize);
    if ((!left.empty() && left.region != whole) || (!right.empty() && right.region != whole)) {
        throw CalibrateError(dir.string() + ": calibration views must be whole frames, not crops");
    }
    if (!left.empty()) {
        view.left = left.images.front();
    }
    if (!right.empty()) {
        view.right = right.images.front();
    }
    return view;
}

std::vector<PtuView> detectPtuViews(const std::vector<std::filesystem::path>& dirs,
                                    const BoardSpec& board, const Progress& progress) {
    std::vector<PtuView> out;
    for (size_t i = 0; i < dirs.size(); ++i) {
        const CalibrationView view = readCalibrationView(dirs[i]);
        PtuView p;
        p.source = dirs[i].string();
        p.angles = view.angles;
        if (!view.left.empty()) {
            p.left = detectBoard(view.left, board);
        }
        if (!view.right.empty()) {
            p.right = detectBoard(view.right, board);
        }
        out.push_back(std::move(p));
        if (progress) {
            progress(i + 1, dirs.size());
        }
    }
    return out;
}

}  // namespace rosa::calibrate

namespace rosa::calibrate {

CaptureSession::CaptureSession(std::filesystem::path folder, BoardSpec board, cv::Size imageSize)
    : folder_(std::move(folder)),
      board_(board),
      left_(imageSize, board),
      right_(imageSize, board) {}

CaptureSession::Added CaptureSession::add(const cv::Mat& left, const cv::Mat& right,
                                          const frames::PtuAngles& angles) {
    Added added;
    char name[32];
    std::snprintf(name, sizeof name, "view-%03zu", views_);
    added.dir = folder_ / name;
    CalibrationView view;
    view.angles = angles;
    view.left = left;
    view.right = right;
    writeCalibrationView(added.dir, view);
    ++views_;
    if (!left.empty()) {
        if (const auto c = detectBoard(left, board_)) {
            left_.add(*c);
            added.leftFound = true;
        }
    }
    if (!right.empty()) {
        if (const auto c = detectBoard(right, board_)) {
            right_.add(*c);
            added.rightFound = true;
        }
    }
    if (!added.leftFound && !added.rightFound) {
        notFound_.push_back(added.dir.string());
    }
    return added;
}

nlohmann::json CaptureSession::status(size_t minViews) const {
    return {{"views", views_},
            {"left", left_.toJson(minViews)},
            {"right", right_.toJson(minViews)},
            {"not_found", notFound_}};
}

}  // namespace rosa::calibrate
