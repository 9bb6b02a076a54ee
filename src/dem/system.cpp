// Particles, neighbour lists, forces and the integrator (see system.hpp).

#include "system.hpp"

#include "checkpoint.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>

namespace screwflow::dem {

namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Spin this long before sleeping: a few times a barrier's usual wait on an idle machine, and
// short against a scheduler's time slice (milliseconds), so that a preempted partner costs a
// waiting thread at most this much of a core.
constexpr auto kSpin = std::chrono::microseconds(40);

// The steady clock in nanoseconds (the phase timers).
inline long long now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Sizes v for m values: an eighth above when it grows, trimmed (trim) when a quarter above. The
// old contents are not kept: the old array is freed before the new one is made, so that the two
// are never held at once (the peak memory of a growing list).
template <class V>
void fit(V& v, std::size_t m, bool trim) {
  if (v.size() >= m && !(trim && v.size() > m + m / 4 + 64)) return;
  V().swap(v);
  V(m + m / 8 + 64).swap(v);
}

// Sizes w for n values a slot of v (the histories beside their partners), contents not kept (the
// old array freed first, as fit()).
template <class V, class W>
void fit_beside(const V& v, W& w, std::size_t n) {
  if (w.size() == n * v.size()) return;
  W().swap(w);
  W(n * v.size()).swap(w);
}

// Grows v by an eighth (at least 64), keeping its contents (reserve first: resize alone may
// double the capacity).
template <class V>
void grow(V& v) {
  const std::size_t n = v.size() + v.size() / 8 + 64;
  v.reserve(n);
  v.resize(n);
}

// Work of a slot against that of a list entry, for the split of the slots among the threads: the
// kick, drift, walls and closing sum of a slot cost about as much as three entries' pair forces
// (one thread at 3k particles: about 0.07 us a slot, 0.024 us an entry).
constexpr long long kSlotWork = 3;

// Bits of x spread to every third bit (x < 2^21).
inline std::uint64_t spread3(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

}  // namespace

// Worker threads 1 .. n-1 (the caller is thread 0). run(f) has every thread call f(tid) and returns
// when all have; barrier() holds each thread until all have reached it. Waits spin for kSpin, then
// sleep on a condition variable.
class System::Team {
 public:
  explicit Team(int n) : n_(n) {
    for (int t = 1; t < n; ++t) workers_.emplace_back([this, t] { loop(t); });
  }
  ~Team() {
    stop_.store(true);
    job_.fetch_add(1);
    wake();
    for (auto& w : workers_) w.join();
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  int size() const { return n_; }

  template <class F>
  void run(F& f) {
    fn_ = [](void* c, int t) { (*static_cast<F*>(c))(t); };
    ctx_ = &f;
    job_.fetch_add(1);
    wake();
    f(0);
    barrier();
  }

  // A signal from one thread to the others: post() advances the count, wait_posted(old) holds
  // until it has moved from old (read before the poster could post).
  unsigned posted() const { return posted_.load(std::memory_order_acquire); }
  void post() {
    posted_.fetch_add(1);
    wake();
  }
  void wait_posted(unsigned old) { wait_change(posted_, old); }

  void barrier() {
    const unsigned g = gen_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == n_ - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      gen_.fetch_add(1);
      wake();
      return;
    }
    wait_change(gen_, g);
  }

 private:
  void loop(int t) {
    unsigned seen = 0;
    for (;;) {
      wait_change(job_, seen);
      seen = job_.load();
      if (stop_.load()) return;
      fn_(ctx_, t);
      barrier();
    }
  }
  void wait_change(const std::atomic<unsigned>& a, unsigned old) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 1;; ++k) {
      if (a.load(std::memory_order_acquire) != old) return;
      cpu_relax();
      if (k % 64 == 0 && std::chrono::steady_clock::now() - t0 > kSpin) break;
    }
    std::unique_lock<std::mutex> lk(m_);
    sleepers_.fetch_add(1);
    while (a.load() == old) cv_.wait(lk);
    sleepers_.fetch_sub(1);
  }
  void wake() {
    if (sleepers_.load() > 0) {
      std::lock_guard<std::mutex> lk(m_);
      cv_.notify_all();
    }
  }

  int n_;
  std::vector<std::thread> workers_;
  std::atomic<unsigned> job_{0}, gen_{0}, posted_{0};
  std::atomic<int> arrived_{0}, sleepers_{0};
  std::atomic<bool> stop_{false};
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::mutex m_;
  std::condition_variable cv_;
};

System::System(const SystemConfig& c) : cfg_(c) {
  threads_ = std::max(1, c.threads);
  if (!(c.dt_s > 0)) throw std::invalid_argument("System: dt must be > 0");
  if (!(c.walls.pitch_m > 0)) throw std::invalid_argument("System: pitch must be > 0");
}

void System::TeamSlot::reset(Team* t) {
  delete team_;
  team_ = t;
}

void System::reserve(int n) {
  if (prepared_) throw std::logic_error("System::reserve after prepare()");
  const std::size_t m = static_cast<std::size_t>(std::max(n, 0));
  for (auto* v : {&pos_, &vel_, &omg_}) v->reserve(3 * m);
  for (auto* v : {&force_, &wall_shear_}) v->reserve(6 * m);
  base_radius_.reserve(m);
  mass_.reserve(m);
  id_.reserve(m);
  slot_.reserve(m);
}

