// Uses the installed suite: the PTU-46 protocol (rosa::ptu) and stereo triangulation
// (rosa::stereo) on a calibration file; tests/install/install_test.sh checks the output.
#include <cstdio>
#include <exception>
#include <iostream>

#include <Eigen/Core>

#include "rosa/calib/calibration.h"
#include "rosa/ptu/protocol.h"
#include "rosa/stereo/triangulate.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: rosa_consumer CALIBRATION.yaml\n";
        return 2;
    }
    try {
        std::cout << "rosa " << ROSA_FOUND_VERSION << "\n";
        std::cout << "ptu: ["
                  << rosa::ptu::formatCommand(rosa::ptu::CommandId::Position, rosa::ptu::Axis::Pan,
                                              -500)
                  << "]\n";
        // A point 3 m in front of the left camera, seen by both cameras and triangulated back.
        const rosa::stereo::Triangulator triangulator(rosa::calib::loadCalibration(argv[1]));
        const Eigen::Vector3d truth(120.0, -40.0, 3000.0);
        const rosa::stereo::StereoPoint point = triangulator.triangulate(
            triangulator.projectLeft(truth), triangulator.projectRight(truth));
        std::printf("stereo: %.1f %.1f %.1f\n", point.leftCamera.x(), point.leftCamera.y(),
                    point.leftCamera.z());
        return 0;
    } catch (const std::exception& error) {
        std::cerr << "rosa_consumer: " << error.what() << "\n";
        return 1;
    }
}
