#pragma once
// The particle system: storage, neighbour lists, forces and the velocity-Verlet integrator.
//
// Storage is by field (structure of arrays, each field contiguous; the three components of a vector
// field are adjacent) and in an internal order, the slots: pos[3s..3s+2], vel, omega (angular
// velocity), force[6s..6s+5] (force, torque). At the first list build and then at the first
// rebuild at least kSortEvery steps after the last sort, the slots are reordered along a Morton
// (Z-order) curve of the cells, so that particles near in space are near in memory. The public
// accessors take the particle's index from add_particle() and never change.
//
// Neighbours: a half list (partner slot > own slot) of the pairs closer than R_i + R_j + skin,
// built from a cell grid over the lab-frame box [-r_b, r_b]^2 x [0, p) (periodic in z), rebuilt
// when particles have moved (or grown) enough that a pair outside the list could touch: 2 max|x -
// x_build| + 2 dR_max >= skin. Each entry carries the pair's tangential history; at a rebuild the
// nonzero histories (pairs in contact) are carried over by pair, negated when a reorder swaps the
// pair's owner (the history of j relative to i is minus that of i relative to j, exactly).
//
// Threads: the slots are split into one contiguous range per thread, a part, of about equal work
// (slots and list entries; set at each list build from the list alone). A part is
// integrated, its lists' pair forces computed, into the force array for the slots of its range
// and into its own buffer for partners in a later range (listed as written), and after a barrier
// the earlier parts' buffers of its listed slots summed in part order, walls and gravity added.
// The same thread count therefore gives bit-identical results, whichever thread computes a part
// (and two threads the same as when each part wrote its buffer and part 0 the force array: the
// sum of two is the same either way round). A step runs its parts either on a team of threads-1
// workers made by the System (std::thread), one dispatch per step with two barriers and the
// closing one (three more on a rebuild, one per phase of the list build, and a fourth when the
// list's arrays change size; with two threads, on a step that neither rebuilds nor records, no
// barrier after the pairs: thread 1 closes the slots part 0's list does not hold first and then
// waits for thread 0's pairs), or all on the calling
// thread, part after part, when timing shows the team to be slower (another process busy on a
// core: TeamChooser). Waiting
// threads spin for some tens of microseconds and then sleep (a condition variable), so that a
// step never burns a core another process needs.
//
// After prepare(), a step that does not rebuild the list allocates nothing. A rebuild allocates when
// the neighbour list, the carried histories or a part's partner array outgrow their capacity (they
// grow to an eighth above their size), when the work split moves a part's range (its thread buffer
// and wall margins follow it), or when the storage is reordered (then the list and the carried
// histories are trimmed if more than a quarter above their size: after the fill's peak; the
// reorder's own buffers, 16 bytes a particle, are made for it and freed after it); a recording
// step allocates when it holds more contacts than any before, and a step whose pairs reach more
// partners past a thread's range than any before grows that thread's list of them.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "page_vector.hpp"
#include "pair_batch.hpp"
#include "screwflow/dem/contact.hpp"
#include "screwflow/dem/measure.hpp"
#include "team_chooser.hpp"
#include "walls.hpp"

