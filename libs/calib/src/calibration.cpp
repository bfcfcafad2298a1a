#include "rosa/calib/calibration.h"

#include "rosa/core/atomic_file.h"
#include "rosa/core/bounded_file.h"

#include <spdlog/spdlog.h>
#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <vector>

namespace rosa::calib {

cv::Matx33d CameraModel::cameraMatrix() const {
    return {fx, skew * fx, ox, 0, fy, oy, 0, 0, 1};
}

cv::Mat CameraModel::pixelRays() const {
    // The affine part removed here (undistortPoints ignores K's skew), then the lens.
    std::vector<cv::Point2d> distorted;
    distorted.reserve(static_cast<size_t>(imageSize.area()));
    for (int v = 0; v < imageSize.height; ++v) {
        for (int u = 0; u < imageSize.width; ++u) {
            const double yd = (v - oy) / fy;
            distorted.emplace_back((u - ox - skew * fx * yd) / fx, yd);
        }
    }
    std::vector<cv::Point2d> undistorted;
    const cv::Vec<double, 5> d(distortion[0], distortion[1], distortion[2], distortion[3],
                               distortion[4]);
    cv::undistortPoints(
        distorted, undistorted, cv::Matx33d::eye(), d, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-10));
    return cv::Mat(undistorted, true).reshape(2, imageSize.height);
}

Eigen::Vector2d CameraModel::normalizedToPixel(const Eigen::Vector2d& n) const {
    const auto [k1, k2, p1, p2, k3] = distortion;
    const double x = n.x(), y = n.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    return {fx * xd + skew * fx * yd + ox, fy * yd + oy};
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& p) const {
    return normalizedToPixel({p.x() / p.z(), p.y() / p.z()});
}

Eigen::Vector2d CameraModel::projectIdeal(const Eigen::Vector3d& p) const {
    const double x = p.x() / p.z(), y = p.y() / p.z();
    return {fx * x + skew * fx * y + ox, fy * y + oy};
}

Eigen::Vector2d CameraModel::undistortToNormalized(const Eigen::Vector2d& pixel) const {
    // Remove the affine part ourselves (OpenCV's undistortPoints ignores K's skew term),
    // then let OpenCV invert the distortion in normalized coordinates.
    const double yd = (pixel.y() - oy) / fy;
    const double xd = (pixel.x() - ox - skew * fx * yd) / fx;
    const std::vector<cv::Point2d> src{{xd, yd}};
    std::vector<cv::Point2d> dst;
    const cv::Vec<double, 5> coefficients(distortion[0], distortion[1], distortion[2],
                                          distortion[3], distortion[4]);
    cv::undistortPoints(
        src, dst, cv::Matx33d::eye(), coefficients, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
    return {dst[0].x, dst[0].y};
}

Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& m) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    return svd.matrixU() * d * svd.matrixV().transpose();
}

double rotationDeviation(const Eigen::Matrix3d& m) {
    if (!(m.determinant() > 0)) {
        return std::numeric_limits<double>::infinity();
    }
    const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3d>(m).singularValues();
    return (s.array() - 1.0).abs().maxCoeff();
}

namespace {

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& why) {
    throw CalibrationError(origin + ": key '" + key + "': " + why);
}

void requireFinite(const std::string& origin, const std::string& key, double v) {
    if (!std::isfinite(v)) {
        fail(origin, key, "not a finite number");
    }
}

class Reader {
  public:
    Reader(const cv::FileNode& root, std::string origin)
        : root_(root), origin_(std::move(origin)) {}

    cv::FileNode node(const std::string& key) const {
        cv::FileNode n = root_;
        std::string walked;
        std::stringstream path(key);
        std::string part;
        while (std::getline(path, part, '.')) {
            walked += (walked.empty() ? "" : ".") + part;
            n = n[part];
            if (n.empty() || n.isNone()) {
                fail(origin_, walked, "missing");
            }
        }
        return n;
    }