int System::add_particle(double x, double y, double z, double radius_m, double mass_kg) {
  if (prepared_) throw std::logic_error("System::add_particle after prepare()");
  const double p = cfg_.walls.pitch_m;
  z = std::fmod(z, p);
  if (z < 0) z += p;
  pos_.insert(pos_.end(), {x, y, z});
  vel_.insert(vel_.end(), {0.0, 0.0, 0.0});
  omg_.insert(omg_.end(), {0.0, 0.0, 0.0});
  force_.insert(force_.end(), 6, 0.0);
  base_radius_.push_back(radius_m);
  mass_.push_back(mass_kg);
  wall_shear_.insert(wall_shear_.end(), 6, 0.0);
  id_.push_back(n_);
  slot_.push_back(n_);
  return n_++;
}

void System::set_velocity(int i, const double v[3], const double w[3]) {
  const std::size_t s = static_cast<std::size_t>(slot_[i]);
  for (int c = 0; c < 3; ++c) {
    vel_[3 * s + c] = v[c];
    omg_[3 * s + c] = w[c];
  }
}

void System::set_radius_scale(double s) {
  scale_ = s;
}

void System::set_gravity(double gx, double gy, double gz) {
  gravity_[0] = gx;
  gravity_[1] = gy;
  gravity_[2] = gz;
}

double System::screw_angle_rad() const {
  return cfg_.omega_rad_s * cfg_.dt_s * static_cast<double>(rotation_steps_);
}

void System::alloc_thread_arrays() {
  const int T = threads_;
  range_.assign(T + 1, 0);
  for (int t = 0; t <= T; ++t) range_[t] = static_cast<int>(static_cast<long long>(n_) * t / T);
  // New arrays (assign would keep the old ones' capacity).
  std::vector<PageVector<double>>(static_cast<std::size_t>(T)).swap(thread_buf_);
  for (int t = 0; t + 1 < T; ++t)
    thread_buf_[t].assign(6 * static_cast<std::size_t>(n_ - range_[t + 1]), 0.0);
  std::vector<std::vector<unsigned char>>(static_cast<std::size_t>(T)).swap(thread_mark_);
  for (int t = 0; t + 1 < T; ++t) thread_mark_[t].assign(static_cast<std::size_t>(n_), 0);
  std::vector<std::vector<int>>(static_cast<std::size_t>(T)).swap(thread_touched_);
  std::vector<unsigned char>(T == 2 ? static_cast<std::size_t>(n_) : 0, 0).swap(cross_);
  // New arrays (assign would keep the old ones' capacity).
  std::vector<PartList>(static_cast<std::size_t>(T)).swap(part_list_);
  thread_max_.assign(T, 0.0);
  thread_disp_.assign(T, 0.0);
  thread_escaped_.assign(T, 0);
  thread_sec_.assign(T, ThreadSeconds());
  thread_finish_ns_.assign(T, 0);
  thread_wall_rec_.resize(T);
  thread_pair_rec_.resize(T);
  batch_.resize(T);
}

void System::ensure_team() {
  if (threads_ <= 1) {
    team_.reset();
    return;
  }
  if (team_.get() && team_.get()->size() == threads_) return;
  team_.reset();
  team_.reset(new Team(threads_));
}

void System::sync(int T) {
  if (T > 1) team_.get()->barrier();
}

template <class F>
void System::parts(int tid, int T, bool solo, int phase, F&& part) {
  ThreadSeconds& ts = thread_sec_[tid];
  const long long t0 = now_ns();
  if (solo) {
    for (int t = 0; t < T; ++t) part(t);
    ts.work[phase] += 1e-9 * static_cast<double>(now_ns() - t0);
  } else {
    part(tid);
    const long long t1 = now_ns();
    sync(T);
    ts.work[phase] += 1e-9 * static_cast<double>(t1 - t0);
    ts.wait[phase] += 1e-9 * static_cast<double>(now_ns() - t1);
  }
}

void System::reset_phase_seconds() {
  phase_ = PhaseSeconds();
  for (int t = 0; t < threads_; ++t) {
    thread_sec_[t] = ThreadSeconds();
    thread_finish_ns_[t] = 0;
  }
}

void System::prepare() {
  // The per-slot arrays grew by insertion (capacity up to twice the size): trimmed once here.
  for (auto* v : {&pos_, &vel_, &omg_, &force_, &base_radius_, &mass_, &wall_shear_})
    v->shrink_to_fit();
  id_.shrink_to_fit();
  slot_.shrink_to_fit();
  const double p = cfg_.walls.pitch_m;
  double rmax = cfg_.max_radius_m;
  for (double r : base_radius_) rmax = std::max(rmax, r);
  cfg_.max_radius_m = rmax;
  const double cut = 2.0 * rmax + cfg_.skin_m;
  half_box_ = std::max(cfg_.walls.barrel_radius_m, 1e-12);
  nx_ = ny_ = std::max(1, static_cast<int>(std::floor(2.0 * half_box_ / cut)));
  cell_x_ = 2.0 * half_box_ / nx_;
  nz_ = static_cast<int>(std::floor(p / cut));
  if (nz_ < 3)
    throw std::invalid_argument("System: the period p must be at least 3 (2 R_max + skin)");
  cell_z_ = p / nz_;
  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_ * nz_;
  cell_start_.assign(ncell + 1, 0);
  cell_fill_.assign(ncell, 0);
  cell_items_.assign(n_, 0);
  particle_cell_.assign(n_, 0);
  start_.assign(n_ + 1, 0);
  list_end_.assign(n_, 0);
  carry_end_.assign(n_, 0);
  build_pos_.assign(3 * static_cast<std::size_t>(n_), 0.0f);
  alloc_thread_arrays();
  prepared_ = true;
  ensure_team();
  auto f = [&](int tid) { work(tid, threads_, false, true, false, false); };
  if (team_.get())
    team_.get()->run(f);
  else
    f(0);
  balance();
}

