// The localization evaluation: the thesis's experiments (Tables 5, 6, 7, Appendix A and
// the heading of Figures 64-65) re-run on scenes of the renderer's default realism, with
// the thesis's method (plain centroid, distortion ignored) and ours (Gaussian-fit
// centroid, undistorted, refined) on the same images, side by side, against the bound the
// depth-error formula gives for the measured centroid noise. docs/evaluation.md.
#include "rosa/calib/calibration.h"
#include "rosa/scene/renderer.h"
#include "rosa/stereo/localizer.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <tuple>
#include <vector>

using namespace rosa;
using capture::Camera;
using rosa::Led;

namespace {

struct Run {
    double rangeMm = 0;
    frames::PtuAngles angles;
    scene::RoverPose pose;
    std::map<Led, Eigen::Vector3d> truthBase;
    std::map<Led, Eigen::Vector2d> truthLeft, truthRight;
    stereo::Localization thesis, ours;
    // Centroid errors |detected - true| of every LED in both cameras, per method.
    std::map<leds::CentroidMethod, std::vector<double>> centroidErrors;
};

constexpr leds::CentroidMethod kMethods[] = {leds::CentroidMethod::PlainMean,
                                             leds::CentroidMethod::IntensityWeighted,
                                             leds::CentroidMethod::GaussianFit};
const char* methodName(leds::CentroidMethod m) {
    return m == leds::CentroidMethod::PlainMean           ? "plain mean (thesis)"
           : m == leds::CentroidMethod::IntensityWeighted ? "intensity-weighted"
                                                          : "Gaussian fit (default)";
}

class Evaluation {
  public:
    explicit Evaluation(const calib::Calibration& c)
        : calibration_(c),
          renderer_(c),
          ours_(c),
          thesis_(c, stereo::LocalizerSettings::thesis()) {}

    // `cameras`: the simulated cameras, when they differ from the calibration the localizer
    // uses (default: they match it).
    Run capture(const scene::RoverPose& pose, uint64_t seed,
                std::optional<frames::PtuAngles> fixed = std::nullopt,
                const scene::Renderer* cameras = nullptr) {
        const scene::Renderer& renderer = cameras ? *cameras : renderer_;
        Run r;
        r.pose = pose;
        const Eigen::Vector3d middle = scene::ledPositionBase(pose, Led::Middle);
        r.angles = fixed ? *fixed : scene::aimAt(calibration_, middle);
        r.rangeMm = (renderer_.cameraToBase(Camera::Left, r.angles).translation() - middle).norm();
        const double brightness = renderer.brightnessForPeak(r.rangeMm, 120);
        const std::vector<Led> leds(std::begin(rosa::kAllLeds), std::end(rosa::kAllLeds));
        const capture::CaptureSet set =
            renderer.renderCaptureSet(r.angles, pose, leds, brightness, seed);
        for (Led led : leds) {
            r.truthBase[led] = scene::ledPositionBase(pose, led);
            r.truthLeft[led] = renderer.truth(Camera::Left, r.angles, pose, led).pixel;
            r.truthRight[led] = renderer.truth(Camera::Right, r.angles, pose, led).pixel;
        }
        for (leds::CentroidMethod m : kMethods) {
            leds::DetectorSettings settings;
            settings.method = m;
            for (Led led : leds) {
                for (Camera camera : {Camera::Left, Camera::Right}) {
                    const auto d =
                        leds::detectLed(set.exposures(camera, {}).images.front(),
                                        set.exposures(camera, {led}).images.front(), settings);
                    const Eigen::Vector2d t =
                        camera == Camera::Left ? r.truthLeft[led] : r.truthRight[led];
                    if (d.ok()) {
                        r.centroidErrors[m].push_back(
                            std::hypot(d.centroid.x - t.x(), d.centroid.y - t.y()));
                    }
                }
            }
        }
        r.thesis = thesis_.localize(set);
        r.ours = ours_.localize(set);
        return r;
    }

