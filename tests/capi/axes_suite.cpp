// SPDX-License-Identifier: MIT
// The host axes and units conversion of the C ABI (plugin/src/axes.h), tested on its own: the
// named conventions, round trips, rotations as R' = M R M^T, and the composition of transforms.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "axes.h"

namespace {

using flinch::Quat;
using flinch::Transform;
using flinch::Vec3;
using flinch::capi::AxesConversion;

AxesConversion conversion(uint32_t axes) {
  const auto c = AxesConversion::of(axes);
  REQUIRE(c.has_value());
  return *c;
}

const uint32_t kAllAxes[] = {FLINCH_AXES_FLINCH, FLINCH_AXES_UNITY, FLINCH_AXES_UNREAL};

void check_near(const Vec3& a, const Vec3& b, float tolerance) {
  CAPTURE(a.transpose());
  CAPTURE(b.transpose());
  CHECK((a - b).norm() <= tolerance);
}

// Angle between two rotations. [rad]
float angle_between(const Quat& a, const Quat& b) {
  // Eigen's angularDistance (atan2 of the relative rotation's parts) resolves small angles that
  // acos of the dot product rounds to 0 below about 7e-4 rad.
  return a.normalized().angularDistance(b.normalized());
}

struct Samples {
  std::vector<Vec3> points;
  std::vector<Quat> rotations;
};

Samples random_samples(int count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  Samples s;
  for (int i = 0; i < count; ++i) {
    s.points.emplace_back(u(rng), u(rng), u(rng));
    s.rotations.push_back(Quat(u(rng), u(rng), u(rng), u(rng)).normalized());
  }
  return s;
}

}  // namespace