// The split of the slots among the threads: contiguous ranges of about equal work, a slot counting
// kSlotWork and each of its list entries one (integers: the split is a function of the list alone,
// the same in every mode and after a checkpoint's restore). A thread's buffer grows (an eighth
// above) when its range starts earlier (its contents are zero between steps).
void System::balance() {
  const int T = threads_;
  range_.assign(T + 1, 0);
  range_[T] = n_;
  const long long total = static_cast<long long>(start_[n_]) + kSlotWork * n_;
  // Buffers are trimmed at a reorder when a quarter above their need (as the list).
  const bool trim = sort_step_ == steps_;
  auto work_before = [&](int i) { return static_cast<long long>(start_[i]) + kSlotWork * i; };
  for (int t = 1; t < T; ++t) {
    const long long target = total * t / T;
    int lo = range_[t - 1], hi = n_;  // the first slot with work_before >= target
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      if (work_before(mid) < target)
        lo = mid + 1;
      else
        hi = mid;
    }
    range_[t] = lo;
    const std::size_t need = 6 * static_cast<std::size_t>(n_ - lo);
    PageVector<double>& buf = thread_buf_[t - 1];
    if (buf.size() < need || (trim && buf.size() > need + need / 4 + 64)) {
      const std::size_t size = need + (buf.size() < need ? need / 8 : 0);
      PageVector<double>().swap(buf);  // zeros either way: the old one freed first
      PageVector<double>(size, 0.0).swap(buf);
    }
  }
  // Two parts: the slots of part 1 that part 0's list holds (the only ones part 0's pairs write,
  // through its buffer, or read).
  if (T == 2 && cross_.size() == static_cast<std::size_t>(n_)) {
    const int b = range_[1];
    std::fill(cross_.begin() + b, cross_.end(), static_cast<unsigned char>(0));
    for (int k = 0, e = start_[b]; k < e; ++k)
      if (nbr_[k] >= b) cross_[static_cast<std::size_t>(nbr_[k])] = 1;
  }
}

void System::build_cells() {
  std::fill(cell_fill_.begin(), cell_fill_.end(), 0);
  for (int i = 0; i < n_; ++i) {
    const double* x = &pos_[3 * static_cast<std::size_t>(i)];
    const int ix =
        std::clamp(static_cast<int>(std::floor((x[0] + half_box_) / cell_x_)), 0, nx_ - 1);
    const int iy =
        std::clamp(static_cast<int>(std::floor((x[1] + half_box_) / cell_x_)), 0, ny_ - 1);
    const int iz = std::clamp(static_cast<int>(std::floor(x[2] / cell_z_)), 0, nz_ - 1);
    const int c = (iz * ny_ + iy) * nx_ + ix;
    particle_cell_[i] = c;
    ++cell_fill_[c];
  }
  cell_start_[0] = 0;
  for (std::size_t c = 0; c < cell_fill_.size(); ++c)
    cell_start_[c + 1] = cell_start_[c] + cell_fill_[c];
  std::fill(cell_fill_.begin(), cell_fill_.end(), 0);
  for (int i = 0; i < n_; ++i) {
    const int c = particle_cell_[i];
    cell_items_[cell_start_[c] + cell_fill_[c]++] = i;
  }
}

