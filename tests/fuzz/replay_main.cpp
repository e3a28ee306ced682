// Replays the committed corpus and a few thousand seeded mutations of the examples through the
// fuzz target, under ASan/UBSan (this executable is built with -fsanitize=address,undefined
// -fno-sanitize-recover=all from the dsl, compiler and ir sources). A per-input watchdog turns a
// hang into a failure that names the input.
//
//   fuzz_replay [--mutations N] [--seed S] [--timeout-ms T] [--save-failures DIR] PATH...
// PATHs are files or directories (every regular file inside, recursively). Mutations are drawn
// from the files named as seeds: byte flips, insertions (random bytes or language tokens),
// deletions and token splices (a token-aligned slice of one seed pasted into another).
#include <unistd.h>

#include <sys/time.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>  // kill, SIGINT (POSIX, through glibc's signal.h)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_target.hpp"

namespace fs = std::filesystem;

namespace {

constexpr std::uintmax_t kMaxSeedBytes = 256 * 1024;  // larger files are no use as seeds

std::string g_current;      // the input being run (what the watchdog reports)
std::string g_failure_dir;  // where a hanging input is saved, if set

void on_alarm(int) {
  // Only async-signal-safe calls here.
  const char msg[] = "fuzz_replay: TIMEOUT on input ";
  (void)!write(2, msg, sizeof msg - 1);
  (void)!write(2, g_current.data(), g_current.size());
  (void)!write(2, "\n", 1);
  _exit(3);
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* const kTokens[] = {"BEGIN",
                               "END",
                               "NAME",
                               "TYPE",
                               "TRANSITION",
                               "INTERFACE",
                               "INITNODE",
                               "IMPORT",
                               "PRIMITIVE",
                               "PARAM",
                               "VAR",
                               "INPUT",
                               "FLOW",
                               "INVARIANT",
                               "EVENT",
                               "WHEN",
                               "ENTRY",
                               "CHANNEL",
                               "RATE",
                               "VERIFY",
                               "INIT",
                               "HORIZON",
                               "SAFE",
                               "REACH",
                               "WITHIN",
                               "SWEEP",
                               "STEPS",
                               "IN",
                               "AND",
                               "OR",
                               "NOT",
                               "TRUE",
                               "FALSE",
                               "SYMBOL",
                               "INT",
                               "BOOL",
                               "FAULT",
                               "End",
                               "pi",
                               "=",
                               ";",
                               ":",
                               ",",
                               ".",
                               "'",
                               "[",
                               "]",
                               "(",
                               ")",
                               "+",
                               "-",
                               "*",
                               "/",
                               "^",
                               "<",
                               "<=",
                               ">",
                               ">=",
                               "==",
                               "!=",
                               "%",
                               "\"",
                               "\\",
                               "\r\n",
                               "\r",
                               "\n",
                               "\t",
                               " ",
                               "0",
                               "1",
                               "1e",
                               "1e-3",
                               "2.5E+2",
                               "1e999",
                               "90 deg",
                               "1/s",
                               "rad/s",
                               "m/s",
                               "kg*m^2",
                               "m^-2",
                               "abs(",
                               "atan2(",
                               "min(",
                               "sqrt(",
                               "Grasp",
                               "Approach",
                               "Pull",
                               "Door_Handle",
                               "Visual_Servo",
                               "Follow_Arc",
                               "Grasp_Object",
                               "Puma560_XR4000",
                               "\"../x.mmca\"",
                               "\xC3\xA9",
                               "\xFF",
                               ""};  // "" stands for a NUL byte

// Token boundaries of a seed: positions where a character class changes.
std::vector<std::size_t> boundaries(const std::string& s) {
  std::vector<std::size_t> b{0};
  auto cls = [](unsigned char c) {
    if (std::isalnum(c) || c == '_') return 0;
    if (std::isspace(c)) return 1;
    return 2 + c;  // each punctuation is its own token
  };
  for (std::size_t i = 1; i < s.size(); ++i)
    if (cls(static_cast<unsigned char>(s[i])) != cls(static_cast<unsigned char>(s[i - 1])) ||
        cls(static_cast<unsigned char>(s[i])) >= 2)
      b.push_back(i);
  b.push_back(s.size());
  return b;
}

std::string mutate(const std::vector<std::string>& seeds, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  std::string s = seeds[pick(seeds.size())];
  const int rounds = 1 + static_cast<int>(pick(6));
  for (int r = 0; r < rounds; ++r) {
    const std::size_t pos = pick(s.size() + 1);
    switch (pick(5)) {
      case 0:  // bit flip
        if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1u << pick(8));
        break;
      case 1: {  // insert random bytes
        std::string ins;
        const std::size_t n = 1 + pick(8);
        for (std::size_t i = 0; i < n; ++i) ins += static_cast<char>(pick(256));
        s.insert(pos, ins);
        break;
      }
      case 2: {  // insert a language token
        const char* t = kTokens[pick(std::size(kTokens))];
        s.insert(pos, t[0] ? std::string(t) : std::string(1, '\0'));
        break;
      }
      case 3:  // delete a range
        if (!s.empty()) {
          const std::size_t at = pick(s.size());
          s.erase(at, 1 + pick(32));
        }
        break;
      case 4: {  // token splice: a token-aligned slice of a seed, pasted at a token boundary
        const std::string& donor = seeds[pick(seeds.size())];
        const auto db = boundaries(donor);
        const auto sb = boundaries(s);
        if (db.size() < 2) break;
        const std::size_t a = pick(db.size() - 1);
        const std::size_t b = std::min(db.size() - 1, a + 1 + pick(12));
        const std::string slice = donor.substr(db[a], db[b] - db[a]);
        const std::size_t at = sb[pick(sb.size())];
        if (pick(2)) {
          const std::size_t len = sb.size() > 1 ? pick(24) : 0;
          s.replace(at, std::min(len, s.size() - at), slice);
        } else {
          s.insert(at, slice);
        }
        break;
      }
    }
    if (s.size() > 200000) s.resize(200000);
  }
  return s;
}

struct ReplayArgs {
  long mutations = 3000;
  unsigned long long seed = 20240601;
  long timeout_ms = 5000;
  std::vector<fs::path> paths;
};

ReplayArgs parse_args(int argc, char** argv) {
  ReplayArgs r;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "fuzz_replay: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--mutations")
      r.mutations = std::stol(value());
    else if (a == "--seed")
      r.seed = std::stoull(value());
    else if (a == "--timeout-ms")
      r.timeout_ms = std::stol(value());
    else if (a == "--save-failures")
      g_failure_dir = value();
    else
      r.paths.emplace_back(a);
  }
  return r;
}

