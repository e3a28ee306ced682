// The tree's one output writer (see output_file.hpp).
#include "mmca/ir/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace mmca::ir {

namespace {

// Temporary files in flight: fixed slots, so the signal handler needs no allocation or lock.
constexpr std::size_t kSlots = 8;
constexpr std::size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 claimed (path being copied), 2 ready for removal
  char path[kPathMax] = {};
};
std::array<Slot, kSlots> g_slots;

// Registers `path` for removal on a signal; the slot index, or kSlots if none is free (the file
// is then still written, only not removed by a signal) or the path is too long.
std::size_t register_temp(const std::string& path) {
  if (path.size() >= kPathMax) return kSlots;
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(2);
    return i;
  }
  return kSlots;
}
void unregister_temp(std::size_t slot) {
  if (slot < kSlots) g_slots[slot].state.store(0);
}

[[noreturn]] void cannot_write(const std::string& path, const std::string& reason) {
  throw OutputError("cannot write '" + path + "': " + reason);
}

// Writes all of data to fd; false with errno set on failure.
bool write_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

// A character device or FIFO: written in place, opened without creating or truncating it.
void write_in_place(const std::string& path, std::string_view data) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) cannot_write(path, std::strerror(errno));
  const bool ok = write_all(fd, data);
  const int err = errno;
  if (::close(fd) != 0 && ok) cannot_write(path, std::strerror(errno));
  if (!ok) cannot_write(path, std::strerror(err));
}

void write_replacing(const std::string& path, std::string_view data) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    cannot_write(path, fs::exists(dir, ec) ? "'" + dir.string() + "' is not a directory"
                                           : "the directory '" + dir.string() + "' does not exist");
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const std::size_t slot = register_temp(tmp);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    unregister_temp(slot);
    cannot_write(path, std::strerror(err));
  }
  bool ok = write_all(fd, data);
  int err = errno;
  if (::close(fd) != 0 && ok) {
    ok = false;
    err = errno;
  }
  if (ok && ::rename(tmp.c_str(), path.c_str()) != 0) {
    ok = false;
    err = errno;
  }
  if (!ok) ::unlink(tmp.c_str());
  unregister_temp(slot);
  if (!ok) cannot_write(path, std::strerror(err));
}

}  // namespace

void write_output_file(const std::string& path, std::string_view data) {
  if (path.empty()) throw OutputError("cannot write '': the output path is empty");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return write_in_place(path, data);
    if (S_ISDIR(st.st_mode)) cannot_write(path, "it is a directory");
    if (!S_ISREG(st.st_mode))
      cannot_write(path, "it is neither a regular file nor a character device or FIFO");
  }
  write_replacing(path, data);
}

void remove_temp_files_on_signal() noexcept {
  for (auto& s : g_slots)
    if (s.state.load() == 2) ::unlink(s.path);
}

}  // namespace mmca::ir
