#include "rosa/stereo/triangulate.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

using namespace rosa;

namespace {

const Eigen::Vector3d kPoints[] = {
    {-40, -80, 1500}, {300, 200, 2500}, {-500, 120, 4000}, {30, -20, 7000}, {10, 40, 13000}};

}  // namespace

TEST(Triangulation, RefinedRecoversProjectedPointsExactly) {
    const calib::Calibration c = rosa::testing::thesisCalibration();
    const stereo::Triangulator t(c);
    for (const auto& x : kPoints) {
        const auto p = t.triangulate(t.projectLeft(x), t.projectRight(x), stereo::Method::Refined);
        EXPECT_LT((p.leftCamera - x).norm(), 1e-6 * x.norm()) << x.transpose();
        EXPECT_LT(p.residualPx, 1e-6);
        // Undistorting first already gets the linear solution there (no noise).
        const auto u =
            t.triangulate(t.projectLeft(x), t.projectRight(x), stereo::Method::Undistorted);
        EXPECT_LT((u.leftCamera - x).norm(), 1e-5 * x.norm());
    }
}

TEST(Triangulation, ThesisEquationsAreExactWithoutDistortion) {
    // Eq. 4.12 with T_zs (erratum 5) and the right-hand side's sign from the projection
    // equations: exact on an ideal pinhole pair. The printed sign would not be.
    calib::Calibration c = rosa::testing::thesisCalibration();
    c.left.distortion = {0, 0, 0, 0, 0};
    c.right.distortion = {0, 0, 0, 0, 0};
    const stereo::Triangulator t(c);
    for (const auto& x : kPoints) {
        const auto p = t.triangulate(t.projectLeft(x), t.projectRight(x), stereo::Method::Thesis);
        EXPECT_LT((p.leftCamera - x).norm(), 1e-6 * x.norm());
    }
}

TEST(Triangulation, IgnoringDistortionCostsDepth) {
    // With the thesis's lenses the raw centroids of a point off the image centre give a
    // different depth: the error the thesis accepted (section 5.2).
    const calib::Calibration c = rosa::testing::thesisCalibration();
    const stereo::Triangulator t(c);
    const Eigen::Vector3d x(-700, -500, 2500);
    const auto p = t.triangulate(t.projectLeft(x), t.projectRight(x), stereo::Method::Thesis);
    EXPECT_GT((p.leftCamera - x).norm(), 2.0);
    EXPECT_GT(p.residualPx, 0.05);
}

TEST(Triangulation, AgreesWithOpenCv) {
    const calib::Calibration c = rosa::testing::thesisCalibration();
    const stereo::Triangulator t(c);
    cv::Matx34d pl, pr;
    cv::Mat r, tr;
    cv::eigen2cv(c.stereo.R, r);
    cv::eigen2cv(c.stereo.T, tr);
    cv::Mat rt;
    cv::hconcat(r, tr, rt);
    pl = cv::Matx34d(cv::Mat(cv::Mat(c.left.cameraMatrix()) * cv::Mat::eye(3, 4, CV_64F)));
    pr = cv::Matx34d(cv::Mat(cv::Mat(c.right.cameraMatrix()) * rt));
    for (const auto& x : kPoints) {
        const Eigen::Vector2d l = t.idealLeft(t.projectLeft(x)),
                              rr = t.idealRight(t.projectRight(x));
        cv::Mat out;
        cv::triangulatePoints(pl, pr, cv::Mat(cv::Point2d(l.x(), l.y())),
                              cv::Mat(cv::Point2d(rr.x(), rr.y())), out);
        const Eigen::Vector3d cvX(out.at<double>(0) / out.at<double>(3),
                                  out.at<double>(1) / out.at<double>(3),
                                  out.at<double>(2) / out.at<double>(3));
        const auto p = t.triangulate(t.projectLeft(x), t.projectRight(x), stereo::Method::Refined);
        EXPECT_LT((p.leftCamera - cvX).norm(), 1e-4 * x.norm());
    }
}

TEST(Triangulation, ResidualRevealsMismatchedBlobs) {
    const stereo::Triangulator t(rosa::testing::thesisCalibration());
    const Eigen::Vector3d x(100, 50, 3000);
    // A blob 8 px off the epipolar line cannot be the same LED.
    const auto p = t.triangulate(t.projectLeft(x), t.projectRight(x) + Eigen::Vector2d(0, 8));
    EXPECT_GT(p.residualPx, 2.0);
    // Noise-sized offsets give noise-sized residuals.
    const auto q = t.triangulate(t.projectLeft(x), t.projectRight(x) + Eigen::Vector2d(0.05, 0.05));
    EXPECT_LT(q.residualPx, 0.06);
}
