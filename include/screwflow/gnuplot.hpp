#pragma once
// Drawing a plot with gnuplot (Debian gnuplot-nox) so that nothing half-written is left: the
// script writes to a temporary file beside the target, which is renamed over it once gnuplot
// succeeded (and removed on failure or on SIGINT/SIGTERM, see interrupt.hpp).

#include <functional>
#include <string>

namespace screwflow {

// Runs gnuplot (the executable named by SCREWFLOW_GNUPLOT, else "gnuplot" on PATH) on
// script_for(tmp), a self-contained script that must write its image to tmp, then renames tmp over
// path. Throws std::runtime_error naming path, with gnuplot's exit status and message, if gnuplot
// fails or writes nothing.
void draw_with_gnuplot(const std::string& path,
                       const std::function<std::string(const std::string& tmp_path)>& script_for);

}  // namespace screwflow