    // Table 7: one capture of the middle LED with max(counts) exposures per state, localized
    // from the first n of them for each n of `counts` (the same images); the thesis's
    // method from the first exposure, as the thesis took one frame.
    std::pair<stereo::Localization, std::vector<stereo::Localization>> captureExposures(
        const scene::RoverPose& pose, uint64_t seed, const std::vector<int>& counts) {
        const Eigen::Vector3d middle = scene::ledPositionBase(pose, Led::Middle);
        const frames::PtuAngles angles = scene::aimAt(calibration_, middle);
        const double range =
            (renderer_.cameraToBase(Camera::Left, angles).translation() - middle).norm();
        scene::CaptureOptions options;
        options.exposures = *std::max_element(counts.begin(), counts.end());
        const capture::CaptureSet set = renderer_.renderCaptureSet(
            angles, pose, {Led::Middle}, renderer_.brightnessForPeak(range, 120), seed, options);
        std::vector<stereo::Localization> ours;
        for (int n : counts) {
            stereo::LocalizerSettings settings;
            settings.maxExposures = n;
            ours.push_back(stereo::Localizer(calibration_, settings).localize(set));
        }
        stereo::LocalizerSettings thesis = stereo::LocalizerSettings::thesis();
        thesis.maxExposures = 1;
        return {stereo::Localizer(calibration_, thesis).localize(set), ours};
    }

    // Cameras that differ from the calibration by a draw of its stated 1-sigma
    // uncertainties: Table 3's for the left camera, used for both (the right camera's
    // printed ones are Table 1's, erratum 6). Lens distortion and the stereo extrinsics
    // are kept: the thesis gives no uncertainty for them.
    calib::Calibration perturbedCalibration(uint64_t draw) const {
        std::mt19937_64 rng(draw);
        std::normal_distribution<double> normal(0.0, 1.0);
        calib::Calibration c = calibration_;
        for (calib::CameraModel* m : {&c.left, &c.right}) {
            m->fx += 2.59 * normal(rng);
            m->fy += 2.61 * normal(rng);
            m->ox += 4.12 * normal(rng);
            m->oy += 2.86 * normal(rng);
        }
        return c;
    }

    double fb() const { return calibration_.left.fx * calibration_.stereo.T.norm() / 1000.0; }

  private:
    calib::Calibration calibration_;
    scene::Renderer renderer_;
    stereo::Localizer ours_, thesis_;
};

bool ok(const stereo::Localization& l, Led led) {
    auto it = l.leds.find(led);
    return it != l.leds.end() && it->second.ok;
}

// Centroid errors (x only: disparity) of our detector over the runs, px.
double centroidNoise(const std::vector<Run>& runs) {
    double sum = 0;
    int n = 0;
    for (const auto& r : runs) {
        for (const auto& [led, res] : r.ours.leds) {
            if (!res.ok) {
                continue;
            }
            const double el = res.left.centroid.x - r.truthLeft.at(led).x();
            const double er = res.right.centroid.x - r.truthRight.at(led).x();
            sum += el * el + er * er;
            n += 2;
        }
    }
    return n ? std::sqrt(sum / n) : NAN;
}

double positionError(const Run& r, const stereo::Localization& l) {
    return ok(l, Led::Middle) ? (l.roverBaseMm - r.truthBase.at(Led::Middle)).norm() : NAN;
}

double spacing(const stereo::Localization& l, Led a, Led b) {
    return ok(l, a) && ok(l, b) ? (l.leds.at(a).baseMm - l.leds.at(b).baseMm).norm() : NAN;
}

double headingError(const Run& r, const stereo::Localization& l) {
    if (!l.attitude) {
        return NAN;
    }
    double e = l.attitude->headingDeg - r.pose.headingDeg;
    while (e > 180) {
        e -= 360;
    }
    while (e <= -180) {
        e += 360;
    }
    return e;
}

double rms(const std::vector<double>& v) {
    double s = 0;
    int n = 0;
    for (double x : v) {
        if (std::isfinite(x)) {
            s += x * x;
            ++n;
        }
    }
    return n ? std::sqrt(s / n) : NAN;
}

// Table 7's statistics of repeated positions: sigma (eq. 6.3) of the distances to their
// mean, and the RMS of those distances.
std::pair<double, double> spreadAboutMean(const std::vector<Eigen::Vector3d>& p) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : p) {
        mean += x / static_cast<double>(p.size());
    }
    std::vector<double> dist;
    double m = 0;
    for (const auto& x : p) {
        dist.push_back((x - mean).norm());
        m += dist.back() / static_cast<double>(p.size());
    }
    double var = 0;
    for (double x : dist) {
        var += (x - m) * (x - m) / static_cast<double>(dist.size());
    }
    return {std::sqrt(var), rms(dist)};
}

