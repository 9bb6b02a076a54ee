// The checkpoint of a run_dem() run and its resume (run_steps.hpp): the payload of checkpoint.bin is
// the run's header, the system's state (System::save) and the measurement's accumulators, framed and
// checked by the one checkpoint codec (checkpoint.hpp).

#include <filesystem>
#include <string>

#include "run_steps.hpp"
#include "screwflow/case/case_io.hpp"

namespace screwflow::dem::run_detail {

void save_run_checkpoint(const std::string& path, const CheckpointHeader& h, const System& s,
                         const Measurement& m) {
  const std::vector<double> measured = m.state();
  write_checkpoint_file(path, [&](ByteWriter& out) {
    out.put(h.hash);
    out.put(h.step);
    out.put(h.threads);
    out.put(h.wall_seconds);
    out.put(h.samples_taken);
    s.save(out);
    out.put_vec(measured);
  });
}

void open_resume(Resume& r, const std::string& resume_from, std::uint64_t case_hash,
                 const Schedule& sch, int requested_threads, std::size_t max_bytes) {
  std::string path = resume_from;
  if (std::filesystem::is_directory(path)) path += "/checkpoint.bin";
  r.payload = read_checkpoint_file(path, max_bytes);
  r.reader.emplace(r.payload.data(), r.payload.size(), path);
  ByteReader& ck = *r.reader;
  CheckpointHeader& h = r.header;
  ck.get(h.hash);
  if (h.hash != case_hash)
    throw InputError(path, "", "", "checkpoint belongs to another case (the case hash differs)");
  ck.get(h.step);
  ck.get(h.threads);
  ck.get(h.wall_seconds);
  ck.get(h.samples_taken);
  if (h.step < 0 || h.step > sch.total() || h.threads < 1 || h.threads > kMaxThreads ||
      h.samples_taken < 0 || h.samples_taken > sch.samples)
    ck.fail("is inconsistent (header)");
  // The pair forces are summed in one contiguous chunk of particles per thread, so another thread
  // count adds them in another order: the trajectory would not be bit-identical.
  if (requested_threads > 0 && requested_threads != h.threads)
    throw InputError(path, "threads", std::to_string(requested_threads),
                     "differs from the " + std::to_string(h.threads) +
                         " thread(s) this run was started with; another count sums the forces "
                         "in another order and would not continue the same trajectory (resume "
                         "with --threads " +
                         std::to_string(h.threads) + ")");
}

void restore_run_state(Resume& r, System& s, Measurement& m) {
  ByteReader& ck = *r.reader;
  s.restore(ck);
  std::vector<double> ms;
  ck.get_vec(ms, m.state().size(), "measurement");
  ck.expect_end();
  m.restore(ms);
}

}  // namespace screwflow::dem::run_detail
