#pragma once
// Whether a step of the particle system runs its parts on the thread team or all on the calling
// thread (System::step; either way the results are the same to the bit). On a machine where
// another process keeps a core busy, a team of two waits at every barrier for a partner the
// scheduler has set aside for a time slice (milliseconds), so that the team can be slower than
// one thread; the chooser measures it instead of guessing: every kCycle steps it times some
// steps each way and runs the rest of the cycle the way with the lower median step time (wall
// clock; a median, so that a list rebuild among the probes does not decide). One thread is chosen
// only when clearly faster (by kMargin: a few probes on a loaded machine are noisy, and a wrong
// choice of one thread costs up to half the speed, a wrong choice of the team at most kMargin).

#include <algorithm>
#include <array>

namespace screwflow::dem {

class TeamChooser {
 public:
  // Probe steps: kBlocks blocks of kBlock steps, one thread and team alternating (so that both
  // see the same load), the first step of a block not counted (a worker that slept through the
  // steps before wakes in it); the rest of the kCycle steps run the chosen way.
  static constexpr int kBlock = 4, kBlocks = 4, kCycle = 512;
  static constexpr int kProbeSteps = kBlock * kBlocks;
  static constexpr int kSamples = (kBlock - 1) * kBlocks / 2;  // each way
  static_assert(kBlocks % 2 == 0, "the blocks alternate: as many of each kind");
  static constexpr double kMargin = 0.85;  // one thread if its median < kMargin x the team's

  // The next step on one thread (true) or on the team.
  bool solo_next() const { return pos_ < kProbeSteps ? (pos_ / kBlock) % 2 == 0 : solo_; }
  // The wall time of the step just run (s), the way solo_next() said.
  void done(double seconds) {
    if (pos_ < kProbeSteps && pos_ % kBlock != 0) {
      const bool solo = (pos_ / kBlock) % 2 == 0;
      (solo ? solo_t_ : team_t_)[static_cast<std::size_t>(n_[solo ? 1 : 0]++)] = seconds;
    }
    ++pos_;
    if (pos_ == kProbeSteps) {
      solo_ = median(solo_t_) < kMargin * median(team_t_);
      n_[0] = n_[1] = 0;
      ++decisions_;
      solo_decisions_ += solo_ ? 1 : 0;
    }
    if (pos_ == kCycle) pos_ = 0;
  }
  // Cycles decided so far, and how many of them went to one thread.
  long long decisions() const { return decisions_; }
  long long solo_decisions() const { return solo_decisions_; }

 private:
  static double median(std::array<double, kSamples> t) {
    std::nth_element(t.begin(), t.begin() + kSamples / 2, t.end());
    return t[kSamples / 2];
  }

  int pos_ = 0;
  int n_[2] = {0, 0};  // samples taken: team, solo
  bool solo_ = false;
  std::array<double, kSamples> solo_t_{}, team_t_{};
  long long decisions_ = 0, solo_decisions_ = 0;
};

}  // namespace screwflow::dem