// The files named, and those under the directories named (sorted; seeds over kMaxSeedBytes
// left out); false (said) when a path does not exist.
bool collect_inputs(const std::vector<fs::path>& paths,
                    std::vector<std::pair<std::string, std::string>>& inputs) {
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::recursive_directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files)
        if (fs::file_size(f, ec) <= kMaxSeedBytes) inputs.emplace_back(f.string(), read(f));
    } else if (fs::is_regular_file(p, ec)) {
      inputs.emplace_back(p.string(), read(p));
    } else {
      std::cerr << "fuzz_replay: no such file or directory: " << p << "\n";
      return false;
    }
  }
  return true;
}

// Runs inputs one by one under a SIGALRM timeout, and keeps the slowest.
class Runner {
 public:
  explicit Runner(long timeout_ms) : timeout_ms_(timeout_ms) {
    struct sigaction sa {};
    sa.sa_handler = on_alarm;
    sigaction(SIGALRM, &sa, nullptr);
  }
  void run(const std::string& name, const std::string& bytes) {
    if (!g_failure_dir.empty()) {
      // Saved before running: if the input crashes the process, it is on disk.
      fs::create_directories(g_failure_dir);
      std::ofstream(fs::path(g_failure_dir) / "last_input", std::ios::binary) << bytes;
    }
    arm(name);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      mmca::fuzz::run_one(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::cerr << "fuzz_replay: exception escaped on input " << name << ": " << e.what() << "\n";
      std::exit(4);
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    disarm();
    if (ms > slowest_) {
      slowest_ = ms;
      slowest_name_ = name;
    }
  }
  double slowest() const { return slowest_; }
  const std::string& slowest_name() const { return slowest_name_; }

 private:
  void arm(const std::string& name) {
    g_current = name;
    itimerval t{};
    t.it_value.tv_sec = timeout_ms_ / 1000;
    t.it_value.tv_usec = (timeout_ms_ % 1000) * 1000;
    setitimer(ITIMER_REAL, &t, nullptr);
  }
  static void disarm() {
    itimerval t{};
    setitimer(ITIMER_REAL, &t, nullptr);
  }
  long timeout_ms_;
  double slowest_ = 0.0;
  std::string slowest_name_;
};

}  // namespace

int main(int argc, char** argv) {
  const ReplayArgs args = parse_args(argc, argv);
  std::vector<std::pair<std::string, std::string>> inputs;  // name, bytes
  if (!collect_inputs(args.paths, inputs)) return 2;
  if (inputs.empty()) {
    std::cerr << "fuzz_replay: no inputs\n";
    return 2;
  }
  std::vector<std::string> seeds;
  seeds.reserve(inputs.size());
  for (const auto& in : inputs) seeds.push_back(in.second);

  Runner runner(args.timeout_ms);
  const auto start = std::chrono::steady_clock::now();
  for (const auto& [name, bytes] : inputs) runner.run(name, bytes);
  std::mt19937_64 rng(args.seed);
  for (long k = 0; k < args.mutations; ++k) {
    const std::string m = mutate(seeds, rng);
    runner.run("mutation #" + std::to_string(k) + " (seed " + std::to_string(args.seed) + ")", m);
  }
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "fuzz_replay: " << inputs.size() << " corpus inputs and " << args.mutations
            << " mutations (seed " << args.seed << ") clean in " << total << " s; slowest input "
            << runner.slowest() << " ms (" << runner.slowest_name() << ")\n";
  return 0;
}
