// `rosa render`, `rosa localize`: the localization slice from the shell
// (docs/localization.md).
#include "rosa/calib/calibration.h"
#include "rosa/capture/capture_set.h"
#include "rosa/cli/command.h"
#include "rosa/scene/renderer.h"
#include "rosa/stereo/localizer.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace rosa::cli {
namespace {

struct RenderOptions {
    std::string calib;
    std::string rover;
    double pan = 0, tilt = 0;
    bool aim = false;
    std::string out;
    uint64_t seed = 1;
    std::string leds = "rear,middle,front";
    double brightness = -1;
    double peakDn = 120;
    double readNoise = -1, psf = -1, ambient = -1;
    double ledHeight = 250, inclination = 0;
    scene::CaptureOptions capture;
    bool json = false;
};

std::vector<double> parseNumbers(const std::string& text, size_t count, const std::string& what) {
    std::vector<double> out;
    std::stringstream in(text);
    std::string part;
    while (std::getline(in, part, ',')) {
        try {
            size_t used = 0;
            out.push_back(std::stod(part, &used));
            if (used != part.size()) {
                throw std::invalid_argument(part);
            }
        } catch (const std::exception&) {
            throw UsageError(what + ": '" + part + "' is not a number");
        }
    }
    if (out.size() != count) {
        throw UsageError(what + ": expected " + std::to_string(count) +
                         " comma-separated numbers, got '" + text + "'");
    }
    return out;
}

// `value` within lo..hi (written so that NaN fails), or a UsageError naming the flag.
void checkRange(const char* flag, double value, double lo, double hi, const char* unit) {
    if (!(value >= lo && value <= hi)) {
        std::ostringstream text;
        text << flag << " " << value << " is outside " << lo << " to " << hi << " " << unit;
        throw UsageError(text.str());
    }
}

// Every number of `rosa render` before anything is rendered: a value that passes "not
// negative" can still be NaN, 1e308 (a blur kernel of 1e308 pixels) or off the site.
void checkRenderOptions(const RenderOptions& o, const std::vector<double>& rover) {
    checkRange("--rover X_MM", rover[0], -20000, 20000, "mm (the site: 15 m around the lander)");
    checkRange("--rover Y_MM", rover[1], -20000, 20000, "mm (the site: 15 m around the lander)");
    checkRange("--rover HEADING_DEG", rover[2], -360, 360, "degrees");
    if (!o.aim) {
        checkRange("--pan", o.pan, -capture::kMaxPanDeg, capture::kMaxPanDeg, "degrees");
        checkRange("--tilt", o.tilt, -capture::kMaxTiltDeg, capture::kMaxTiltDeg, "degrees");
    }
    if (o.brightness != -1)
        checkRange("--brightness", o.brightness, 0, 1, "(the marker board's 0..1)");
    checkRange("--peak", o.peakDn, 1, 255, "grey levels");
    if (o.readNoise != -1)
        checkRange("--noise", o.readNoise, 0, 50, "grey levels");
    if (o.psf != -1)
        checkRange("--psf", o.psf, 0, 10, "pixels");
    if (o.ambient != -1)
        checkRange("--ambient", o.ambient, 0, 1, "(relative)");
    checkRange("--led-height", o.ledHeight, 0, 2000, "mm");
    checkRange("--inclination", o.inclination, -90, 90, "degrees");
}

int runRender(const RenderOptions& o) {
    const auto r = parseNumbers(o.rover, 3, "--rover X_MM,Y_MM,HEADING_DEG");
    checkRenderOptions(o, r);
    const calib::Calibration calibration = calib::loadCalibration(o.calib);
    scene::RoverPose pose;
    pose.xMm = r[0];
    pose.yMm = r[1];
    pose.headingDeg = r[2];
    pose.ledHeightMm = o.ledHeight;
    pose.inclinationDeg = o.inclination;
    std::vector<rosa::Led> leds;
    std::stringstream in(o.leds);
    std::string name;
    while (std::getline(in, name, ',')) {
        try {
            leds.push_back(rosa::parseLedName(name));
        } catch (const std::invalid_argument& e) {
            throw UsageError(std::string("--leds: ") + e.what());
        }
    }
    scene::Realism realism;
    if (o.readNoise >= 0) {
        realism.readNoiseDn = o.readNoise;
    }
    if (o.psf >= 0) {
        realism.psfSigmaPx = o.psf;
    }
    if (o.ambient >= 0) {
        realism.ambientChange = o.ambient;
    }
    const scene::Renderer renderer(calibration, realism);
    const Eigen::Vector3d middle = scene::ledPositionBase(pose, rosa::Led::Middle);
    const frames::PtuAngles angles =
        o.aim ? scene::aimAt(calibration, middle) : frames::PtuAngles{o.pan, o.tilt};
    const double range =
        (renderer.cameraToBase(capture::Camera::Left, angles).translation() - middle).norm();
    const double brightness =
        o.brightness >= 0 ? o.brightness : renderer.brightnessForPeak(range, o.peakDn);
    const capture::CaptureSet set =
        renderer.renderCaptureSet(angles, pose, leds, brightness, o.seed, o.capture);
    for (rosa::Led led : leds) {
        const auto t = renderer.truth(capture::Camera::Left, angles, pose, led);
        const auto tr = renderer.truth(capture::Camera::Right, angles, pose, led);
        if (!t.visible || !tr.visible) {
            std::cerr << "rosa: warning: the " << rosa::ledName(led) << " LED is outside the "
                      << (!t.visible ? "left" : "right") << " image\n";
        }
    }
    capture::writeCaptureSet(o.out, set);
    if (o.json) {
        printJson({{"out", o.out},
                   {"ptu", {{"pan_deg", angles.panDeg}, {"tilt_deg", angles.tiltDeg}}},
                   {"brightness", brightness},
                   {"frames", set.images.size()}});
    } else {
        std::printf(
            "rendered %zu frames into %s (pan %.3f deg, tilt %.3f deg, range %.0f mm, "
            "brightness %.4f)\n",
            set.images.size(), o.out.c_str(), angles.panDeg, angles.tiltDeg, range, brightness);
    }
    return 0;
}

void printTable(const stereo::Localization& result) {
    std::printf("%-7s %-20s %-20s %-28s %-28s %-11s %s\n", "LED", "left px", "right px",
                "camera mm", "base mm", "residual px", "exposures");
    for (const auto& [led, r] : result.leds) {
        if (!r.ok) {
            std::printf("%-7s error: %s\n", rosa::ledName(led), r.error.c_str());
            continue;
        }
        std::printf(
            "%-7s (%8.3f, %8.3f) (%8.3f, %8.3f) (%8.1f, %8.1f, %8.1f) "
            "(%8.1f, %8.1f, %8.1f) %-11.4f %d\n",
            rosa::ledName(led), r.left.centroid.x, r.left.centroid.y, r.right.centroid.x,
            r.right.centroid.y, r.cameraMm.x(), r.cameraMm.y(), r.cameraMm.z(), r.baseMm.x(),
            r.baseMm.y(), r.baseMm.z(), r.residualPx, r.exposures);
    }
    if (result.positionOk) {
        std::printf("rover at (%.1f, %.1f, %.1f) mm in the base frame", result.roverBaseMm.x(),
                    result.roverBaseMm.y(), result.roverBaseMm.z());
    } else {
        std::printf("rover: not localized (the middle LED failed)");
    }
    if (result.attitude) {
        std::printf(", heading %.2f deg, inclination %.2f deg (%s)\n", result.attitude->headingDeg,
                    result.attitude->inclinationDeg, result.attitudeFrom.c_str());
    } else {
        std::printf("; %s\n", result.attitudeError.c_str());
    }
}

// The frames must be the size the calibration's cameras were calibrated at: the intrinsics
// hold only for that size.
void checkSizes(const calib::Calibration& calibration, const capture::Manifest& manifest,
                const std::string& dir) {
    for (const auto* camera : {&calibration.left, &calibration.right}) {
        if (camera->imageSize != manifest.imageSize) {
            throw std::runtime_error(
                dir + ": the frames are " + std::to_string(manifest.imageSize.width) + "x" +
                std::to_string(manifest.imageSize.height) + " but the calibration's " +
                (camera == &calibration.left ? "left" : "right") + " camera is " +
                std::to_string(camera->imageSize.width) + "x" +
                std::to_string(camera->imageSize.height) + " (" + calibration.name + ")");
        }
    }
}

bool finite(const Eigen::Vector3d& v) {
    return v.allFinite();
}

// The first quantity of `result` that is not finite, named; empty if all are.
std::string firstNonFinite(const stereo::Localization& result) {
    if (result.positionOk && !finite(result.roverBaseMm)) {
        return "rover position";
    }
    for (const auto& [led, r] : result.leds) {
        if (r.ok && (!finite(r.cameraMm) || !finite(r.baseMm) || !std::isfinite(r.residualPx) ||
                     !std::isfinite(r.left.centroid.x) || !std::isfinite(r.left.centroid.y) ||
                     !std::isfinite(r.right.centroid.x) || !std::isfinite(r.right.centroid.y))) {
            return std::string("the ") + rosa::ledName(led) + " LED";
        }
    }
    if (result.attitude && (!std::isfinite(result.attitude->headingDeg) ||
                            !std::isfinite(result.attitude->inclinationDeg))) {
        return "attitude";
    }
    return {};
}

}  // namespace

