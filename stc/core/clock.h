// The clocks of a host's time limits, wall-clock (CLOCK_MONOTONIC) and the calling thread's CPU
// time (CLOCK_THREAD_CPUTIME_ID), and TimeLimit: a limit in either or both, started at a point.
#pragma once
#include <stddef.h>
#include <stdio.h>
#include <time.h>

namespace stc {

inline double wall_seconds() {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// The calling thread's CPU time: a call runs on the caller's thread only, so this counts its
// own work and neither the machine's load nor the host's other threads (process CPU time would
// add those of other contexts woven in parallel).
inline double thread_cpu_seconds() {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// Up to max_seconds of wall-clock time and max_cpu_seconds of the thread's CPU time from its
// start (each 0: none). reached() reads only the clocks of the limits set, so an unset limit
// costs nothing.
class TimeLimit {
 public:
  enum Hit { none = 0, wall = 1, cpu = 2 };
  TimeLimit() = default;
  TimeLimit(double max_seconds, double max_cpu_seconds)
      : max_wall_(max_seconds > 0 ? max_seconds : 0),
        max_cpu_(max_cpu_seconds > 0 ? max_cpu_seconds : 0),
        wall_end_(max_wall_ > 0 ? wall_seconds() + max_wall_ : 0),
        cpu_end_(max_cpu_ > 0 ? thread_cpu_seconds() + max_cpu_ : 0),
        next_cpu_read_(max_cpu_ > 0 ? wall_seconds() + max_cpu_ : 0) {}

  bool set() const { return max_wall_ > 0 || max_cpu_ > 0; }
  double max_seconds() const { return max_wall_; }
  double max_cpu_seconds() const { return max_cpu_; }
  // The limit that has passed (the wall-clock one when both have), or none.
  Hit reached() const {
    if (!set()) return none;
    const double w = wall_seconds();
    if (max_wall_ > 0 && w > wall_end_) return wall;
    if (max_cpu_ > 0 && w >= next_cpu_read_) {
      // Reading the thread's CPU clock is a system call (about 2.5 us here, 50 times the
      // wall clock's vDSO read), and the weave checks every 16 operations; but the thread's
      // CPU time grows no faster than the wall clock, so until the wall clock has moved on by
      // what was left at the last reading the limit cannot have passed.
      const double c = thread_cpu_seconds();
      if (c > cpu_end_) return cpu;
      next_cpu_read_ = w + (cpu_end_ - c);
    }
    return none;
  }
  // What is left of each (0: that limit is not set; a limit passed gives a tiny positive value,
  // so that a bound made from it is still set and ends at once).
  double wall_left() const { return max_wall_ > 0 ? left(wall_end_ - wall_seconds()) : 0; }
  double cpu_left() const { return max_cpu_ > 0 ? left(cpu_end_ - thread_cpu_seconds()) : 0; }
  // "time limit of 2 s" or "CPU time limit of 0.5 s" for the limit h, into buf.
  const char* describe(Hit h, char* buf, size_t n) const {
    snprintf(buf, n, h == cpu ? "CPU time limit of %g s" : "time limit of %g s",
             h == cpu ? max_cpu_ : max_wall_);
    return buf;
  }

 private:
  static double left(double x) { return x > 1e-9 ? x : 1e-9; }
  double max_wall_ = 0, max_cpu_ = 0;
  double wall_end_ = 0, cpu_end_ = 0;
  mutable double next_cpu_read_ = 0;  // wall_seconds() before which the CPU limit cannot pass
};

}  // namespace stc
