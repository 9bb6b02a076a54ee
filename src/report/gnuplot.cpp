#include "screwflow/gnuplot.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "screwflow/interrupt.hpp"

namespace screwflow {

void draw_with_gnuplot(const std::string& path,
                       const std::function<std::string(const std::string& tmp_path)>& script_for) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string tag = std::to_string(::getpid());
  const fs::path tmp =
      dir / ("." + target.filename().string() + ".tmp." + tag + target.extension().string());
  const fs::path err = fs::temp_directory_path() / ("screwflow_gnuplot_" + tag + ".err");
  const std::string tmp_name = tmp.string();
  detail::set_pending_temporary(tmp_name.c_str());
  struct Clear {
    ~Clear() { detail::set_pending_temporary(nullptr); }
  } clear;
  const char* exe = std::getenv("SCREWFLOW_GNUPLOT");
  const std::string cmd = std::string(exe && *exe ? exe : "gnuplot") + " 2>'" + err.string() + "'";
  const std::string script = script_for(tmp_name);
  FILE* pipe = ::popen(cmd.c_str(), "w");
  if (!pipe) throw std::runtime_error("cannot run gnuplot for " + path);
  std::fwrite(script.data(), 1, script.size(), pipe);
  const int rc = ::pclose(pipe);
  std::string msg;
  {
    std::ifstream in(err);
    std::ostringstream ss;
    ss << in.rdbuf();
    msg = ss.str();
  }
  std::error_code ec;
  fs::remove(err, ec);
  if (rc != 0 || !fs::exists(tmp, ec) || fs::file_size(tmp, ec) == 0) {
    fs::remove(tmp, ec);
    if (msg.size() > 400) msg = msg.substr(0, 400) + "...";
    throw std::runtime_error("gnuplot failed to draw " + path + " (exit " + std::to_string(rc) +
                             "; is gnuplot installed? Debian: gnuplot-nox): " + msg);
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
  }
}

}  // namespace screwflow