// Exposures per state compared in Table 7.
const std::vector<int> kExposureCounts = {1, 2, 4, 8};

const char* mark(bool pass) {
    return pass ? "yes" : "**no**";
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"rosa localization evaluation: thesis method vs ours on rendered scenes"};
    std::string calibFile = "data/calib/thesis-lander.yaml";
    int repeats = 3;
    app.add_option("--calib", calibFile, "Calibration file")->check(CLI::ExistingFile);
    app.add_option("--repeats", repeats, "Captures per point of the line (noise statistics)")
        ->check(CLI::Range(1, 20));
    int table7Trials = 8;
    int calibrationDraws = 6;
    app.add_option("--calibration-draws", calibrationDraws,
                   "Perturbed calibrations in the calibration-error experiment")
        ->check(CLI::Range(1, 50));
    app.add_option("--table7-trials", table7Trials,
                   "Times the Table 7 experiment is repeated for the spread of its sigma")
        ->check(CLI::Range(1, 100));
    CLI11_PARSE(app, argc, argv);

    const calib::Calibration calibration = calib::loadCalibration(calibFile);
    Evaluation eval(calibration);
    const double fb = eval.fb();
    uint64_t seed = 1000;

    // --- The line ahead of the lander (Table 5 points), rover turned 45 degrees off the
    // line of sight (heading 135) so that the LED spacing and heading are measurable.
    const std::vector<double> lineM = {1, 1.5, 2, 2.5, 3, 3.5, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
    std::vector<std::vector<Run>> line;
    for (double d : lineM) {
        std::vector<Run> runs;
        for (int k = 0; k < repeats; ++k) {
            scene::RoverPose pose;
            pose.xMm = -1000 * d;
            pose.yMm = 0;
            pose.headingDeg = 135;
            runs.push_back(eval.capture(pose, seed++));
        }
        line.push_back(std::move(runs));
    }

    std::printf("# Localization evaluation\n\n");
    std::printf(
        "calibration %s; renderer default realism; %d captures per line point; "
        "f*B = %.0f px*m\n\n",
        calibFile.c_str(), repeats, fb);

    std::printf("## Centroid error by method (same images: line points, 3 LEDs, 2 cameras)\n\n");
    std::printf(
        "RMS of |detected - true| centroid, px, where the true centre is the lens's "
        "projection of the LED's centre.\n\n| method | 1-4 m | 5-7 m | 8-13 m |\n"
        "|---|---|---|---|\n");
    for (leds::CentroidMethod m : kMethods) {
        std::vector<double> bucket[3];
        for (size_t i = 0; i < line.size(); ++i) {
            const int b = lineM[i] <= 4 ? 0 : lineM[i] <= 7 ? 1 : 2;
            for (const auto& run : line[i]) {
                const auto& e = run.centroidErrors.at(m);
                bucket[b].insert(bucket[b].end(), e.begin(), e.end());
            }
        }
        std::printf("| %s | %.4f | %.4f | %.4f |\n", methodName(m), rms(bucket[0]), rms(bucket[1]),
                    rms(bucket[2]));
    }
    std::printf("\n");

    std::printf("## Table 5: position along the line ahead of the lander\n\n");
    std::printf(
        "Neighbour distance: distance between the middle LED at this point and the "
        "previous one (first capture), in the base frame. Position error: RMS over the "
        "captures of |measured - true| middle LED, as %% of range. Bound: 3 sigma of the "
        "depth-error formula Z^2/(fB) * sqrt(2) * sigma_c for the measured centroid "
        "noise sigma_c.\n\n");
    std::printf(
        "| point | dist m | range m | pan deg | tilt deg | true step mm | thesis step err %% "
        "| ours step err %% | thesis pos err %% | ours pos err %% | sigma_c px | 3-sigma "
        "bound %% | ours <= 0.5 %% |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    bool positionTarget = true;
    for (size_t i = 0; i < line.size(); ++i) {
        const Run& r = line[i][0];
        std::vector<double> et, eo;
        for (const auto& run : line[i]) {
            et.push_back(positionError(run, run.thesis));
            eo.push_back(positionError(run, run.ours));
        }
        const double sc = centroidNoise(line[i]);
        const double z = r.rangeMm / 1000;
        const double bound = 3 * z * z / fb * std::sqrt(2.0) * sc * 1000;
        std::string stepT = "", stepO = "", trueStep = "";
        if (i > 0) {
            const Run& p = line[i - 1][0];
            const double truth = (r.truthBase.at(Led::Middle) - p.truthBase.at(Led::Middle)).norm();
            const double t = (r.thesis.roverBaseMm - p.thesis.roverBaseMm).norm();
            const double o = (r.ours.roverBaseMm - p.ours.roverBaseMm).norm();
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.0f", truth);
            trueStep = buf;
            std::snprintf(buf, sizeof buf, "%+.2f", 100 * (t - truth) / truth);
            stepT = buf;
            std::snprintf(buf, sizeof buf, "%+.2f", 100 * (o - truth) / truth);
            stepO = buf;
        }
        const double oursPct = 100 * rms(eo) / r.rangeMm;
        positionTarget = positionTarget && oursPct <= 0.5;
        std::printf(
            "| %zu | %.1f | %.2f | %.2f | %.2f | %s | %s | %s | %.3f | %.3f | %.3f | %.3f "
            "| %s |\n",
            i + 1, lineM[i], z, r.angles.panDeg, r.angles.tiltDeg, trueStep.c_str(), stepT.c_str(),
            stepO.c_str(), 100 * rms(et) / r.rangeMm, oursPct, sc, 100 * bound / r.rangeMm,
            mark(oursPct <= 0.5));
    }
    std::printf(
        "\nTarget: rover position within 0.5 %% of range to 13 m: %s (thesis: ~15 %% on 1 m "
        "steps at 7 m).\n\n",
        positionTarget ? "met" : "**not met**");

    // --- LED spacing (Table 6) and heading, 45 degrees off the line of sight.
    std::printf("## Table 6: LED spacing, rover 45 deg off the line of sight (line points)\n\n");
    std::printf(
        "RMS over the captures of the spacing error, %% of the true spacing (80 mm "
        "middle-rear, 170 mm middle-front). Target: within 5 %% to 5 m.\n\n");
    std::printf(
        "| dist m | thesis rear %% | ours rear %% | thesis front %% | ours front %% | "
        "target met |\n|---|---|---|---|---|---|\n");
    bool spacingTarget = true;
    for (size_t i = 0; i < line.size(); ++i) {
        std::vector<double> tr, orr, tf, of;
        for (const auto& run : line[i]) {
            tr.push_back(100 * (spacing(run.thesis, Led::Middle, Led::Rear) - 80) / 80);
            orr.push_back(100 * (spacing(run.ours, Led::Middle, Led::Rear) - 80) / 80);
            tf.push_back(100 * (spacing(run.thesis, Led::Middle, Led::Front) - 170) / 170);
            of.push_back(100 * (spacing(run.ours, Led::Middle, Led::Front) - 170) / 170);
        }
        const bool inScope = lineM[i] <= 5;
        const bool pass = rms(orr) <= 5 && rms(of) <= 5;
        if (inScope) {
            spacingTarget = spacingTarget && pass;
        }
        std::printf("| %.1f | %.2f | %.2f | %.2f | %.2f | %s |\n", lineM[i], rms(tr), rms(orr),
                    rms(tf), rms(of), inScope ? mark(pass) : "(beyond 5 m)");
    }
    std::printf("\nTarget (5 %% to 5 m, 45 deg off the line of sight): %s.\n\n",
                spacingTarget ? "met" : "**not met**");

    std::printf("## Heading, rover 45 deg off the line of sight (line points)\n\n");
    std::printf(
        "RMS heading error over the captures (rear-front LEDs). Targets: 1 deg to 4 m, "
        "3 deg to 7 m.\n\n| dist m | thesis deg | ours deg | target met |\n"
        "|---|---|---|---|\n");
    bool headingTarget = true;
    for (size_t i = 0; i < line.size(); ++i) {
        std::vector<double> t, o;
        for (const auto& run : line[i]) {
            t.push_back(headingError(run, run.thesis));
            o.push_back(headingError(run, run.ours));
        }
        const double limit = lineM[i] <= 4 ? 1.0 : lineM[i] <= 7 ? 3.0 : NAN;
        const bool pass = rms(o) <= limit;
        if (std::isfinite(limit)) {
            headingTarget = headingTarget && pass;
        }
        std::printf("| %.1f | %.2f | %.2f | %s |\n", lineM[i], rms(t), rms(o),
                    std::isfinite(limit) ? mark(pass) : "(beyond 7 m)");
    }
    std::printf("\nHeading targets: %s.\n\n", headingTarget ? "met" : "**not met**");

    // --- Side lines, rover driving straight away: the LED line along the line of sight.
    std::printf(
        "## Side lines (0.5 m either side, 1-4 m), rover heading 180 deg: LEDs along "
        "the line of sight\n\n");
    std::printf(
        "Along the line of sight the spacing is a difference of two depths: its bound "
        "is 3 sigma of sqrt(2) * Z^2/(fB) * sqrt(2) * sigma_c.\n\n");
    std::printf(
        "| y mm | dist m | thesis pos err %% | ours pos err %% | thesis front err mm | "
        "ours front err mm | 3-sigma bound mm | ours within bound | ours heading err "
        "deg |\n|---|---|---|---|---|---|---|---|---|\n");
    bool alongTarget = true;
    for (double y : {-500.0, 500.0}) {
        for (double d = 1.0; d <= 4.01; d += 0.5) {
            scene::RoverPose pose;
            pose.xMm = -1000 * d;
            pose.yMm = y;
            pose.headingDeg = 180;
            const Run r = eval.capture(pose, seed++);
            const double sc = centroidNoise({r});
            const double z = r.rangeMm / 1000;
            const double bound = 3 * std::sqrt(2.0) * z * z / fb * std::sqrt(2.0) * sc * 1000;
            const double ef = spacing(r.ours, Led::Middle, Led::Front) - 170;
            const double tf = spacing(r.thesis, Led::Middle, Led::Front) - 170;
            const bool pass = std::abs(ef) <= bound + 0.5;
            alongTarget = alongTarget && pass;
            std::printf("| %+.0f | %.1f | %.3f | %.3f | %+.2f | %+.2f | %.2f | %s | %+.2f |\n", y,
                        d, 100 * positionError(r, r.thesis) / r.rangeMm,
                        100 * positionError(r, r.ours) / r.rangeMm, tf, ef, bound + 0.5, mark(pass),
                        headingError(r, r.ours));
        }
    }
    std::printf(
        "\n(The bound adds 0.5 mm for the measured noise being one capture's.) Along the "
        "line of sight, within the bound: %s.\n\n",
        alongTarget ? "yes" : "**no**");

    // --- Table 7: repeatability.
    std::printf("## Table 7: repeatability, 5 captures per point\n\n");
    std::printf(
        "sigma (eq. 6.3) of the distances between each capture's middle LED and their "
        "mean, and the RMS of those distances. Each capture holds %d exposures of each "
        "state; ours is shown averaging the first n of them (the same images), the thesis's "
        "method uses the first, as the thesis took one frame. Target: sigma <= 0.3 mm at "
        "1.5-2.5 m.\n\n",
        kExposureCounts.back());
    std::printf("| dist m | thesis sigma mm (1 frame) |");
    for (int n : kExposureCounts) {
        std::printf(" ours sigma mm, %d exp. |", n);
    }
    std::printf(" ours RMS mm, 1 exp. | ours RMS mm, %d exp. | target met (%d exp.) |\n|---|---|",
                kExposureCounts.back(), kExposureCounts.back());
    for (size_t k = 0; k < kExposureCounts.size() + 3; ++k) {
        std::printf("---|");
    }
    std::printf("\n");
    const std::vector<double> repeatM = {1.5, 2.0, 2.5};
    // sigmas[point][n][trial]
    std::vector<std::vector<std::vector<double>>> sigmas(
        repeatM.size(), std::vector<std::vector<double>>(kExposureCounts.size()));
    bool repeatTarget = true, singleFrameTarget = true;
    for (int trial = 0; trial < table7Trials; ++trial) {
        for (size_t p = 0; p < repeatM.size(); ++p) {
            std::vector<Eigen::Vector3d> pt;
            std::vector<std::vector<Eigen::Vector3d>> po(kExposureCounts.size());
            for (int k = 0; k < 5; ++k) {
                scene::RoverPose pose;
                pose.xMm = -1000 * repeatM[p];
                pose.headingDeg = 135;
                const auto [thesis, ours] = eval.captureExposures(pose, seed++, kExposureCounts);
                pt.push_back(thesis.roverBaseMm);
                for (size_t i = 0; i < ours.size(); ++i) {
                    po[i].push_back(ours[i].roverBaseMm);
                }
            }
            std::vector<double> rmsOf(po.size());
            for (size_t i = 0; i < po.size(); ++i) {
                std::tie(sigmas[p][i].emplace_back(), rmsOf[i]) = spreadAboutMean(po[i]);
            }
            if (trial > 0) {
                continue;  // the table shows the first experiment; the others feed the spread
            }
            std::printf("| %.1f | %.3f |", repeatM[p], spreadAboutMean(pt).first);
            for (size_t i = 0; i < po.size(); ++i) {
                std::printf(" %.3f |", sigmas[p][i].back());
            }
            const double last = sigmas[p].back().back();
            singleFrameTarget = singleFrameTarget && sigmas[p].front().back() <= 0.3;
            repeatTarget = repeatTarget && last <= 0.3;
            std::printf(" %.3f | %.3f | %s |\n", rmsOf.front(), rmsOf.back(), mark(last <= 0.3));
        }
    }
    std::printf(
        "\nRepeatability target with %d exposures: %s; from single frames: %s. (The thesis "
        "measured 0.21-0.29 mm.)\n\n",
        kExposureCounts.back(), repeatTarget ? "met" : "**not met**",
        singleFrameTarget ? "met" : "not met");
    if (table7Trials > 1) {
        std::printf(
            "Five captures make sigma itself uncertain by about +-35 %%: the same experiment "
            "repeated %d times (independent noise), ours, median / worst sigma mm:\n\n"
            "| dist m |",
            table7Trials);
        for (int n : kExposureCounts) {
            std::printf(" %d exp. |", n);
        }
        std::printf("\n|---|");
        for (size_t k = 0; k < kExposureCounts.size(); ++k) {
            std::printf("---|");
        }
        std::printf("\n");
        for (size_t p = 0; p < repeatM.size(); ++p) {
            std::printf("| %.1f |", repeatM[p]);
            for (auto& trials : sigmas[p]) {
                std::sort(trials.begin(), trials.end());
                std::printf(" %.3f / %.3f |", trials[trials.size() / 2], trials.back());
            }
            std::printf("\n");
        }
        std::printf("\n");
    }

    // --- Appendix A: one point seen from two PTU orientations.
    std::printf("## Appendix A: points seen from pan 0 and pan 10 deg at tilt -30 deg\n\n");
    std::printf(
        "Distance between the two base-frame positions of the same middle LED. The "
        "thesis found 70-100 mm (an unmodelled PTU offset, erratum 8); here the "
        "simulated head follows the calibrated chain exactly, so this checks the frame "
        "mathematics, not a PTU calibration.\n\n");
    std::printf("| point (x, y) mm | thesis mm | ours mm |\n|---|---|---|\n");
    for (const Eigen::Vector2d& p : {Eigen::Vector2d(-1700, -350), Eigen::Vector2d(-2000, -500),
                                     Eigen::Vector2d(-2300, -650)}) {
        scene::RoverPose pose;
        pose.xMm = p.x();
        pose.yMm = p.y();
        pose.headingDeg = 135;
        const Run a = eval.capture(pose, seed++, frames::PtuAngles{0, -30});
        const Run b = eval.capture(pose, seed++, frames::PtuAngles{10, -30});
        const auto diff = [](const stereo::Localization& x, const stereo::Localization& y) {
            return x.positionOk && y.positionOk ? (x.roverBaseMm - y.roverBaseMm).norm() : NAN;
        };
        std::printf("| (%.0f, %.0f) | %.2f | %.2f |\n", p.x(), p.y(), diff(a.thesis, b.thesis),
                    diff(a.ours, b.ours));
    }
    std::printf("\n");
    // --- Calibration error: cameras that differ from their calibration.
    std::printf("## Calibration error: cameras off their calibration by Table 3's 1-sigma\n\n");
    std::printf(
        "Everything above renders with the calibration the localizer uses. Here the "
        "simulated cameras differ from it by a random draw of Table 3's 1-sigma "
        "uncertainties (fx 2.59, fy 2.61, ox 4.12, oy 2.86 px, for both cameras; lens "
        "distortion and stereo extrinsics exact), %d draws; the localizer keeps the "
        "nominal calibration. RMS over the draws of the middle LED's position error, %% of "
        "range; rover on the line, heading 135.\n\n| dist m | thesis pos err %% | ours pos err "
        "%% | ours pos err %%, exact calibration |\n|---|---|---|---|\n",
        calibrationDraws);
    std::vector<scene::Renderer> offCameras;
    for (int k = 0; k < calibrationDraws; ++k) {
        offCameras.emplace_back(eval.perturbedCalibration(500 + static_cast<uint64_t>(k)));
    }
    for (double d : {1.0, 2.0, 3.0, 4.0, 5.0, 7.0, 10.0, 13.0}) {
        std::vector<double> et, eo, exact;
        double range = 0;
        scene::RoverPose pose;
        pose.xMm = -1000 * d;
        pose.headingDeg = 135;
        for (const scene::Renderer& cameras : offCameras) {
            const uint64_t s = seed++;
            const Run r = eval.capture(pose, s, std::nullopt, &cameras);
            et.push_back(positionError(r, r.thesis));
            eo.push_back(positionError(r, r.ours));
            const Run e = eval.capture(pose, s);
            exact.push_back(positionError(e, e.ours));
            range = e.rangeMm;
        }
        std::printf("| %.1f | %.2f | %.2f | %.3f |\n", d, 100 * rms(et) / range,
                    100 * rms(eo) / range, 100 * rms(exact) / range);
    }
    std::printf(
        "\nA principal point off by a few pixels is a disparity error of that size (at 7 m "
        "the disparity is ~43 px), whatever the centroid: with a calibration as uncertain "
        "as the thesis's, both methods err by ~15 %% at 7 m, the thesis's own figure. The "
        "0.5 %% target holds for the localizer on an exact calibration; on the real lander "
        "it needs the disparity right to ~0.2 px at 7 m, i.e. a joint stereo calibration "
        "(cv::stereoCalibrate) of that reprojection error.\n\n");
    return 0;
}
