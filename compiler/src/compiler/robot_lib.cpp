// Where the robot library is: found at run time relative to the running executable, so that an
// installed (or relocated) MMCA finds its own share/mmca/lib and no build-tree path is compiled in.
#include <filesystem>
#include <system_error>

#include "mmca/compiler/compiler.hpp"

// The library directory relative to the executable's directory (from GNUInstallDirs: BINDIR to
// DATADIR/mmca/lib); the build tree mirrors the layout (build/bin, build/share/mmca/lib).
#ifndef MMCA_ROBOT_LIB_RELDIR
#define MMCA_ROBOT_LIB_RELDIR "../share/mmca/lib"
#endif

namespace mmca::compiler {

std::string default_robot_lib_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  const fs::path dir = (exe.parent_path() / MMCA_ROBOT_LIB_RELDIR).lexically_normal();
  // Resolve the build tree's link so that diagnostics name the source file the user edits.
  fs::path resolved = fs::weakly_canonical(dir, ec);
  return (ec ? dir : resolved).string();
}

}  // namespace mmca::compiler