// Reorders the slots along the Morton curve of the cells, carrying every per-slot array and the
// list's nonzero histories (into carry_*, by the new slots; the list itself is rebuilt next).
void System::sort_slots() {
  // Cells by the current positions, keys by cell; slots ordered by (key, old slot), so ties keep
  // their order (deterministic). The buffers are members, made here and freed at the end.
  const std::size_t n = static_cast<std::size_t>(n_);
  sort_key_.resize(n);
  sort_order_.resize(n);
  sort_new_.resize(n);
  for (int s = 0; s < n_; ++s) {
    const double* x = &pos_[3 * static_cast<std::size_t>(s)];
    const auto ix = static_cast<std::uint64_t>(
        std::clamp(static_cast<int>(std::floor((x[0] + half_box_) / cell_x_)), 0, nx_ - 1));
    const auto iy = static_cast<std::uint64_t>(
        std::clamp(static_cast<int>(std::floor((x[1] + half_box_) / cell_x_)), 0, ny_ - 1));
    const auto iz = static_cast<std::uint64_t>(
        std::clamp(static_cast<int>(std::floor(x[2] / cell_z_)), 0, nz_ - 1));
    sort_key_[s] = spread3(ix) | spread3(iy) << 1 | spread3(iz) << 2;
    sort_order_[s] = s;
  }
  const std::uint64_t* key = sort_key_.data();
  std::sort(sort_order_.begin(), sort_order_.end(),
            [key](int a, int b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
  const int* order = sort_order_.data();  // new slot -> old slot
  for (int s = 0; s < n_; ++s) sort_new_[order[s]] = s;
  // Gathers component c of every slot through a scratch array: the key array, free once sorted
  // (the value as a double, exact for every type here, held by its bits).
  auto permute = [&](auto& v, int w) {
    using T = std::remove_reference_t<decltype(v[0])>;
    std::uint64_t* tmp = sort_key_.data();
    for (int c = 0; c < w; ++c) {
      for (int s = 0; s < n_; ++s) {
        const double x = static_cast<double>(v[static_cast<std::size_t>(order[s]) * w + c]);
        std::memcpy(&tmp[s], &x, sizeof x);
      }
      for (int s = 0; s < n_; ++s) {
        double x = 0;
        std::memcpy(&x, &tmp[s], sizeof x);
        v[static_cast<std::size_t>(s) * w + c] = static_cast<T>(x);
      }
    }
  };
  permute(pos_, 3);
  permute(vel_, 3);
  permute(omg_, 3);
  permute(force_, 6);
  permute(base_radius_, 1);
  permute(mass_, 1);
  permute(wall_shear_, 6);
  permute(build_pos_, 3);
  permute(id_, 1);
  for (int s = 0; s < n_; ++s) slot_[id_[s]] = s;

  // Histories in contact, by new owner slot (the lower of the two) into the owner's part's carry
  // (build_list); swapping the owner negates. Two passes over the list: counts per owner, then the
  // entries (in list order per owner).
  const int* new_slot = sort_new_.data();
  const int used = start_.empty() ? 0 : start_[n_];
  std::fill(carry_end_.begin(), carry_end_.end(), 0);
  for (int a = 0; a < n_ && used > 0; ++a) {
    for (int k = start_[a]; k < start_[a + 1]; ++k) {
      const double* h = &shear_[3 * static_cast<std::size_t>(k)];
      if (h[0] == 0 && h[1] == 0 && h[2] == 0) continue;
      ++carry_end_[std::min(new_slot[a], new_slot[nbr_[k]])];
    }
  }
  // Each owner's end from its part's first slot; the fill cursor of each owner at its begin
  // (particle_cell_, recomputed by build_cells() after the sort).
  int* fill = particle_cell_.data();
  const int T = static_cast<int>(range_.size()) - 1;
  for (int t = 0; t < T; ++t) {
    int m = 0;
    for (int a = range_[t]; a < range_[t + 1]; ++a) {
      fill[a] = m;
      m += carry_end_[a];
      carry_end_[a] = m;
    }
    fit(part_list_[t].carry_j, static_cast<std::size_t>(m), true);
    fit_beside(part_list_[t].carry_j, part_list_[t].carry_xi, 3);
  }
  for (int a = 0; a < n_ && used > 0; ++a) {
    for (int k = start_[a]; k < start_[a + 1]; ++k) {
      const double* h = &shear_[3 * static_cast<std::size_t>(k)];
      if (h[0] == 0 && h[1] == 0 && h[2] == 0) continue;
      int i = new_slot[a], j = new_slot[nbr_[k]];
      double sg = 1.0;
      if (i > j) {
        std::swap(i, j);
        sg = -1.0;
      }
      PartList& pl = part_list_[static_cast<std::size_t>(
          std::upper_bound(range_.begin(), range_.end(), i) - range_.begin() - 1)];
      const int at = fill[i]++;
      pl.carry_j[static_cast<std::size_t>(at)] = j;
      for (int c = 0; c < 3; ++c) pl.carry_xi[3 * static_cast<std::size_t>(at) + c] = sg * h[c];
    }
  }
  sort_step_ = steps_;
  // The reorder's buffers are freed (16 bytes a particle, made again at the next reorder, every
  // kSortEvery steps or more): the list rebuild that follows, the memory's peak, runs without them.
  PageVector<std::uint64_t>().swap(sort_key_);
  PageVector<int>().swap(sort_order_);
  PageVector<int>().swap(sort_new_);
}

// The list rebuild in three phases (parts(): a barrier after each): (1) part 0 reorders the slots
// along the curve when due (sort_slots(), which carries the histories in contact) and sorts the
// particles into the cells; (2) each part carries its own slots' histories in contact from the old
// list (unless reordered: the old list is read only in this phase) and finds its slots' partners,
// into its own arrays (part_list_); (3) each part writes its entries from its offset (the entries
// of the parts before it) on, sorted by partner, with their carried histories. When the list's
// arrays must grow (or shrink after a reorder), part 0 resizes them between (2) and (3), with one
// more barrier.
void System::build_list(int tid, int T, bool solo) {
  // The list's capacity, read before part 0 may resize it (every thread takes the same barriers).
  const std::size_t cap = nbr_.size();
  parts(tid, T, solo, 1, [&](int part) {
    if (part != 0) return;
    if (sort_step_ < 0 || steps_ - sort_step_ >= kSortEvery) sort_slots();
    build_cells();
  });
  // Read after phase 1 (which sets sort_step_) by every thread alike.
  const bool sort = sort_step_ == steps_;
  const double p = cfg_.walls.pitch_m, halfp = 0.5 * p;
  const double skin = cfg_.skin_m;
  const double* __restrict pos = pos_.data();
  const double* __restrict rad = base_radius_.data();
  const double sc = scale_;
  const int* __restrict cell_start = cell_start_.data();
  const int* __restrict cell_items = cell_items_.data();
  const int* __restrict cell_of = particle_cell_.data();
  const int nx = nx_, ny = ny_, nz = nz_;
  // The partners j > i within reach of slot i, appended to pl.nbr from m on (returns the new m):
  // the 27 cells around i visited in a fixed order; the cells jx0 .. jx1 of a row are contiguous in
  // cell_items_, so a row is one range. The array grows before a slot, by the slot's candidates,
  // so that the loop writes every candidate at m and advances m only for a partner (no branch).
  auto find_partners = [&](int i, PartList& pl, std::size_t m) {
    const double* xi = &pos[3 * static_cast<std::size_t>(i)];
    const double xi0 = xi[0], xi1 = xi[1], xi2 = xi[2];
    const double ri = rad[i] * sc;
    const int c = cell_of[i];
    const int ix = c % nx, iy = (c / nx) % ny, iz = c / (nx * ny);
    const int jx0 = std::max(ix - 1, 0), jx1 = std::min(ix + 1, nx - 1);
    const int jy0 = std::max(iy - 1, 0), jy1 = std::min(iy + 1, ny - 1);
    int lo[9], hi[9], rows = 0;
    std::size_t candidates = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      const int jz = (iz + dz + nz) % nz;
      for (int jy = jy0; jy <= jy1; ++jy) {
        const int row = (jz * ny + jy) * nx;
        lo[rows] = cell_start[row + jx0];
        hi[rows] = cell_start[row + jx1 + 1];
        candidates += static_cast<std::size_t>(hi[rows] - lo[rows]);
        ++rows;
      }
    }
    if (m + candidates > pl.nbr.size()) {
      const std::size_t need = m + candidates;
      pl.nbr.reserve(need + need / 8 + 64);
      pl.nbr.resize(need + need / 8 + 64);
    }
    int* __restrict nb = pl.nbr.data();
    for (int r = 0; r < rows; ++r) {
      for (int q = lo[r]; q < hi[r]; ++q) {
        const int j = cell_items[q];
        const double* xj = &pos[3 * static_cast<std::size_t>(j)];
        const double ddx = xi0 - xj[0], ddy = xi1 - xj[1];
        double ddz = xi2 - xj[2];
        ddz = ddz > halfp ? ddz - p : ddz;
        ddz = ddz < -halfp ? ddz + p : ddz;
        const double reach = ri + rad[j] * sc + skin;
        nb[m] = j;
        m += (j > i) & (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach);
      }
    }
    return m;
  };
  parts(tid, T, solo, 1, [&](int part) {
    PartList& pl = part_list_[static_cast<std::size_t>(part)];
    const int i0 = range_[part], i1 = range_[part + 1];
    if (!sort) {
      // The nonzero histories by owner (no reorder: owners stay).
      std::size_t m = 0;
      for (int a = i0; a < i1; ++a) {
        for (int k = start_[a]; k < start_[a + 1]; ++k) {
          const double* h = &shear_[3 * static_cast<std::size_t>(k)];
          if (h[0] == 0 && h[1] == 0 && h[2] == 0) continue;
          if (m == pl.carry_j.size()) {
            grow(pl.carry_j);
            pl.carry_xi.reserve(3 * pl.carry_j.size());
            pl.carry_xi.resize(3 * pl.carry_j.size());
          }
          pl.carry_j[m] = nbr_[k];
          for (int c = 0; c < 3; ++c) pl.carry_xi[3 * m + c] = h[c];
          ++m;
        }
        carry_end_[a] = static_cast<int>(m);
      }
    }
    std::size_t m = 0;
    for (int i = i0; i < i1; ++i) {
      m = find_partners(i, pl, m);
      list_end_[i] = static_cast<int>(m);
    }
    pl.entries = static_cast<int>(m);
    // After a reorder (past the fill's peak) the partners' array is trimmed when a quarter above.
    if (sort && pl.nbr.size() > m + m / 4 + 64) {
      PageVector<int> t(m + m / 8 + 64);
      std::copy(pl.nbr.begin(), pl.nbr.begin() + static_cast<std::ptrdiff_t>(m), t.begin());
      pl.nbr.swap(t);
    }
  });
  // Capacity: an eighth above the entries (grown when they outgrow it; trimmed at a reorder when
  // it is a quarter above). Every thread reaches the same decision from the same counts.
  std::size_t total = 0;
  for (int t = 0; t < T; ++t) total += static_cast<std::size_t>(part_list_[t].entries);
  if (cap < total || (sort && cap > total + total / 4 + 64)) {
    parts(tid, T, solo, 1, [&](int part) {
      if (part != 0) return;
      fit(nbr_, total, sort);
      fit_beside(nbr_, shear_, 3);
    });
  }
  parts(tid, T, solo, 1, [&](int part) { emit_list(part); });
  if (tid == 0) {
    build_scale_ = scale_;
    ++rebuilds_;
  }
}

// The list entries of part's slots from their offset on, sorted by partner, with their carried
// histories.
void System::emit_list(int part) {
  const PartList& pl = part_list_[static_cast<std::size_t>(part)];
  int base = 0;
  for (int t = 0; t < part; ++t) base += part_list_[static_cast<std::size_t>(t)].entries;
  int* __restrict nbr = nbr_.data();
  double* __restrict shear = shear_.data();
  const int i0 = range_[part], i1 = range_[part + 1];
  if (part == 0) start_[0] = 0;
  int from = 0, carried = 0;  // the part's arrays at slot i
  for (int i = i0; i < i1; ++i) {
    const int s0 = base + from, s1 = base + list_end_[i];
    start_[i + 1] = s1;
    std::copy(pl.nbr.data() + from, pl.nbr.data() + list_end_[i], nbr + s0);
    from = list_end_[i];
    // Sort by partner (insertion sort: lists are short).
    for (int a = s0 + 1; a < s1; ++a) {
      const int v = nbr[a];
      int b = a - 1;
      while (b >= s0 && nbr[b] > v) {
        nbr[b + 1] = nbr[b];
        --b;
      }
      nbr[b + 1] = v;
    }
    std::fill(shear + 3 * static_cast<std::size_t>(s0), shear + 3 * static_cast<std::size_t>(s1),
              0.0);
    // Carried histories of i (a pair in contact is always within reach, so always in the list).
    for (; carried < carry_end_[i]; ++carried) {
      const int j = pl.carry_j[static_cast<std::size_t>(carried)];
      const int* at = std::lower_bound(nbr + s0, nbr + s1, j);
      if (at == nbr + s1 || *at != j) continue;
      double* h = &shear[3 * static_cast<std::size_t>(at - nbr)];
      const double* x = &pl.carry_xi[3 * static_cast<std::size_t>(carried)];
      h[0] = x[0];
      h[1] = x[1];
      h[2] = x[2];
    }
    const std::size_t b = 3 * static_cast<std::size_t>(i);
    build_pos_[b] = static_cast<float>(pos_[b]);
    build_pos_[b + 1] = static_cast<float>(pos_[b + 1]);
    build_pos_[b + 2] = static_cast<float>(pos_[b + 2]);
  }
}

void System::work(int tid, int T, bool kick_drift, bool force_rebuild, bool record, bool solo) {
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point& from) {
    const Clock::time_point now = Clock::now();
    const double s = std::chrono::duration<double>(now - from).count();
    from = now;
    return s;
  };
  Clock::time_point at = tid == 0 ? Clock::now() : Clock::time_point();
  // Two threads on the team: thread 0 posts the end of its pairs (see below); the count before it,
  // read before the first barrier (so before thread 0 can post this step).
  const bool pair_team = !solo && T == 2 && close_overlap_;
  const unsigned posted0 = pair_team && tid == 1 ? team_.get()->posted() : 0u;
  {
    // A worker's wait since its last closing phase: the closing barrier and the dispatch.
    ThreadSeconds& ts = thread_sec_[tid];
    if (tid > 0 && thread_finish_ns_[tid] > 0)
      ts.wait[3] += 1e-9 * static_cast<double>(now_ns() - thread_finish_ns_[tid]);
  }
  parts(tid, T, solo, 0, [&](int part) { kick_drift_part(part, kick_drift); });
  if (tid == 0) phase_.kick_drift += since(at);
  bool rebuild = force_rebuild;
  if (!rebuild) {
    // Every thread reaches the same decision from the same numbers.
    double max2 = 0;
    for (int t = 0; t < T; ++t) max2 = std::max(max2, thread_disp_[t]);
    const double growth = std::max(0.0, scale_ - build_scale_) * cfg_.max_radius_m;
    // Rounding of the single-precision build positions: at most sqrt(3) 2^-24 L, L the largest
    // coordinate.
    const double round = 1.7320508075688772 * 0x1.0p-24 * std::max(half_box_, cfg_.walls.pitch_m);
    rebuild = 2.0 * std::sqrt(max2) + 2.0 * round + 2.0 * growth >= cfg_.skin_m;
  }
  if (rebuild) build_list(tid, T, solo);
  if (tid == 0) phase_.list += since(at);
  // Two threads, no rebuild (cross_ follows the list) and no records (whose order follows the
  // slots): no barrier after the pairs. Thread 0's closing phase needs only its own pairs (part 1
  // writes nothing of part 0's), and thread 1 closes the slots part 0's list does not hold while
  // part 0's pairs may still run, then waits for thread 0's post, adds its buffer and closes the
  // others. The same operations on every slot as with the barrier: the same results.
  const bool overlap = pair_team && !rebuild && !record;
  double post_wait = 0;
  if (overlap) {
    const long long p0 = now_ns();
    pair_forces(tid, record);
    thread_sec_[tid].work[2] += 1e-9 * static_cast<double>(now_ns() - p0);
    if (tid == 0) team_.get()->post();
  } else {
    parts(tid, T, solo, 2, [&](int part) { pair_forces(part, record); });
  }
  if (tid == 0) phase_.pairs += since(at);
  // The closing phase: the team's barrier is the dispatch's own (Team::run).
  const long long f0 = now_ns();
  if (solo) {
    for (int q = 0; q < T; ++q) finish_forces(q, T, kick_drift, record);
  } else if (overlap && tid == 1) {
    finish_forces(tid, T, kick_drift, record, CloseSlots::outer);
    const long long w0 = now_ns();
    team_.get()->wait_posted(posted0);
    post_wait = 1e-9 * static_cast<double>(now_ns() - w0);
    thread_sec_[tid].wait[2] += post_wait;
    finish_forces(tid, T, kick_drift, record, CloseSlots::cross);
  } else {
    finish_forces(tid, T, kick_drift, record);
  }
  thread_finish_ns_[tid] = now_ns();
  thread_sec_[tid].work[3] += 1e-9 * static_cast<double>(thread_finish_ns_[tid] - f0) - post_wait;
  if (tid == 0) {
    phase_.finish += since(at);
    ++phase_.steps;
  }
}

