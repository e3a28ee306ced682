// mmca: the command-line driver (driver.hpp); SIGINT/SIGTERM handled from the start.
#include "mmca/tools/driver.hpp"
#include "mmca/tools/signals.hpp"

int main(int argc, char** argv) {
  mmca::tools::install_signal_handlers();
  return mmca::tools::run_driver(argc, argv);
}
