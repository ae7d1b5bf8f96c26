// seaic: putting a control loop's thread on real-time terms (Linux): SCHED_FIFO and locked memory.
#pragma once

#include <string>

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

}  // namespace seaic::hw
