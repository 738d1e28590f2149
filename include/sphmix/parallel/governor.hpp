#pragma once
/// \file
/// How many threads a loop runs on when the count is left to sphmix: a governor that times the
/// loops and keeps the count that runs them fastest on the machine as it is now.
///
/// Why: every loop ends with a join, and on a machine where another process also runs (a
/// user's workstation, a shared cluster node) one of the team's threads is often descheduled;
/// the others then wait at every join for a scheduler time slice, milliseconds against a
/// loop's tens of microseconds. On this project's 2-core machine with one busy process, the
/// paper case ran 30 times slower on two threads than on one. No fixed count is right on both
/// a quiet and a busy machine, so the count is measured: results do not depend on it (every
/// loop is a gather, bit-identical for any thread count), only the time does.
///
/// How: loops are timed in windows of kWindowLoops. The governor runs on its current count
/// (the incumbent; one thread at first) and, now and then, runs one window on a candidate
/// (twice the incumbent's count, up to the maximum, or half of it). A candidate window that is faster than the
/// incumbent's last window by more than kMargin becomes the incumbent; one that grows past
/// (1 + kMargin) times the incumbent's window is cut short, so that a trial on a bad count
/// costs at most a fraction of one window. A candidate that loses is tried again after twice
/// as many windows as before (up to kMaxBackoff), one that wins resets the backoff. The loops
/// of a time step repeat from step to step, so consecutive windows hold the same mix of loops
/// and their times compare.
///
/// The governor is a pure state machine over the times it is given (tested with made-up
/// times); parallel_for feeds it with steady_clock.

#include <algorithm>
#include <cstdint>

namespace sphmix::detail {

class ThreadGovernor {
 public:
  /// Loops in one timed window: some three steps of a two-phase step's ~40 parallel loops.
  static constexpr int kWindowLoops = 128;
  /// A candidate must be this much faster to replace the incumbent, and is abandoned once this
  /// much slower: noise of a few per cent does not move the count back and forth.
  static constexpr double kMargin = 0.05;
  /// Windows between two trials of a candidate after a win (the first trial follows the first
  /// window), and at most after losing trials.
  static constexpr int kFirstBackoff = 2;
  static constexpr int kMaxBackoff = 64;

  /// The count for the next loop, between 1 and `max_threads`. A change of the maximum
  /// (set_threads) restarts the governor on it.
  int threads(int max_threads) {
    max_threads = std::max(1, max_threads);
    if (max_threads != max_) restart(max_threads);
    return trying_ ? candidate_ : incumbent_;
  }

  /// Records a loop that ran on the count threads() returned, taking `seconds`.
  void record(double seconds) {
    window_time_ += seconds;
    ++window_loops_;
    if (trying_ && incumbent_time_ > 0 && window_time_ > (1 + kMargin) * incumbent_time_) {
      lose();  // the candidate is already slower than a whole window of the incumbent
      return;
    }
    if (window_loops_ < kWindowLoops) return;
    if (trying_) {
      if (window_time_ < (1 - kMargin) * incumbent_time_) {
        win();
      } else {
        lose();
      }
      return;
    }
    incumbent_time_ = window_time_;
    start_window();
    if (max_ > 1 && --until_trial_ <= 0) {
      candidate_ = next_candidate();
      trying_ = candidate_ != incumbent_;
      if (!trying_) until_trial_ = backoff_;
    }
  }

  [[nodiscard]] int incumbent() const { return incumbent_; }
  [[nodiscard]] bool trying() const { return trying_; }
  [[nodiscard]] int backoff() const { return backoff_; }

 private:
  void restart(int max_threads) {
    // It starts on one thread and tries more after the first window: a trial of more threads
    // on a busy machine is cut short within a few loops, whereas a first window on all of them
    // would be paid whole (128 loops of a time slice each: a second of the paper case).
    max_ = max_threads;
    incumbent_ = 1;
    candidate_ = 1;
    trying_ = false;
    incumbent_time_ = 0;
    backoff_ = kFirstBackoff;
    until_trial_ = 1;
    direction_down_ = false;
    start_window();
  }

  void start_window() {
    window_time_ = 0;
    window_loops_ = 0;
  }

  // Doubles the count towards the maximum, or halves it (the threads may be contended); the
  // direction alternates after a lost trial, and turns where a side is exhausted.
  int next_candidate() {
    const int down = std::max(1, incumbent_ / 2);
    const int up = std::min(max_, incumbent_ * 2);
    if (down == incumbent_) direction_down_ = false;
    if (up == incumbent_) direction_down_ = true;
    return direction_down_ ? down : up;
  }

  void win() {
    incumbent_ = candidate_;
    incumbent_time_ = window_time_;
    trying_ = false;
    backoff_ = kFirstBackoff;
    until_trial_ = backoff_;
    start_window();
  }

  void lose() {
    trying_ = false;
    backoff_ = std::min(kMaxBackoff, 2 * backoff_);
    until_trial_ = backoff_;
    direction_down_ = !direction_down_;  // the other side next time, if there is one
    start_window();
  }

  int max_ = 0;
  int incumbent_ = 1;
  int candidate_ = 1;
  bool trying_ = false;
  bool direction_down_ = true;
  double incumbent_time_ = 0;  // the incumbent's last whole window
  double window_time_ = 0;
  int window_loops_ = 0;
  int backoff_ = kFirstBackoff;
  int until_trial_ = kFirstBackoff;
};

}  // namespace sphmix::detail