void System::step(bool record) {
  if (!prepared_) throw std::logic_error("System::step before prepare()");
  const long long e0 = now_ns();
  ensure_team();
  if (rotating_) ++rotation_steps_;
  ++steps_;
  // The screw angle of this step's force evaluation counts this step (as before: rotation_steps_
  // is advanced before the forces).
  // The parts on the team or all on this thread (the same results): as chosen by the timings
  // (TeamChooser) unless set_team_mode() fixed it.
  const bool solo = !team_.get() || mode_ == TeamMode::solo ||
                    (mode_ == TeamMode::adaptive && chooser_.solo_next());
  const long long rebuilds = rebuilds_;
  const auto t0 = std::chrono::steady_clock::now();
  const long long s0 = now_ns();
  if (solo) {
    work(0, threads_, true, false, record, true);
  } else {
    auto f = [&](int tid) { work(tid, threads_, true, false, record, false); };
    team_.get()->run(f);
  }
  long long s1 = now_ns();
  ThreadSeconds& ts0 = thread_sec_[0];
  if (!solo) ts0.wait[3] += 1e-9 * static_cast<double>(s1 - thread_finish_ns_[0]);
  if (team_.get() && mode_ == TeamMode::adaptive)
    chooser_.done(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                  rebuilds_ == rebuilds);
  if (rebuilds_ != rebuilds) balance();
  diag_.max_overlap_ratio = 0;
  diag_.escaped = 0;
  for (int t = 0; t < threads_; ++t) {
    diag_.max_overlap_ratio = std::max(diag_.max_overlap_ratio, thread_max_[t]);
    diag_.escaped += thread_escaped_[t];
  }
  if (record) {
    // The other threads' records appended to thread 0's, the pairs' array grown once to a
    // sixteenth above the total (insert alone may double it; the pair records are the largest).
    std::size_t pairs = pair_rec_.size();
    for (int t = 1; t < threads_; ++t) pairs += thread_pair_rec_[t].size();
    if (pairs > pair_rec_.capacity()) pair_rec_.reserve(pairs + pairs / 16);
    for (int t = 1; t < threads_; ++t) {
      wall_rec_.insert(wall_rec_.end(), thread_wall_rec_[t].begin(), thread_wall_rec_[t].end());
      pair_rec_.insert(pair_rec_.end(), thread_pair_rec_[t].begin(), thread_pair_rec_[t].end());
    }
  }
  // Serial: before the phases (to the team's dispatch) and after the closing barrier.
  const long long s2 = now_ns();
  ts0.serial += 1e-9 * static_cast<double>(s2 - s1);
  ts0.serial += 1e-9 * static_cast<double>(s0 - e0);
}