namespace screwflow::dem {

class ByteWriter;
class ByteReader;

// How a step with more than one thread runs its parts: on the team or on the calling thread as
// the timings say (adaptive, the default: TeamChooser), always on the team, or always on the
// calling thread (solo). The results are the same to the bit in all three.
enum class TeamMode { adaptive, team, solo };

struct SystemConfig {
  WallGeometry walls;
  bool barrel = true;
  bool shaft = true;
  bool flight = true;
  double omega_rad_s = 0;  // screw speed when rotating
  ContactLaw pair;         // particle-particle
  ContactLaw barrel_law, shaft_law, flight_law;
  double dt_s = 0;
  double skin_m = 0;        // neighbour-list skin
  double max_radius_m = 0;  // largest particle radius at full size (for the cell size)
  int threads = 1;
  // For tests: false runs every slot's wall tests (no wall-margin skip); the results are the same
  // to the bit either way.
  bool wall_margins = true;
};

// A particle-wall contact as seen in the last recorded step.
struct WallRecord {
  int particle = -1;  // index from add_particle()
  int surface = -1;   // Surface as int
  double c[3] = {0, 0, 0};
  double f[3] = {0, 0, 0};
  // Velocity of the particle centre minus that of the wall at the contact point (m/s): the
  // direction the material moves over the wall, which the wall friction opposes.
  double rel_v[3] = {0, 0, 0};
};

// A particle-particle contact of the last recorded step: the force on i from j (N).
struct PairRecord {
  int i = -1, j = -1;  // indices from add_particle()
  double f[3] = {0, 0, 0};
};

// Wall-clock seconds the calling thread (thread 0) spent in each phase of the steps since the last
// reset (with a team, thread 0's share including its waits at the barriers): kick and drift, list
// rebuilds, pair forces, and the closing phase (buffers summed, walls, gravity, second half kick).
struct PhaseSeconds {
  double kick_drift = 0, list = 0, pairs = 0, finish = 0;
  long long steps = 0;
};

// Each thread's own account of the steps since the last reset (a team's threads, or thread 0 alone
// when the parts run on one thread), in wall-clock seconds: the work of each phase (kick and drift,
// list rebuild, pair forces, closing phase) and the waits that followed it (the barrier after the
// phase; after the closing phase, the closing barrier and, for a worker, the wait for the next
// step's dispatch); for thread 0, serial is the time of step() outside the phases (the split of the
// work after a rebuild, the records merged, the chooser).
struct ThreadSeconds {
  double work[4] = {0, 0, 0, 0}, wait[4] = {0, 0, 0, 0};
  double serial = 0;
};

struct StepDiagnostics {
  double max_overlap_ratio =
      0;                  // max overlap / diameter of the smaller body, last force evaluation
  long long escaped = 0;  // centres outside the free space at the last force evaluation
};

class System {
 public:
  // Steps between reorders of the slots along the space-filling curve (at the next list rebuild).
  static constexpr long long kSortEvery = 400;

  explicit System(const SystemConfig& c);
  // Copies copy everything but the worker team: a copy makes its own when it first steps.
  System(const System& o) = default;
  System& operator=(const System& o) = default;

  // Setup (before prepare()). reserve(n) makes room for n particles (optional: without it the
  // arrays grow by insertion, up to twice their size, until prepare() trims them).
  void reserve(int n);
  int add_particle(double x, double y, double z, double radius_m, double mass_kg);
  void set_velocity(int i, const double v[3], const double w[3]);

  // Radii are radius_m * scale; the scale may change between steps (growth while filling).
  void set_radius_scale(double s);
  double radius_scale() const { return scale_; }
  void set_gravity(double gx, double gy, double gz);
  // Rotation on: from the next step the screw angle advances by omega dt per step.
  void set_rotating(bool on) { rotating_ = on; }
  bool rotating() const { return rotating_; }

  // Builds the grid and the neighbour list and evaluates the forces of the initial state.
  void prepare();
  // One velocity-Verlet step. With record, the wall contacts and pair forces of this step's force
  // evaluation are kept for measurement (wall_records(), pair_records()).
  void step(bool record);

  int size() const { return n_; }
  long long steps() const { return steps_; }
  long long rotation_steps() const { return rotation_steps_; }
  double screw_angle_rad() const;
  long long rebuilds() const { return rebuilds_; }
  // Step count at the last reorder of the storage (-1 before prepare()).
  long long last_sort_step() const { return sort_step_; }

  const double* pos(int i) const { return &pos_[3 * static_cast<std::size_t>(slot_[i])]; }
  const double* vel(int i) const { return &vel_[3 * static_cast<std::size_t>(slot_[i])]; }
  const double* omega(int i) const { return &omg_[3 * static_cast<std::size_t>(slot_[i])]; }
  const double* force(int i) const { return &force_[6 * static_cast<std::size_t>(slot_[i])]; }
  double radius(int i) const { return base_radius_[slot_[i]] * scale_; }
  double mass(int i) const { return mass_[slot_[i]]; }
  double inertia(int i) const { return 1.0 / inv_inertia(slot_[i]); }

