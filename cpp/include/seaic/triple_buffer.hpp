// seaic: a lock-free handoff of whole values from writer threads to the real-time thread.
#pragma once

#include <atomic>
#include <mutex>

namespace seaic {

/// Triple buffer: writers publish whole values; the real-time reader takes the latest one without
/// blocking, locking or allocating. A value is seen whole or not at all; values published between two
/// takes are skipped (the latest wins).
///
/// Three slots: the reader owns `front`, the writers own `back` (serialised among themselves by a mutex
/// that the reader never touches), and `middle` is exchanged atomically with a "fresh" flag.
template <typename T>
class TripleBuffer {
 public:
  explicit TripleBuffer(const T& initial) : slots_{initial, initial, initial} {}
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Any thread but the reader. May allocate (copying T); never waits for the reader.
  void publish(const T& value) {
    std::lock_guard<std::mutex> lock(writers_);
    slots_[back_] = value;
    back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex;
  }

  /// The reader thread only: takes the latest published value into front(), if there is one.
  /// noexcept, lock-free, allocation-free. @return true if a new value was taken.
  bool take() noexcept {
    if (!(middle_.load(std::memory_order_acquire) & kFresh)) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }

  /// The reader's value (the reader may modify it in place).
  T& front() noexcept { return slots_[front_]; }
  const T& front() const noexcept { return slots_[front_]; }

  static_assert(std::atomic<unsigned>::is_always_lock_free, "the handoff must be lock-free");

 private:
  static constexpr unsigned kFresh = 4u, kIndex = 3u;
  T slots_[3];
  std::atomic<unsigned> middle_{1u};
  unsigned front_ = 0u;
  unsigned back_ = 2u;
  std::mutex writers_;
};

}  // namespace seaic
