#pragma once
// Whether a step of the particle system runs its parts on the thread team or all on the calling
// thread (System::step; either way the results are the same to the bit). On a machine where
// another process keeps a core busy, a team of two waits at every barrier for a partner the
// scheduler has set aside for a time slice (milliseconds), so that the team can be slower than
// one thread; the chooser measures it instead of guessing. A probe runs blocks of steps one
// thread and team alternating (so that both see the same load), each block long enough in wall
// time to span a few of the scheduler's time slices; each way's time per step is its counted
// time over its counted steps (the throughput a run sees; not counted: the first step of a block,
// in which a worker that slept through the steps before wakes, and steps that rebuilt the
// neighbour list). Then the chosen way runs for kRunFactor times the probe's wall time (at least
// kMinRun steps), and the next probe starts.
//
// The choice has hysteresis: the team gives way to one thread when one thread's time per step is
// below kToSolo times the team's (the team at most some 5 % slower than one thread), and one
// thread to the team when the team's is below kToTeam times one thread's, so that ways about equal
// do not flip on noise (on an idle machine the team takes 0.55 - 0.85 times one thread's time).

namespace screwflow::dem {

class TeamChooser {
 public:
  // A probe block: at least kBlock counted steps and kBlockSeconds of counted time, at most
  // kMaxBlock steps; kBlocks blocks, one thread first.
  static constexpr int kBlock = 3, kMaxBlock = 16, kBlocks = 8, kMinRun = 256;
  static constexpr double kBlockSeconds = 4e-3, kRunFactor = 12;
  static constexpr double kToSolo = 0.95, kToTeam = 0.9;
  static_assert(kBlocks % 2 == 0, "the blocks alternate: as many of each kind");

  // The next step on one thread (true) or on the team.
  bool solo_next() const { return probing_ ? block_ % 2 == 0 : solo_; }
  // The wall time of the step just run (s), the way solo_next() said; counted false for a step
  // that is no sample of its way (it rebuilt the neighbour list).
  void done(double seconds, bool counted = true) {
    elapsed_ += seconds;
    if (!probing_) {
      if (++run_steps_ >= kMinRun && elapsed_ >= run_seconds_) start_probe();
      return;
    }
    const int way = block_ % 2 == 0 ? 1 : 0;  // 1: one thread
    if (block_step_ > 0 && counted) {
      time_[way] += seconds;
      ++steps_[way];
      block_time_ += seconds;
      ++block_counted_;
    }
    ++block_step_;
    if ((block_counted_ >= kBlock && block_time_ >= kBlockSeconds) || block_step_ >= kMaxBlock) {
      ++block_;
      block_step_ = block_counted_ = 0;
      block_time_ = 0;
      if (block_ == kBlocks) decide();
    }
  }
  // Whether a probe is under way.
  bool probing() const { return probing_; }
  // Probes decided so far, and how many of them chose one thread.
  long long decisions() const { return decisions_; }
  long long solo_decisions() const { return solo_decisions_; }
  // The last probe's time per step, one thread and team (s; 0 before the first decision).
  double solo_step_seconds() const { return last_[1]; }
  double team_step_seconds() const { return last_[0]; }

 private:
  void start_probe() {
    probing_ = true;
    block_ = block_step_ = block_counted_ = 0;
    block_time_ = elapsed_ = 0;
    time_[0] = time_[1] = 0;
    steps_[0] = steps_[1] = 0;
  }
  void decide() {
    probing_ = false;
    run_steps_ = 0;
    run_seconds_ = kRunFactor * elapsed_;
    elapsed_ = 0;
    if (steps_[0] == 0 || steps_[1] == 0) return;  // no sample of one way: keep the choice
    last_[0] = time_[0] / steps_[0];
    last_[1] = time_[1] / steps_[1];
    solo_ = solo_ ? !(last_[0] < kToTeam * last_[1]) : last_[1] < kToSolo * last_[0];
    ++decisions_;
    solo_decisions_ += solo_ ? 1 : 0;
  }

  bool probing_ = true, solo_ = false;
  int block_ = 0, block_step_ = 0, block_counted_ = 0;
  double block_time_ = 0, elapsed_ = 0;
  double time_[2] = {0, 0};  // counted time of this probe: team, one thread
  long long steps_[2] = {0, 0};
  double last_[2] = {0, 0};
  long long run_steps_ = 0;
  double run_seconds_ = 0;
  long long decisions_ = 0, solo_decisions_ = 0;
};

}  // namespace screwflow::dem