void registerVisionCommands(CLI::App& app) {
    auto render = std::make_shared<RenderOptions>();
    CLI::App* r = app.add_subcommand(
        "render", "Render a capture set of the simulated lander cameras (the scene renderer)");
    r->add_option("--calib", render->calib, "Calibration file (docs/calibration-format.md)")
        ->required()
        ->check(CLI::ExistingFile);
    r->add_option("--rover", render->rover,
                  "Rover pose in the base frame: X_MM,Y_MM,HEADING_DEG (ahead is -X)")
        ->required();
    r->add_option("--pan", render->pan, "PTU pan angle, degrees");
    r->add_option("--tilt", render->tilt, "PTU tilt angle, degrees (negative looks down)");
    r->add_flag("--aim", render->aim,
                "Choose the PTU angles that centre the middle LED in the left image, as the "
                "tracker does (instead of --pan/--tilt)");
    r->add_option("--out", render->out, "Folder to create (must not exist or be empty)")
        ->required();
    r->add_option("--seed", render->seed, "Noise seed; the same seed renders the same images");
    r->add_option("--leds", render->leds, "LEDs to image one at a time (rear,middle,front)");
    r->add_option("--brightness", render->brightness,
                  "Marker-board brightness 0..1 (default: the spot peaks --peak grey levels)");
    r->add_option("--peak", render->peakDn,
                  "Grey levels the spot should peak above the ground when --brightness is not "
                  "given");
    r->add_option("--noise", render->readNoise, "Read noise sigma, grey levels (default 1.0)");
    r->add_option("--psf", render->psf, "Lens blur sigma, pixels (default 0.8)");
    r->add_option("--ambient", render->ambient,
                  "Relative change of the ambient light between frames (default 0.01)");
    r->add_option("--led-height", render->ledHeight, "LED height above the ground, mm");
    r->add_option("--inclination", render->inclination, "Rover inclination, degrees");
    r->add_option("--exposures", render->capture.exposures,
                  "Frames of each state (all-off, each LED); the localizer averages them")
        ->check(CLI::Range(1, 64));
    r->add_option("--crop", render->capture.cropMarginPx,
                  "Store only a region around each LED, this many pixels beyond its spot "
                  "(compact recordings; 0: whole frames)")
        ->check(CLI::Range(0, 640));
    render->json = false;
    bool* renderJson = addJsonFlag(r);
    setAction(r, [render, renderJson] {
        render->json = *renderJson;
        return runRender(*render);
    });

    auto calibFile = std::make_shared<std::string>();
    auto dir = std::make_shared<std::string>();
    auto method = std::make_shared<std::string>("ours");
    auto exposures = std::make_shared<int>(0);
    CLI::App* l = app.add_subcommand(
        "localize", "Localize the rover from a capture set: LEDs, 3D points, heading");
    l->add_option("--calib", *calibFile, "Calibration file")->required()->check(CLI::ExistingFile);
    l->add_option("DIR", *dir, "Capture set folder (with capture.json)")->required();
    l->add_option("--method", *method,
                  "ours (Gaussian-fit centroid, undistorted, refined) or thesis (plain "
                  "centroid, distortion ignored)")
        ->check(CLI::IsMember({"ours", "thesis"}));
    l->add_option("--exposures", *exposures,
                  "Average only the first N exposures of each state (default: all the set holds)")
        ->check(CLI::Range(1, 64));
    bool* json = addJsonFlag(l);
    setAction(l, [calibFile, dir, method, exposures, json] {
        const calib::Calibration calibration = calib::loadCalibration(*calibFile);
        // The manifest's size against the calibration before a frame is read or decoded.
        checkSizes(calibration, capture::readManifest(*dir), *dir);
        const capture::CaptureSet set = capture::readCaptureSet(*dir);
        checkSizes(calibration, set.manifest, *dir);
        for (const auto& note : set.notes) {
            std::cerr << "rosa: note: " << note << "\n";
        }
        stereo::LocalizerSettings settings =
            *method == "thesis" ? stereo::LocalizerSettings::thesis() : stereo::LocalizerSettings{};
        settings.maxExposures = *exposures;
        const stereo::Localizer localizer(calibration, settings);
        const stereo::Localization result = localizer.localize(set);
        // A number that is not finite is no answer: JSON would print it as null, exit 0.
        const std::string nonFinite = firstNonFinite(result);
        if (!nonFinite.empty()) {
            throw std::runtime_error("the localization of " + *dir + " came out non-finite (" +
                                     nonFinite + "); no result");
        }
        if (*json) {
            nlohmann::json doc = stereo::toJson(result);
            if (!set.notes.empty()) {
                doc["notes"] = set.notes;
            }
            printJson(doc);
        } else {
            printTable(result);
        }
        if (!result.positionOk) {
            std::cerr << "rosa: the middle LED failed: " << result.leds.at(rosa::Led::Middle).error
                      << "\n";
            return 1;
        }
        return 0;
    });
}

}  // namespace rosa::cli