void System::set_threads(int threads) {
  threads_ = std::max(1, threads);
  cfg_.threads = threads_;
  chooser_ = TeamChooser();
  alloc_thread_arrays();
  if (prepared_) balance();
  ensure_team();
}

std::size_t System::memory_bytes() const {
  std::size_t b = 0;
  for (const auto* v : {&pos_, &vel_, &omg_, &force_, &base_radius_, &mass_, &wall_shear_})
    b += v->capacity() * sizeof(double);
  b += shear_.capacity() * sizeof(double);
  for (const auto* v : {&cell_start_, &cell_fill_, &cell_items_, &particle_cell_, &start_,
                        &list_end_, &carry_end_, &id_, &slot_, &range_})
    b += v->capacity() * sizeof(int);
  b += nbr_.capacity() * sizeof(int);
  for (const auto& p : part_list_)
    b += (p.nbr.capacity() + p.carry_j.capacity()) * sizeof(int) +
         p.carry_xi.capacity() * sizeof(double);
  b += build_pos_.capacity() * sizeof(float);
  b += batch_.capacity() * sizeof(PairBatch);
  for (const PairBatch& pb : batch_) b += pb.wall.capacity() * sizeof(WallMargin);
  b += sort_key_.capacity() * sizeof(std::uint64_t) +
       (sort_order_.capacity() + sort_new_.capacity()) * sizeof(int);
  for (const auto& t : thread_buf_) b += t.capacity() * sizeof(double);
  for (const auto& t : thread_mark_) b += t.capacity();
  b += cross_.capacity();
  for (const auto& t : thread_touched_) b += t.capacity() * sizeof(int);
  for (const auto& t : thread_wall_rec_) b += t.capacity() * sizeof(WallRecord);
  for (const auto& t : thread_pair_rec_) b += t.capacity() * sizeof(PairRecord);
  b += wall_rec_.capacity() * sizeof(WallRecord) + pair_rec_.capacity() * sizeof(PairRecord);
  return b;
}