TEST_SUITE("c_abi_axes") {
  TEST_CASE("only the three named conventions exist") {
    for (const uint32_t axes : kAllAxes) CHECK(AxesConversion::of(axes).has_value());
    CHECK_FALSE(AxesConversion::of(3).has_value());
    CHECK_FALSE(AxesConversion::of(0xFFFFFFFFu).has_value());
  }

  TEST_CASE("a point 1.8 m above the ground is (0, 1.8, 0) in Unity and (0, 0, 180) in Unreal") {
    const Vec3 head(0.0f, 1.8f, 0.0f);
    check_near(conversion(FLINCH_AXES_FLINCH).to_host(head), head, 0.0f);
    check_near(conversion(FLINCH_AXES_UNITY).to_host(head), Vec3(0.0f, 1.8f, 0.0f), 0.0f);
    check_near(conversion(FLINCH_AXES_UNREAL).to_host(head), Vec3(0.0f, 0.0f, 180.0f), 1e-4f);
    check_near(conversion(FLINCH_AXES_UNREAL).to_flinch(Vec3(0.0f, 0.0f, 180.0f)), head, 1e-6f);
    CHECK(conversion(FLINCH_AXES_UNREAL).length_to_host(0.11f) == doctest::Approx(11.0f));
  }

  TEST_CASE("forward, left and up map onto each convention's own axes") {
    const AxesConversion unity = conversion(FLINCH_AXES_UNITY);
    const AxesConversion unreal = conversion(FLINCH_AXES_UNREAL);
    // Flinch: the character faces +Z, its left is +X, up is +Y.
    check_near(unity.to_host(flinch::kForward), Vec3(0, 0, 1), 0.0f);    // +Z forward
    check_near(unity.to_host(flinch::kAxisLeft), Vec3(-1, 0, 0), 0.0f);  // +X right
    check_near(unity.to_host(flinch::kUp), Vec3(0, 1, 0), 0.0f);
    check_near(unreal.to_host(flinch::kForward), Vec3(100, 0, 0), 0.0f);    // +X forward, cm
    check_near(unreal.to_host(flinch::kAxisLeft), Vec3(0, -100, 0), 0.0f);  // +Y right
    check_near(unreal.to_host(flinch::kUp), Vec3(0, 0, 100), 0.0f);         // +Z up
    check_near(unity.host_up(), Vec3(0, 1, 0), 0.0f);
    check_near(unreal.host_up(), Vec3(0, 0, 1), 0.0f);
    // Both are reflections of Flinch's right-handed frame.
    CHECK(unity.matrix().determinant() == doctest::Approx(-1.0f));
    CHECK(unreal.matrix().determinant() == doctest::Approx(-1.0f));
  }

  TEST_CASE("points and rotations round-trip, exactly for the metre conventions") {
    const Samples s = random_samples(500);
    for (const uint32_t axes : kAllAxes) {
      CAPTURE(axes);
      const AxesConversion c = conversion(axes);
      const float point_tolerance = axes == FLINCH_AXES_UNREAL ? 1e-6f : 0.0f;
      for (size_t i = 0; i < s.points.size(); ++i) {
        check_near(c.to_flinch(c.to_host(s.points[i])), s.points[i], point_tolerance);
        check_near(c.to_host(c.to_flinch(s.points[i])), s.points[i], point_tolerance * 100.0f);
        // Signed permutations: rotations round-trip bit for bit in every convention.
        const Quat& q = s.rotations[i];
        CHECK(c.rotation_to_flinch(c.rotation_to_host(q)).coeffs() == q.coeffs());
        CHECK(c.rotation_to_host(c.rotation_to_flinch(q)).coeffs() == q.coeffs());
      }
    }
  }

  TEST_CASE("a rotation converts as M R M^T, and stays a proper rotation") {
    const Samples s = random_samples(200);
    for (const uint32_t axes : kAllAxes) {
      CAPTURE(axes);
      const AxesConversion c = conversion(axes);
      const Eigen::Matrix3f m = c.matrix();
      for (const Quat& q : s.rotations) {
        const Eigen::Matrix3f expected = m * q.toRotationMatrix() * m.transpose();
        const Eigen::Matrix3f got = c.rotation_to_host(q).toRotationMatrix();
        CHECK((got - expected).cwiseAbs().maxCoeff() <= 1e-5f);
        CHECK(got.determinant() == doctest::Approx(1.0f));
      }
      // And it rotates the converted vectors: (R p)_host = R_host p_host.
      for (size_t i = 0; i < s.points.size(); ++i) {
        const Quat& q = s.rotations[i];
        check_near(c.to_host(q * s.points[i]), c.rotation_to_host(q) * c.to_host(s.points[i]),
                   axes == FLINCH_AXES_UNREAL ? 2e-3f : 2e-5f);
      }
    }
  }

  TEST_CASE("transforms compose the same way on both sides of the conversion") {
    const Samples s = random_samples(100);
    for (const uint32_t axes : kAllAxes) {
      CAPTURE(axes);
      const AxesConversion c = conversion(axes);
      for (size_t i = 0; i + 1 < s.points.size(); ++i) {
        const Transform a{s.rotations[i], s.points[i]};
        const Transform b{s.rotations[i + 1], s.points[i + 1]};
        const Transform host = c.to_host(a) * c.to_host(b);
        const Transform expected = c.to_host(a * b);
        CHECK(angle_between(host.rotation, expected.rotation) <= 1e-3f);
        check_near(host.translation, expected.translation,
                   axes == FLINCH_AXES_UNREAL ? 5e-3f : 5e-5f);
      }
    }
  }

  TEST_CASE("a host yaw turns toward the host's right as the host's engine would") {
    // Unity: Quaternion.Euler(0, 90, 0) turns +Z (forward) to +X (right). The same rotation in
    // Flinch's frame turns the character's forward (+Z) to its right (-X).
    const AxesConversion unity = conversion(FLINCH_AXES_UNITY);
    const Quat unity_yaw(Eigen::AngleAxisf(std::numbers::pi_v<float> / 2.0f, unity.host_up()));
    check_near(unity_yaw * Vec3(0, 0, 1), Vec3(1, 0, 0), 1e-6f);
    check_near(unity.rotation_to_flinch(unity_yaw) * flinch::kForward, -flinch::kAxisLeft, 1e-6f);
    // Unreal: a yaw of 90 degrees about +Z turns +X (forward) to +Y (right).
    const AxesConversion unreal = conversion(FLINCH_AXES_UNREAL);
    const Quat unreal_yaw(Eigen::AngleAxisf(std::numbers::pi_v<float> / 2.0f, unreal.host_up()));
    check_near(unreal_yaw * Vec3(1, 0, 0), Vec3(0, 1, 0), 1e-6f);
    check_near(unreal.rotation_to_flinch(unreal_yaw) * flinch::kForward, -flinch::kAxisLeft, 1e-6f);
  }

  TEST_CASE("flinch_transform is read and written as translation[3] and x, y, z, w") {
    const AxesConversion unreal = conversion(FLINCH_AXES_UNREAL);
    const Quat q = Quat(0.9f, 0.1f, -0.3f, 0.2f).normalized();
    const Transform t{q, Vec3(0.25f, 1.5f, -0.75f)};
    flinch_transform host{};
    unreal.to_host(t, host);
    CHECK(host.translation[0] == doctest::Approx(-75.0f));
    CHECK(host.translation[1] == doctest::Approx(-25.0f));
    CHECK(host.translation[2] == doctest::Approx(150.0f));
    const Quat hq(host.rotation[3], host.rotation[0], host.rotation[1], host.rotation[2]);
    CHECK(angle_between(hq, unreal.rotation_to_host(q)) <= 1e-6f);
    const Transform back = unreal.to_flinch(host);
    check_near(back.translation, t.translation, 1e-6f);
    CHECK(back.rotation.coeffs() == q.coeffs());
  }
}
