// The whole per-cycle computation allocates nothing: Eigen's malloc guard is armed, global
// operator new is counted, and so is every other malloc (malloc_counter.c), on the thread under
// test: other threads cannot fail it.
#define EIGEN_RUNTIME_NO_MALLOC
// Eigen's guard only asserts when eigen_assert is live; keep it live in this Release test.
#define eigen_assert(x) \
  do {                  \
    if (!(x)) eigen_assert_failed(#x); \
  } while (false)

#include <cstdio>
#include <cstdlib>
#include <new>

inline void eigen_assert_failed(const char* what) {
  std::fprintf(stderr, "Eigen assertion failed: %s\n", what);
  std::abort();
}

#include <gtest/gtest.h>

#include "arm_cases.hpp"
#include "support/malloc_counter.h"
#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace {
thread_local long g_new_calls = 0;
}

void* operator new(std::size_t size) {
  ++g_new_calls;
  if (void* p = uncounted_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void operator delete(void* p) noexcept { uncounted_free(p); }
void operator delete[](void* p) noexcept { uncounted_free(p); }
void operator delete(void* p, std::size_t) noexcept { uncounted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { uncounted_free(p); }

namespace selfmotion::arm {
namespace {

using namespace testing;

class NoAllocation : public ::testing::TestWithParam<ArmCase> {};

TEST_P(NoAllocation, PerCycleComputation) {
  const ArmModel model = load(GetParam());
  ArmData data(model);
  ArmAngleReference reference = make_arm_angle_reference(model);
  std::mt19937 rng(11);
  std::vector<Vector7> qs, q_dots;
  for (int i = 0; i < 1000; ++i) {
    qs.push_back(random_q(model, rng));
    q_dots.push_back(random_velocity(rng));
  }
  double checksum = 0.0;

  const long new_before = g_new_calls;
  Eigen::internal::set_is_malloc_allowed(false);
  malloc_counter_start();
  for (std::size_t i = 0; i < qs.size(); ++i) {
    forward_kinematics(model, data, qs[i]);
    tip_jacobian(model, data);
    tip_bias_acceleration(model, data, q_dots[i]);
    mass_matrix(model, data);
    nonlinear_effects(model, data, q_dots[i]);
    gravity_torques(model, data);
    update_arm_angle(model, data, reference);
    arm_angle_bias(model, data, reference, q_dots[i]);
    checksum += data.M(0, 0) + data.nle[1] + data.arm_angle.psi + data.arm_angle.n_q[2];
  }
  const long mallocs = malloc_counter_stop();
  Eigen::internal::set_is_malloc_allowed(true);

  EXPECT_EQ(g_new_calls - new_before, 0);
  EXPECT_EQ(mallocs, 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

// The counters work: a std::vector and a dynamic Eigen matrix are both seen.
TEST(NoAllocationCounters, SeeAllocations) {
  const long new_before = g_new_calls;
  malloc_counter_start();
  std::vector<double> v(100, 1.0);
  Eigen::MatrixXd m = Eigen::MatrixXd::Ones(10, 10);
  const long mallocs = malloc_counter_stop();
  EXPECT_GE(g_new_calls - new_before, 1);
  EXPECT_GE(mallocs, 1);
  EXPECT_DOUBLE_EQ(v[5] + m(3, 3), 2.0);
}

INSTANTIATE_TEST_SUITE_P(Arms, NoAllocation, ::testing::ValuesIn(arm_cases()), CaseName());

}  // namespace
}  // namespace selfmotion::arm