double System::kinetic_energy() const {
  double e = 0;
  for (int i = 0; i < n_; ++i) {
    const double* v = &vel_[3 * static_cast<std::size_t>(i)];
    const double* w = &omg_[3 * static_cast<std::size_t>(i)];
    e += 0.5 * mass_[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
         0.5 / inv_inertia(i) * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  }
  return e;
}

std::uint64_t System::state_hash() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const double* x) {
    unsigned char b[3 * sizeof(double)];
    std::memcpy(b, x, sizeof b);
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
  };
  for (int i = 0; i < n_; ++i) {  // by particle (add_particle order), not by storage slot
    mix(pos(i));
    mix(vel(i));
    mix(omega(i));
  }
  return h;
}

void System::save(ByteWriter& out) const {
  out.put(static_cast<std::int64_t>(n_));
  out.put(scale_);
  out.put(gravity_[0]);
  out.put(gravity_[1]);
  out.put(gravity_[2]);
  out.put(static_cast<std::int32_t>(rotating_));
  out.put(static_cast<std::int64_t>(steps_));
  out.put(static_cast<std::int64_t>(rotation_steps_));
  out.put(static_cast<std::int64_t>(rebuilds_));
  out.put(static_cast<std::int64_t>(sort_step_));
  out.put(build_scale_);
  out.put_vec(id_);
  out.put_vec(pos_);
  out.put_vec(vel_);
  out.put_vec(omg_);
  out.put_vec(force_);
  out.put_vec(base_radius_);
  out.put_vec(mass_);
  out.put_vec(wall_shear_);
  out.put_vec(build_pos_);
  out.put_vec(start_);
  // Only the used part of the list.
  const std::size_t used = static_cast<std::size_t>(start_.empty() ? 0 : start_[n_]);
  out.put_vec(nbr_.data(), used);
  out.put_vec(shear_.data(), 3 * used);
}

