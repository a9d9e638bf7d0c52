// No heap allocation after start-up in the real-time stages (DESIGN §1): every
// operator new is counted while a stage ticks, through the whole simulated run.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <map>
#include <new>
#include <string>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"

namespace {

thread_local bool t_counting = false;
std::atomic<std::uint64_t> g_allocations{0};

void* counted_alloc(std::size_t n, std::size_t align = 0) {
  if (t_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = nullptr;
  if (align > alignof(std::max_align_t)) {
    if (posix_memalign(&p, align, n == 0 ? 1 : n) != 0) p = nullptr;
  } else {
    p = std::malloc(n == 0 ? 1 : n);
  }
  return p;
}

}  // namespace

// Replaceable global allocation functions (all throwing and nothrow forms). GCC
// cannot see that these replace the pairing it checks, hence the pragma.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted_alloc(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted_alloc(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace carenav {
namespace {

/// Counts allocations per stage while that stage ticks.
class CountingObserver final : public rt::StageObserver {
 public:
  void before(const rt::Stage&) override {
    start_ = g_allocations.load();
    t_counting = true;
  }
  void after(const rt::Stage& s) override {
    t_counting = false;
    auto& e = per_stage_[s.name()];
    e.allocations += g_allocations.load() - start_;
    ++e.ticks;
  }
  struct Entry {
    std::uint64_t allocations = 0, ticks = 0;
  };
  std::map<std::string, Entry> per_stage_;

 private:
  std::uint64_t start_ = 0;
};

TEST(Allocation, HookCountsAllocations) {
  // The hook must see an allocation, or the test below proves nothing.
  const auto before = g_allocations.load();
  t_counting = true;
  auto* p = new std::string(100, 'x');
  t_counting = false;
  delete p;
  EXPECT_GT(g_allocations.load(), before);
}

TEST(Allocation, NoHeapAllocationInAnyStageAfterStart) {
  rt::ControllerConfig cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  cfg.duration_s = 40.0;
  rt::Controller controller(cfg);  // everything is allocated here
  CountingObserver obs;
  rt::RunOptions opts;
  opts.observer = &obs;
  const auto r = controller.run(opts);
  ASSERT_GT(r.planner_cycles, 300u);
  ASSERT_EQ(obs.per_stage_.count("estimation"), 1u);
  ASSERT_EQ(obs.per_stage_.count("planner"), 1u);
  for (const auto& [name, e] : obs.per_stage_) {
    EXPECT_GT(e.ticks, 0u) << name;
    EXPECT_EQ(e.allocations, 0u) << "stage '" << name << "' allocated " << e.allocations << " times in " << e.ticks
                                 << " ticks";
  }
}

}  // namespace
}  // namespace carenav
