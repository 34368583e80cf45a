// Lock-free building blocks between the controller tick and the bridge threads. Storage is
// allocated once at construction; push/pop/write/read never allocate, lock or block.
#pragma once

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <memory>

namespace krcell::dds {

// Latest-value triple buffer: one writer, one reader. The writer never waits; the reader gets
// the newest complete value (intermediate ones are skipped).
template <typename T>
class TripleBuffer {
 public:
  TripleBuffer() : slots_(std::make_unique<T[]>(3)) {}
  // Writer side.
  T& back() noexcept { return slots_[back_]; }
  void commit() noexcept {
    back_ = static_cast<std::uint8_t>(middle_.exchange(back_ | kDirty, std::memory_order_acq_rel) &
                                      kIndex);
  }
  void write(const T& v) noexcept {
    back() = v;
    commit();
  }
  // Reader side: returns nullptr when nothing new was committed since the last read.
  const T* read() noexcept {
    if ((middle_.load(std::memory_order_acquire) & kDirty) == 0) return nullptr;
    front_ =
        static_cast<std::uint8_t>(middle_.exchange(front_, std::memory_order_acq_rel) & kIndex);
    return &slots_[front_];
  }

 private:
  static constexpr std::uint8_t kDirty = 0x4, kIndex = 0x3;
  std::unique_ptr<T[]> slots_;
  std::uint8_t back_ = 0;   // writer's slot
  std::uint8_t front_ = 1;  // reader's slot
  std::atomic<std::uint8_t> middle_{2};
};

// Bounded single-producer single-consumer ring.
template <typename T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity)
      : cap_(capacity + 1), slots_(std::make_unique<T[]>(cap_)) {}
  // Producer: false when full (the value is not queued).
  bool push(const T& v) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    const std::size_t n = (h + 1) % cap_;
    if (n == tail_.load(std::memory_order_acquire)) return false;
    slots_[h] = v;
    head_.store(n, std::memory_order_release);
    return true;
  }
  // Consumer: false when empty.
  bool pop(T& v) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    v = slots_[t];
    tail_.store((t + 1) % cap_, std::memory_order_release);
    return true;
  }
  bool empty() const noexcept {
    return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire);
  }

 private:
  std::size_t cap_;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

// Wake-up word: signal() is a counter increment plus a FUTEX_WAKE system call (no lock, no
// allocation, never blocks); wait() sleeps until the counter moves or the timeout passes.
class Wakeup {
 public:
  void signal() noexcept {
    word_.fetch_add(1, std::memory_order_seq_cst);
    if (waiting_.load(std::memory_order_seq_cst) != 0)
      syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word_), FUTEX_WAKE_PRIVATE, 1, nullptr,
              nullptr, 0);
  }
  std::uint32_t value() const noexcept { return word_.load(std::memory_order_acquire); }
  // Sleeps while the counter still equals `seen`, at most `timeout`.
  void wait(std::uint32_t seen, std::chrono::nanoseconds timeout) noexcept {
    waiting_.fetch_add(1, std::memory_order_seq_cst);
    if (word_.load(std::memory_order_seq_cst) == seen) {
      timespec ts{static_cast<time_t>(timeout.count() / 1000000000),
                  static_cast<long>(timeout.count() % 1000000000)};
      syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word_), FUTEX_WAIT_PRIVATE, seen, &ts,
              nullptr, 0);
    }
    waiting_.fetch_sub(1, std::memory_order_acq_rel);
  }

 private:
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  std::atomic<std::uint32_t> word_{0};
  std::atomic<std::uint32_t> waiting_{0};
};

}  // namespace krcell::dds