    double number(const std::string& key) const {
        const cv::FileNode n = node(key);
        if (!n.isReal() && !n.isInt()) {
            fail(origin_, key, "must be a number");
        }
        const double v = n.real();
        requireFinite(origin_, key, v);
        return v;
    }

    std::string text(const std::string& key) const {
        const cv::FileNode n = node(key);
        if (!n.isString()) {
            fail(origin_, key, "must be a string");
        }
        return n.string();
    }

    std::vector<double> numbers(const std::string& key, size_t count) const {
        const cv::FileNode n = node(key);
        if (!n.isSeq() || n.size() != count) {
            fail(origin_, key, "must be a list of " + std::to_string(count) + " numbers");
        }
        std::vector<double> out;
        for (const auto& item : n) {
            if (!item.isReal() && !item.isInt()) {
                fail(origin_, key, "must be a list of " + std::to_string(count) + " numbers");
            }
            out.push_back(item.real());
            requireFinite(origin_, key, out.back());
        }
        return out;
    }

    Eigen::Vector3d vector3(const std::string& key) const {
        const auto v = numbers(key, 3);
        return {v[0], v[1], v[2]};
    }

    Eigen::Matrix3d rotation(const std::string& key) const {
        const auto v = numbers(key, 9);
        Eigen::Matrix3d m;
        m << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
        const double deviation = rotationDeviation(m);
        if (!(deviation <= kRotationTolerance)) {
            std::ostringstream why;
            why << "not a rotation: singular values deviate from 1 by " << deviation
                << " (tolerance " << kRotationTolerance << ") or det <= 0";
            fail(origin_, key, why.str());
        }
        const Eigen::Matrix3d r = nearestRotation(m);
        if ((r - m).cwiseAbs().maxCoeff() > 1e-6) {
            spdlog::info("{}: {} is {:.4f} away from a rotation; using its nearest rotation (SVD)",
                         origin_, key, deviation);
        }
        return r;
    }

    CameraModel camera(const std::string& prefix) const {
        CameraModel c;
        const double width = number(prefix + ".image_width");
        const double height = number(prefix + ".image_height");
        if (width < 1 || height < 1 || width != std::floor(width) || height != std::floor(height)) {
            fail(origin_, prefix + ".image_width", "image size must be positive whole pixels");
        }
        // Before the narrowing to int: 1e12 is not taken for whatever int it would wrap to.
        if (width > kMaxImageSide || height > kMaxImageSide) {
            fail(origin_, prefix + ".image_width",
                 "image size above " + std::to_string(kMaxImageSide) + " pixels per side");
        }
        c.imageSize = cv::Size(static_cast<int>(width), static_cast<int>(height));
        c.fx = number(prefix + ".fx");
        c.fy = number(prefix + ".fy");
        c.ox = number(prefix + ".ox");
        c.oy = number(prefix + ".oy");
        c.skew = number(prefix + ".skew");
        const auto d = numbers(prefix + ".distortion", 5);
        std::copy(d.begin(), d.end(), c.distortion.begin());
        return c;
    }

  private:
    cv::FileNode root_;
    std::string origin_;
};

