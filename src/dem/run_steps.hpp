#pragma once
// The steps of run_dem() (dem.hpp): the phase schedule (run.cpp), the checkpoint of a run and its
// resume (run_checkpoint.cpp), and the output directory and frames (run_output.cpp).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "screwflow/dem/contact.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/dem/fill.hpp"
#include "screwflow/dem/measure.hpp"
#include "system.hpp"
#include "vtk.hpp"

namespace screwflow::dem::run_detail {

// One phase of the run: steps [begin, end) of the global step index k (steps done so far).
struct Phase {
  const char* name = "";
  long long begin = 0, end = 0;
  bool growing = false;   // radius scale s0 -> 1 linearly over the phase, no gravity
  bool rotating = false;  // the screw turns at omega
  bool sampling = false;  // a measurement sample every Schedule::sample_every steps
};

struct Schedule {
  long long grow = 0, settle = 0, startup = 0, average = 0;
  long long steps_per_turn = 0;
  long long sample_every = 1;
  long long samples = 0;
  int blocks = 1;
  long long total() const { return grow + settle + startup + average; }
  long long rotation_start() const { return grow + settle; }
  long long average_start() const { return grow + settle + startup; }
  // grow, settle, startup, average, in order; together they cover [0, total()).
  std::array<Phase, 4> phases() const {
    return {Phase{"grow", 0, grow, true, false, false},
            Phase{"settle", grow, rotation_start(), false, false, false},
            Phase{"startup", rotation_start(), average_start(), false, true, false},
            Phase{"average", average_start(), total(), false, true, true}};
  }
  const char* phase(long long k) const {
    if (k < grow) return "grow";
    if (k < rotation_start()) return "settle";
    if (k < average_start()) return "startup";
    return "average";
  }
};

// What checkpoint.bin holds before the system's state and the measurement's accumulators.
struct CheckpointHeader {
  std::uint64_t hash = 0;
  std::int64_t step = 0;
  std::int32_t threads = 0;
  double wall_seconds = 0;
  std::int64_t samples_taken = 0;
};

// Writes the checkpoint file (framed and checked by checkpoint.hpp) atomically: the header, the
// system's state, then the measurement's accumulators.
// The particle system's configuration for a case: its walls, the contact laws of its particles and
// walls (friction from the case), time step dt, screw speed omega, skin 0.25 d_p, threads.
SystemConfig system_config(const CaseSpec& c, const ContactParameters& k, const WallGeometry& w,
                           const FillPlan& plan, double omega, double dt, int threads);

void save_run_checkpoint(const std::string& path, const CheckpointHeader& h, const System& s,
                         const Measurement& m);

// A checkpoint read and checked in full (framing, CRC-32, case hash, header, thread count) before
// anything is built; the reader stands after the header.
struct Resume {
  std::vector<unsigned char> payload;
  std::optional<ByteReader> reader;  // reads payload
  CheckpointHeader header;
};

// Opens resume_from (a checkpoint file, or a run directory holding checkpoint.bin) into r. Throws
// InputError for a bad file, another case, an inconsistent header, or requested_threads (> 0)
// other than the checkpoint's.
void open_resume(Resume& r, const std::string& resume_from, std::uint64_t case_hash,
                 const Schedule& sch, int requested_threads, std::size_t max_bytes);

// Restores the system and the measurement from the rest of the checkpoint (after prepare()).
void restore_run_state(Resume& r, System& s, Measurement& m);

// Makes the output directory writable and removes an earlier summary.json (the completion marker,
// written last by write_dem_outputs: one of an earlier run must not outlive the start of this one).
void prepare_output_dir(const std::string& dir);

// The VTK and LAMMPS frames asked for in o (nothing when no output directory or no frames), with
// the first frame written at step 0 of a fresh run.
std::optional<FrameWriter> open_frames(const RunOptions& o, const Geometry& g,
                                       const WallGeometry& w, double dt, double omega,
                                       long long first_step, const System& s);

}  // namespace screwflow::dem::run_detail
