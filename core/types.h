#pragma once
/// Fixed-size linear-algebra types shared by every exozero library. Sizes are part of the type:
/// the exoskeleton and the human arm both have 5 DOF in the joint order of docs/architecture.md "Corrections to the reference paper"
/// [shoulder flexion, shoulder abduction, shoulder internal rotation, elbow flexion, pronation].
#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace exo {

inline constexpr int kNumJoints = 5;

using Vector3 = Eigen::Matrix<double, 3, 1>;
using Vector5 = Eigen::Matrix<double, 5, 1>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix<double, 3, 3>;
using Matrix5 = Eigen::Matrix<double, 5, 5>;
using Matrix35 = Eigen::Matrix<double, 3, 5>;
using Matrix65 = Eigen::Matrix<double, 6, 5>;
using Matrix4 = Eigen::Matrix<double, 4, 4>;

/// Names of the five joints, in order; used in CSV headers, YAML keys and messages.
inline constexpr std::array<const char*, kNumJoints> kJointNames = {
    "shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion", "pronation"};

}  // namespace exo