void System::restore(ByteReader& in) {
  std::int64_t n = 0;
  in.get(n);
  if (n != n_) in.fail("holds another number of particles");
  std::int32_t rot = 0;
  std::int64_t steps = 0, rsteps = 0, rebuilds = 0, sort_step = 0;
  in.get(scale_);
  in.get(gravity_[0]);
  in.get(gravity_[1]);
  in.get(gravity_[2]);
  in.get(rot);
  in.get(steps);
  in.get(rsteps);
  in.get(rebuilds);
  in.get(sort_step);
  in.get(build_scale_);
  rotating_ = rot != 0;
  steps_ = steps;
  rotation_steps_ = rsteps;
  rebuilds_ = rebuilds;
  sort_step_ = sort_step;
  const std::size_t n3 = 3 * static_cast<std::size_t>(n_), n1 = static_cast<std::size_t>(n_);
  in.get_vec(id_, n1, "particle order");
  std::fill(slot_.begin(), slot_.end(), -1);
  for (std::size_t s = 0; s < n1; ++s) {
    if (id_[s] < 0 || id_[s] >= n_ || slot_[id_[s]] >= 0) in.fail("is inconsistent (order)");
    slot_[id_[s]] = static_cast<int>(s);
  }
  in.get_vec(pos_, n3, "positions");
  in.get_vec(vel_, n3, "velocities");
  in.get_vec(omg_, n3, "angular velocities");
  in.get_vec(force_, 2 * n3, "forces");
  in.get_vec(base_radius_, n1, "radii");
  in.get_vec(mass_, n1, "masses");
  in.get_vec(wall_shear_, 2 * n3, "wall histories");
  in.get_vec(build_pos_, n3, "list positions");
  in.get_vec(start_, n1 + 1, "list offsets");
  std::vector<int> nb;
  std::vector<double> sh;
  in.get_vec(nb);
  in.get_vec(sh);
  if (sh.size() != 3 * nb.size() || start_[0] != 0 ||
      static_cast<std::size_t>(start_[n1]) != nb.size())
    in.fail("is inconsistent (neighbour list)");
  for (std::size_t i = 0; i < n1; ++i) {
    if (start_[i + 1] < start_[i]) in.fail("is inconsistent (neighbour list)");
    if (!(mass_[i] > 0) || !(base_radius_[i] > 0)) in.fail("is inconsistent (mass or radius)");
  }
  for (int j : nb)
    if (j < 0 || j >= n_) in.fail("is inconsistent (neighbour index)");
  const std::size_t cap = std::max(nbr_.size(), nb.size());
  nbr_.assign(cap, 0);
  shear_.assign(3 * cap, 0.0);
  std::copy(nb.begin(), nb.end(), nbr_.begin());
  std::copy(sh.begin(), sh.end(), shear_.begin());
  // The wall margins are stamped with the rotation step, which the restored state may have set
  // back: discarded (wall_margin.hpp; the margins are only a shortcut, results do not change).
  for (PairBatch& pb : batch_) {
    pb.wall_first = -1;
    pb.wall.clear();
  }
  // Cell contents only matter for the next rebuild, which recomputes them. The split follows the
  // list, as after the rebuild that made it.
  balance();
}

}  // namespace screwflow::dem