  // Recorded data (valid after step(true)): every wall contact (particle order of the slots) and
  // every touching pair of this step's force evaluation.
  const std::vector<WallRecord>& wall_records() const { return wall_rec_; }
  const PageVector<PairRecord>& pair_records() const { return pair_rec_; }
  // Entries of the neighbour list (pairs within R_i + R_j + skin at the last build).
  std::size_t list_entries() const {
    return start_.empty() ? 0 : static_cast<std::size_t>(start_[n_]);
  }

  StepDiagnostics diagnostics() const { return diag_; }
  const PhaseSeconds& phase_seconds() const { return phase_; }
  void reset_phase_seconds();
  // Thread t's account (t < threads()) since the last reset_phase_seconds().
  const ThreadSeconds& thread_seconds(int t) const { return thread_sec_[t]; }
  // Part t's slots [part_begin(t), part_begin(t + 1)) (t <= threads(); the split of the last list
  // build) and their list entries.
  int part_begin(int t) const { return range_[static_cast<std::size_t>(t)]; }
  int part_entries(int t) const { return start_[part_begin(t + 1)] - start_[part_begin(t)]; }
  // Changes the thread count (results are then those of the new count). Allocates.
  void set_threads(int threads);
  int threads() const { return threads_; }
  void set_team_mode(TeamMode m) { mode_ = m; }
  // Two threads on the team: whether thread 1 closes the slots part 0's list does not hold while
  // part 0's pairs run (true, the default) or after a barrier (false, for tests and benchmarks;
  // the results are the same to the bit either way).
  void set_close_overlap(bool on) { close_overlap_ = on; }
  TeamMode team_mode() const { return mode_; }
  // The adaptive mode's choices so far (probe cycles, and those that went to one thread).
  const TeamChooser& team_chooser() const { return chooser_; }
  // Bytes held by the particle, list and thread arrays (capacity, not size).
  std::size_t memory_bytes() const;
  // Kinetic energy (translation + rotation), J.
  double kinetic_energy() const;

  // Checkpoint: the full dynamic state as bytes, and back (dem/checkpoint.hpp). restore() needs a
  // System made with the same config and particles added in the same way (sizes and indices are
  // checked; a mismatch throws InputError naming the checkpoint).
  void save(ByteWriter& out) const;
  // FNV-1a over the bits of every position, velocity and angular velocity, by particle: equal
  // hashes mean bit-identical states (for benchmarks and tests that check a change alters nothing).
  std::uint64_t state_hash() const;
  void restore(ByteReader& in);

 private:
  class Team;
  // One step's work for thread tid of T (all threads run it; barriers inside).
  void work(int tid, int T, bool kick_drift, bool force_rebuild, bool record, bool solo);
  // Runs part(t) for the parts of one phase: on the team, part tid and then a barrier; solo (one
  // thread for all T parts), parts 0 .. T-1 in order. A part reads only what earlier phases wrote
  // and writes only its own data, so both give the same results.
  template <class F>
  void parts(int tid, int T, bool solo, int phase, F&& part);
  void kick_drift_part(int part, bool kick_drift);
  void sort_slots();
  void balance();
  void build_cells();
  void build_list(int tid, int T, bool solo);
  void emit_list(int part);
  void pair_forces(int tid, bool record);
  template <bool Record, bool Friction>
  void pair_forces_impl(int tid);
  void add_thread_buffers(int tid, int T);
  enum class CloseSlots { all, outer, cross };
  void finish_forces(int tid, int T, bool kick, bool record, CloseSlots which = CloseSlots::all);
  void sync(int T);
  void ensure_team();
  void alloc_thread_arrays();

  SystemConfig cfg_;
  int n_ = 0;
  int threads_ = 1;
  TeamMode mode_ = TeamMode::adaptive;
  bool close_overlap_ = true;
  TeamChooser chooser_;
  double scale_ = 1.0;
  double gravity_[3] = {0, 0, 0};
  bool rotating_ = false;
  bool prepared_ = false;
  long long steps_ = 0;
  long long rotation_steps_ = 0;
  long long rebuilds_ = 0;

