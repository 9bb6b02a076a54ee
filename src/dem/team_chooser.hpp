#pragma once
// Whether a step of the particle system runs its parts on the thread team or all on the calling
// thread (System::step; either way the results are the same to the bit). On a machine where
// another process keeps a core busy, a team of two waits at every barrier for a partner the
// scheduler has set aside for a time slice (milliseconds), so that the team can be slower than
// one thread; the chooser measures it instead of guessing: every kCycle steps it times kProbe
// steps on one thread and kProbe on the team and runs the rest of the cycle the way with the
// lower median step time (wall clock; a median, so that a list rebuild among the probes does not
// decide). Ties go to the team.

#include <algorithm>
#include <array>

namespace screwflow::dem {

class TeamChooser {
 public:
  static constexpr int kProbe = 8, kCycle = 512;

  // The next step on one thread (true) or on the team.
  bool solo_next() const { return pos_ < 2 * kProbe ? pos_ < kProbe : solo_; }
  // The wall time of the step just run (s), the way solo_next() said.
  void done(double seconds) {
    if (pos_ < 2 * kProbe) time_[static_cast<std::size_t>(pos_)] = seconds;
    ++pos_;
    if (pos_ == 2 * kProbe) {
      solo_ = median(0) < median(kProbe);
      ++decisions_;
      solo_decisions_ += solo_ ? 1 : 0;
    }
    if (pos_ == kCycle) pos_ = 0;
  }
  // Cycles decided so far, and how many of them went to one thread.
  long long decisions() const { return decisions_; }
  long long solo_decisions() const { return solo_decisions_; }

 private:
  double median(int from) const {
    std::array<double, kProbe> t{};
    std::copy(time_.begin() + from, time_.begin() + from + kProbe, t.begin());
    std::nth_element(t.begin(), t.begin() + kProbe / 2, t.end());
    return t[kProbe / 2];
  }

  int pos_ = 0;
  bool solo_ = false;
  std::array<double, 2 * kProbe> time_{};
  long long decisions_ = 0, solo_decisions_ = 0;
};

}  // namespace screwflow::dem
