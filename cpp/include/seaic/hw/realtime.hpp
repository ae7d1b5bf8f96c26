// seaic: putting a control loop's thread on real-time terms (Linux): SCHED_FIFO and locked memory.
#pragma once

#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace seaic::hw {

/// What enter_realtime() got. Each part is asked for on its own; a refused part leaves the process as it was.
struct RealtimeStatus {
  bool memory_locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE): no page faults in the loop
  int memory_error = 0;        ///< errno of a refused mlockall (EPERM: run as root or grant CAP_IPC_LOCK)
  bool fifo = false;           ///< the calling thread runs SCHED_FIFO at the priority asked for
  int fifo_error = 0;          ///< the error of a refused pthread_setschedparam (EPERM: CAP_SYS_NICE)
  /// One line for a log, e.g. "SCHED_FIFO 80, memory locked" or what was refused and why.
  std::string describe(int priority) const;
};

/// Locks the process's memory and moves the calling thread to SCHED_FIFO at `priority` (1..99). Threads created
/// afterwards inherit SCHED_FIFO: give non-real-time ones SCHED_OTHER back (leave_realtime()). noexcept.
RealtimeStatus enter_realtime(int priority) noexcept;
/// The calling thread back to SCHED_OTHER. noexcept.
void leave_realtime() noexcept;

/// A CPU load for latency measurements (seaic-fri-host --load, seaic_bench_fri_loop --load): `threads` threads at
/// normal priority (each leaves the SCHED_FIFO it may have inherited) doing floating-point work until the object is
/// destroyed. Not for a robot's run: it only shows what the loop's tails are under a busy machine.
class CpuLoad {
 public:
  /// @throws std::system_error if a thread cannot be started.
  explicit CpuLoad(int threads);
  ~CpuLoad();
  CpuLoad(const CpuLoad&) = delete;
  CpuLoad& operator=(const CpuLoad&) = delete;
  int threads() const noexcept { return static_cast<int>(threads_.size()); }

 private:
  std::atomic<bool> quit_{false};
  std::atomic<double> sink_{0.0};
  std::vector<std::thread> threads_;
};

}  // namespace seaic::hw