  // Per slot.
  std::vector<double> pos_, vel_, omg_, force_;
  std::vector<double> base_radius_, mass_;
  // 1 / m and 1 / I of slot s, I = 0.4 m R^2 (solid sphere), computed where needed.
  double inv_mass(int s) const { return 1.0 / mass_[s]; }
  double inv_inertia(int s) const {
    return 1.0 / (0.4 * mass_[s] * base_radius_[s] * base_radius_[s]);
  }
  std::vector<double> wall_shear_;  // 6 per slot: cylinder (barrel or shaft), flight
  // Positions at the last list build, in single precision: the rebuild test allows for their
  // rounding (at most 2^-24 |x| a component).
  std::vector<float> build_pos_;
  std::vector<int> id_;       // slot -> index from add_particle()
  std::vector<int> slot_;     // index -> slot
  long long sort_step_ = -1;  // steps_ at the last reorder (-1: never)
  // Reorder buffers (sort_slots): Morton key of each slot (then the scratch of the permutation),
  // the new order (new slot -> old) and its inverse; empty between reorders.
  PageVector<std::uint64_t> sort_key_;
  PageVector<int> sort_order_, sort_new_;

  // Cells.
  int nx_ = 1, ny_ = 1, nz_ = 1;
  double cell_x_ = 1, cell_z_ = 1, half_box_ = 1;
  std::vector<int> cell_start_, cell_fill_, cell_items_, particle_cell_;

  // Neighbour list (CSR over slots) with its tangential histories.
  std::vector<int> start_;
  PageVector<int> nbr_;
  PageVector<double> shear_;
  // A rebuild's per-part data: the new entries' partners (list_end_: each slot's end in them) and
  // the carried nonzero histories (carry_end_: each slot's end in them), both counted from the
  // part's first slot; the part's entry count.
  struct alignas(64) PartList {
    PageVector<int> nbr, carry_j;
    PageVector<double> carry_xi;
    int entries = 0;
  };
  std::vector<PartList> part_list_;
  std::vector<int> list_end_, carry_end_;
  double build_scale_ = 1.0;

  // One value per thread, each on its own cache line (no false sharing between the threads).
  template <class V>
  class PerThread {
   public:
    void assign(int n, V x) { v_.assign(static_cast<std::size_t>(n), Slot{x}); }
    V& operator[](int t) { return v_[static_cast<std::size_t>(t)].x; }
    const V& operator[](int t) const { return v_[static_cast<std::size_t>(t)].x; }

   private:
    struct alignas(64) Slot {
      V x;
    };
    std::vector<Slot> v_;
  };
  // Threads: slot range of each thread (balanced by work at each list build: balance()), buffers
  // (thread t < T - 1: 6 per slot from the first slot past its range, for its partners there),
  // with the slots of its buffer this step's pairs wrote (marked, and listed in the order first
  // written; the marks cleared at the thread's next pair phase).
  std::vector<int> range_;  // T + 1 boundaries
  std::vector<PageVector<double>> thread_buf_;
  std::vector<std::vector<unsigned char>> thread_mark_;
  std::vector<std::vector<int>> thread_touched_;
  // Two threads: 1 for a slot of part 1 that part 0's list holds (set with the split, balance());
  // the others' closing phase needs nothing of part 0's pairs, so it does not wait for them.
  std::vector<unsigned char> cross_;
  PerThread<double> thread_max_, thread_disp_;
  PerThread<long long> thread_escaped_;
  PerThread<ThreadSeconds> thread_sec_;
  // Each thread's clock at the end of its last closing phase (0: none since the reset), ns.
  PerThread<long long> thread_finish_ns_;
  // Each thread's batch of touching pairs for the contact kernel.
  std::vector<PairBatch> batch_;
  std::vector<std::vector<WallRecord>> thread_wall_rec_;
  std::vector<PageVector<PairRecord>> thread_pair_rec_;
  std::vector<WallRecord> wall_rec_;
  PageVector<PairRecord> pair_rec_;
  // The worker team, owned. Copying a slot gives an empty one, so the System's own copies need no
  // member list.
  class TeamSlot {
   public:
    TeamSlot() = default;
    TeamSlot(const TeamSlot&) {}
    TeamSlot& operator=(const TeamSlot&) {
      reset();
      return *this;
    }
    ~TeamSlot() { reset(); }
    Team* get() const { return team_; }
    void reset(Team* t = nullptr);

   private:
    Team* team_ = nullptr;
  };
  TeamSlot team_;
  StepDiagnostics diag_;
  PhaseSeconds phase_;
};

}  // namespace screwflow::dem