void validateCamera(const std::string& origin, const std::string& prefix, const CameraModel& c) {
    if (c.imageSize.width < 1 || c.imageSize.height < 1) {
        fail(origin, prefix + ".image_width", "image size must be positive");
    }
    const std::pair<const char*, double> values[] = {
        {"fx", c.fx}, {"fy", c.fy}, {"ox", c.ox}, {"oy", c.oy}, {"skew", c.skew}};
    for (const auto& [key, v] : values) {
        requireFinite(origin, prefix + "." + key, v);
    }
    if (c.imageSize.width > kMaxImageSide || c.imageSize.height > kMaxImageSide) {
        fail(origin, prefix + ".image_width",
             "image size above " + std::to_string(kMaxImageSide) + " pixels per side");
    }
    if (!(c.fx > 0)) {
        fail(origin, prefix + ".fx", "focal length must be positive");
    }
    if (!(c.fy > 0)) {
        fail(origin, prefix + ".fy", "focal length must be positive");
    }
    const double maxFocal = kMaxFocalInWidths * std::max(c.imageSize.width, c.imageSize.height);
    if (c.fx > maxFocal) {
        fail(origin, prefix + ".fx", "focal length above 100 image widths");
    }
    if (c.fy > maxFocal) {
        fail(origin, prefix + ".fy", "focal length above 100 image widths");
    }
    if (c.ox < 0 || c.ox > c.imageSize.width) {
        fail(origin, prefix + ".ox", "principal point outside the image");
    }
    if (c.oy < 0 || c.oy > c.imageSize.height) {
        fail(origin, prefix + ".oy", "principal point outside the image");
    }
    if (std::abs(c.skew) > 0.1) {
        fail(origin, prefix + ".skew", "|skew| above 0.1 is not a camera");
    }
    for (double k : c.distortion) {
        requireFinite(origin, prefix + ".distortion", k);
        if (std::abs(k) > 10) {
            fail(origin, prefix + ".distortion", "coefficient beyond +-10");
        }
    }
}

void validateRotation(const std::string& origin, const std::string& key, const Eigen::Matrix3d& r) {
    if (!r.allFinite()) {
        fail(origin, key, "not finite");
    }
    if (!(rotationDeviation(r) <= 1e-6)) {
        fail(origin, key, "not a rotation (orthonormal within 1e-6, det +1)");
    }
}

void validateVector(const std::string& origin, const std::string& key, const Eigen::Vector3d& v,
                    double maxNormMm) {
    if (!v.allFinite()) {
        fail(origin, key, "not finite");
    }
    if (!(v.norm() <= maxNormMm)) {
        std::ostringstream why;
        why << "length " << v.norm() << " mm is beyond " << maxNormMm
            << " mm (ROSA works within 15 m of its lander; docs/calibration-format.md)";
        fail(origin, key, why.str());
    }
}

}  // namespace

void validate(const Calibration& c) {
    const std::string& origin = c.name.empty() ? std::string("calibration") : c.name;
    validateCamera(origin, "left", c.left);
    validateCamera(origin, "right", c.right);
    validateRotation(origin, "stereo.R", c.stereo.R);
    validateVector(origin, "stereo.T", c.stereo.T, kMaxBaselineMm);
    if (c.stereo.T.norm() < 1) {
        fail(origin, "stereo.T", "baseline below 1 mm");
    }
    validateRotation(origin, "lander.R1", c.lander.R1);
    validateVector(origin, "lander.T1", c.lander.T1, kMaxChainOffsetMm);
    validateVector(origin, "lander.T2", c.lander.T2, kMaxChainOffsetMm);
    validateVector(origin, "lander.T3", c.lander.T3, kMaxChainOffsetMm);
    // The total: the left camera's centre in the base frame through the whole chain
    // (P_c = 0: P_w = -R1' T1, P_p = P_w - T2, P_b = P_p - T3).
    const Eigen::Vector3d centre =
        -c.lander.R1.transpose() * c.lander.T1 - c.lander.T2 - c.lander.T3;
    if (!(centre.norm() <= kMaxChainOffsetMm)) {
        std::ostringstream why;
        why << "the chain puts the left camera " << centre.norm()
            << " mm from the base frame, beyond " << kMaxChainOffsetMm
            << " mm (T1, T2 and T3 together; ROSA works within 15 m of its lander)";
        fail(origin, "lander.T1", why.str());
    }
    if (c.lander.panSign != 1.0 && c.lander.panSign != -1.0) {
        fail(origin, "lander.pan_sign", "must be 1 or -1");
    }
}

