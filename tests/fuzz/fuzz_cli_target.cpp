// The command line as a fuzz target (run_one of fuzz_target.hpp): the input is argv, one
// argument per line (at most 32), parsed by the real driver with every registered command in
// DriverMode::ParseOnly, so no command runs and nothing is written. A parse either succeeds (0)
// or is refused as a usage error (2); anything else — a crash, an escaping exception, another
// status — is a bug. Help and errors are printed into a discarded buffer.
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "mmca/tools/driver.hpp"

namespace mmca::fuzz {

namespace {
constexpr std::size_t kMaxArgs = 32;

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> args{"mmca"};
  std::istringstream in(text);
  std::string line;
  while (args.size() <= kMaxArgs && std::getline(in, line)) args.push_back(line);
  return args;
}

// Routes std::cout and std::cerr into `sink` while alive.
class Silence {
 public:
  explicit Silence(std::ostream& sink)
      : out_(std::cout.rdbuf(sink.rdbuf())), err_(std::cerr.rdbuf(sink.rdbuf())) {}
  ~Silence() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
  }
  Silence(const Silence&) = delete;
  Silence& operator=(const Silence&) = delete;

 private:
  std::streambuf* out_;
  std::streambuf* err_;
};
}  // namespace

void run_one(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args =
      split_lines(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream discarded;
  int status = 0;
  {
    const Silence quiet(discarded);
    status =
        tools::run_driver(static_cast<int>(args.size()), argv.data(), tools::DriverMode::ParseOnly);
  }
  std::cout.clear();
  if (status != 0 && status != 2) {
    std::cerr << "fuzz_cli: exit status " << status << " for a parse\n";
    __builtin_trap();
  }
}

}  // namespace mmca::fuzz
