#include "seaic/hw/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace seaic::hw {

std::string RealtimeStatus::describe(int priority) const {
  std::string s = fifo ? "SCHED_FIFO " + std::to_string(priority)
                       : std::string("normal scheduling (SCHED_FIFO refused: ") + std::strerror(fifo_error) + ")";
  s += memory_locked ? ", memory locked"
                     : std::string(", memory not locked (mlockall refused: ") + std::strerror(memory_error) + ")";
  return s;
}

RealtimeStatus enter_realtime(int priority) noexcept {
  RealtimeStatus s;
  s.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  if (!s.memory_locked) s.memory_error = errno;
  sched_param sp{};
  sp.sched_priority = priority;
  s.fifo_error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  s.fifo = s.fifo_error == 0;
  return s;
}

void leave_realtime() noexcept {
  sched_param sp{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
}

CpuLoad::CpuLoad(int threads) try {
  for (int i = 0; i < threads; ++i)
    threads_.emplace_back([this] {
      leave_realtime();  // a created thread inherits its creator's SCHED_FIFO: the load must not starve the loop
      double x = 1.0;
      while (!quit_.load(std::memory_order_relaxed)) {
        for (int k = 0; k < 100000; ++k) x = std::sqrt(x * x + 1e-9 * k) * 0.999999;
        sink_.store(x, std::memory_order_relaxed);
      }
    });
} catch (...) {  // the destructor does not run: stop and join what was started, then report
  quit_ = true;
  for (std::thread& t : threads_) t.join();
  throw;
}

CpuLoad::~CpuLoad() {
  quit_ = true;
  for (std::thread& t : threads_) t.join();
}

}  // namespace seaic::hw