namespace {

// An upper bound of how deep `text` nests: the indentation levels of block style and the
// sequence dashes that open a line ("- - - x"), plus the flow brackets anywhere (every
// bracket counts, even in quotes: over-counting only refuses, never lets a deep one pass).
std::size_t yamlNesting(const std::string& text) {
    std::size_t deepestBlock = 0;
    std::vector<std::size_t> indents;
    std::size_t flow = 0;
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string::npos)
            end = text.size();
        if (flow == 0) {
            std::size_t col = start;
            while (col < end && text[col] == ' ')
                ++col;
            const std::size_t indent = col - start;
            std::size_t dashes = 0;
            while (col < end && text[col] == '-' && (col + 1 == end || text[col + 1] == ' ')) {
                ++dashes;
                col += 2;
                while (col < end && text[col] == ' ')
                    ++col;
            }
            const bool blank = col >= end || text[col] == '#' || text[col] == '\r';
            if (!blank) {
                while (!indents.empty() && indents.back() >= indent)
                    indents.pop_back();
                indents.push_back(indent);
                deepestBlock = std::max(deepestBlock, indents.size() + dashes);
            }
        }
        for (std::size_t i = start; i < end; ++i) {
            if (text[i] == '[' || text[i] == '{')
                ++flow;
            else if ((text[i] == ']' || text[i] == '}') && flow > 0)
                --flow;
        }
        start = end + 1;
    }
    return deepestBlock + rosa::bracketNesting(text, false);
}

}  // namespace

void checkIntegerLiterals(const std::string& text, const std::string& origin) {
    size_t line = 1;
    size_t i = 0;
    const auto delimiter = [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == '[' ||
               c == ']' || c == '{' || c == '}';
    };
    while (i < text.size()) {
        const char c = text[i];
        if (c == '\n') {
            ++line;
            ++i;
            continue;
        }
        if (c == '#') {  // a comment, to the end of the line
            while (i < text.size() && text[i] != '\n') {
                ++i;
            }
            continue;
        }
        if (c == '"' || c == '\'') {  // a quoted string (an unclosed one runs to the end)
            ++i;
            while (i < text.size() && text[i] != c) {
                if (text[i] == '\n') {
                    ++line;
                }
                i += (c == '"' && text[i] == '\\') ? 2 : 1;
            }
            ++i;
            continue;
        }
        if (delimiter(c)) {
            ++i;
            continue;
        }
        // A plain scalar (or a key: it ends at ": " too).
        size_t end = i;
        while (end < text.size() && !delimiter(text[end]) &&
               !(text[end] == ':' && (end + 1 == text.size() || delimiter(text[end + 1])))) {
            ++end;
        }
        if (end == i) {  // a lone ':'
            ++i;
            continue;
        }
        const std::string token = text.substr(i, end - i);
        i = end;
        size_t digits = (token[0] == '-' || token[0] == '+') ? 1 : 0;
        if (digits >= token.size() || !std::isdigit(static_cast<unsigned char>(token[digits]))) {
            continue;  // not a number
        }
        if (token.find_first_of(".eE") != std::string::npos &&
            token.find_first_of("xX") == std::string::npos) {
            continue;  // a real number: the parser reads it as a double, checked later
        }
        const std::string body = token.substr(digits);
        const bool decimal =
            std::all_of(body.begin(), body.end(), [](char d) { return d >= '0' && d <= '9'; });
        const auto bad = [&](const std::string& why) {
            throw CalibrationError(origin + ": line " + std::to_string(line) + ": '" + token +
                                   "' " + why);
        };
        if (!decimal || (body.size() > 1 && body[0] == '0')) {
            bad("is not a decimal whole number (the parser would read a leading 0 as octal, 0x "
                "as hexadecimal): write it in decimal without leading zeros");
        }
        // Compared as text: any length of digits is safe.
        const std::string limit = token[0] == '-' ? "2147483648" : "2147483647";
        if (body.size() > limit.size() || (body.size() == limit.size() && body > limit)) {
            bad("is beyond a 32-bit integer, which the parser would silently wrap (2^32 + 640 "
                "to 640)");
        }
    }
}

