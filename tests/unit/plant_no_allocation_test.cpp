// Plant::step, sample and signals do not allocate. Counts global operator new with a counter
// local to this file: tests/unit/allocation_counter.hpp (branch `blocks`) did not exist in
// this tree yet; once it lands, this file should switch to it and drop its own operators.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "control/plant/model_b.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "control/plant/rigid_rotor_plant.hpp"

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

void* counted_aligned_alloc(std::size_t size, std::align_val_t align) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  const auto a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded == 0 ? a : rounded)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) {
  return counted_alloc(size);
}
void* operator new[](std::size_t size) {
  return counted_alloc(size);
}
void* operator new(std::size_t size, std::align_val_t a) {
  return counted_aligned_alloc(size, a);
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return counted_aligned_alloc(size, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace ambd::plant {
namespace {

// Runs 1e5 control periods with every feature active (speed, unbalance, runout, noise,
// contact on the ring, saturating currents) and counts allocations in the hot calls.
long allocations_in_loop(Plant& p) {
  std::vector<double> signals(p.signal_names().size());
  p.set_speed_hz(200.0);
  g_allocations = 0;
  g_counting = true;
  double sink = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const double ref = 6.0 * std::sin(1e-3 * k);  // beyond the 4 A limit, lifts and drops
    p.step(1e-4, {ref, ref, -ref, ref});
    const control::Measurement m = p.sample();
    p.signals(signals);
    sink += m.displacement_m[0] + signals[0] + (p.finite() ? 0.0 : 1.0) + p.touchdowns();
  }
  g_counting = false;
  EXPECT_TRUE(std::isfinite(sink));
  return g_allocations.load();
}

TEST(PlantNoAllocation, ModelAStepSampleSignals) {
  // Make sure the counter counts at all.
  g_allocations = 0;
  g_counting = true;
  auto* probe = new int(1);
  g_counting = false;
  delete probe;
  ASSERT_EQ(g_allocations.load(), 1);

  PointMassParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.runout = {{1, 0.2e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.09e-6, 0.0}};
  params.noise = {5e-8, 2e-3};
  PointMassPlant p(params, 3);
  p.place_rotor(0.0, 0.0);  // armed: it will land and count
  EXPECT_EQ(allocations_in_loop(p), 0);
  EXPECT_GT(p.touchdowns(), 0);  // the loop did exercise the contact
}

TEST(PlantNoAllocation, ModelCStepSampleSignals) {
  RigidRotorParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.couple_eccentricity_m = 0.5e-6;
  params.runout = {{1, 0.2e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.09e-6, 0.0}};
  params.noise = {5e-8, 2e-3};
  RigidRotorPlant p(params, 3);
  p.place_rotor(Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero());
  EXPECT_EQ(allocations_in_loop(p), 0);
  EXPECT_GT(p.touchdowns(), 0);
}

TEST(PlantNoAllocation, ModelBStepSampleSignals) {
  // Model B evaluates the nonlinear bearing force (eqs 3-6) at every RK4 stage.
  ModelBParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.runout = {{1, 0.2e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.09e-6, 0.0}};
  params.noise = {5e-8, 2e-3};
  ModelBPlant p(params, 3);
  p.place_rotor(0.0, 0.0);
  EXPECT_EQ(allocations_in_loop(p), 0);
  EXPECT_GT(p.touchdowns(), 0);
}

}  // namespace
}  // namespace ambd::plant