Calibration parseCalibration(const std::string& yamlText, const std::string& origin) {
    // OpenCV's YAML parser recurses once per level: a document nested 50,000 deep would
    // overflow the stack (SIGSEGV) before it could be refused.
    const std::size_t nesting = yamlNesting(yamlText);
    if (nesting > kMaxCalibrationNesting) {
        throw CalibrationError(origin + ": nested " + std::to_string(nesting) +
                               " levels deep, more than the limit of " +
                               std::to_string(kMaxCalibrationNesting) +
                               " (a calibration file nests 3)");
    }
    checkIntegerLiterals(yamlText, origin);
    cv::FileStorage fs;
    try {
        fs.open(yamlText,
                cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
        throw CalibrationError(origin + ": not OpenCV FileStorage YAML: " + e.err);
    }
    if (!fs.isOpened()) {
        throw CalibrationError(origin + ": not OpenCV FileStorage YAML");
    }
    const Reader r(fs.root(), origin);
    if (r.text("format") != "rosa-calibration/1") {
        fail(origin, "format", "expected \"rosa-calibration/1\"");
    }
    if (r.text("units") != "mm") {
        fail(origin, "units", "expected \"mm\" (lengths in millimetres)");
    }
    Calibration c;
    c.name = origin;
    c.left = r.camera("left");
    c.right = r.camera("right");
    c.stereo.R = r.rotation("stereo.R");
    c.stereo.T = r.vector3("stereo.T");
    c.lander.R1 = r.rotation("lander.R1");
    c.lander.T1 = r.vector3("lander.T1");
    c.lander.T2 = r.vector3("lander.T2");
    c.lander.T3 = r.vector3("lander.T3");
    c.lander.panSign = r.number("lander.pan_sign");
    validate(c);
    return c;
}

Calibration loadCalibration(const std::filesystem::path& file) {
    std::string text;
    try {
        text = rosa::readBoundedFile(file, rosa::kMaxCalibrationBytes);
    } catch (const std::exception& e) {
        throw CalibrationError(e.what());
    }
    return parseCalibration(text, file.string());
}

namespace {

void writeList(std::ostream& out, const double* v, int n) {
    out << "[";
    for (int i = 0; i < n; ++i) {
        out << (i ? ", " : " ") << v[i];
    }
    out << " ]\n";
}

void writeCamera(std::ostream& out, const std::string& key, const CameraModel& c) {
    out << key << ":\n"
        << "   image_width: " << c.imageSize.width << "\n"
        << "   image_height: " << c.imageSize.height << "\n"
        << "   fx: " << c.fx << "\n   fy: " << c.fy << "\n   ox: " << c.ox << "\n   oy: " << c.oy
        << "\n   skew: " << c.skew << "\n   distortion: ";
    writeList(out, c.distortion.data(), 5);
}

void writeMatrix(std::ostream& out, const std::string& key, const Eigen::Matrix3d& m) {
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rowMajor = m;
    out << "   " << key << ": ";
    writeList(out, rowMajor.data(), 9);
}

void writeVector(std::ostream& out, const std::string& key, const Eigen::Vector3d& v) {
    out << "   " << key << ": ";
    writeList(out, v.data(), 3);
}

}  // namespace

std::string toYaml(const Calibration& c) {
    std::ostringstream out;
    out << std::setprecision(17);
    out << "%YAML:1.0\n---\nformat: \"rosa-calibration/1\"\nunits: \"mm\"\n";
    writeCamera(out, "left", c.left);
    writeCamera(out, "right", c.right);
    out << "stereo:\n";
    writeMatrix(out, "R", c.stereo.R);
    writeVector(out, "T", c.stereo.T);
    out << "lander:\n";
    writeMatrix(out, "R1", c.lander.R1);
    writeVector(out, "T1", c.lander.T1);
    writeVector(out, "T2", c.lander.T2);
    writeVector(out, "T3", c.lander.T3);
    out << "   pan_sign: " << c.lander.panSign << "\n";
    return out.str();
}

void saveCalibration(const std::filesystem::path& file, const Calibration& c) {
    validate(c);
    // The exact text, through every check loading makes: nothing is written that loading
    // would refuse.
    const std::string text = toYaml(c);
    parseCalibration(text, file.string());
    rosa::writeFileAtomically(file, text);
}

}  // namespace rosa::calib
