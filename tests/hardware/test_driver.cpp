// The driver API: the registry, drivers from shared libraries (a good one, a wrong ABI, not a
// driver at all), the sim driver's life cycle, and a library driver served over the network.
#include <catch2/catch.hpp>

#include "mmca/hardware/client.hpp"
#include "mmca/hardware/drivers.hpp"
#include "mmca/runtime/driver.hpp"
#include "support.hpp"

using namespace mmca;

TEST_CASE("driver: the registry names what it knows", "[driver]") {
  runtime::DriverRegistry r;
  hardware::register_builtin_drivers(r);
  hardware::register_builtin_drivers(r);  // idempotent
  CHECK(r.names() == std::vector<std::string>{"sim"});
  CHECK_THROWS_WITH(r.create("ur5"),
                    Catch::Contains("no driver 'ur5'") && Catch::Contains("registered: sim"));
  CHECK_THROWS_AS(r.add("sim", [] { return std::unique_ptr<runtime::Driver>(); }),
                  std::invalid_argument);
}

TEST_CASE("driver: a library driver loads, a wrong ABI or a non-driver is refused", "[driver]") {
  runtime::DriverRegistry r;
  CHECK(runtime::load_driver_library(MMCA_TEST_DRIVER_OK, r) == "echo");
  auto d = r.create("echo");
  d->configure({});
  CHECK(d->info().interface == "OneJoint");
  d->activate();
  runtime::State cmd(d->info().command), meas(d->info().sensors);
  cmd.at(0, 0) = 0.75;
  cmd.set_updated(0);
  d->write(0.0, cmd);
  CHECK(d->read(0.01, meas));
  CHECK(meas.at(0, 0) == 0.75);
  CHECK_THROWS_WITH(runtime::load_driver_library(MMCA_TEST_DRIVER_OK, r),
                    Catch::Contains("already registered"));

  CHECK_THROWS_WITH(runtime::load_driver_library(MMCA_TEST_DRIVER_BAD_ABI, r),
                    Catch::Contains("ABI version 2, this mmca expects 1"));
  CHECK_FALSE(r.has("echo_bad"));
  CHECK_THROWS_WITH(runtime::load_driver_library("/nonexistent/driver.so", r),
                    Catch::Contains("cannot load driver library"));
  // libc is a shared library but not a driver.
  CHECK_THROWS_WITH(runtime::load_driver_library("libc.so.6", r),
                    Catch::Contains("not an MMCA driver library"));
}

TEST_CASE("driver: a library driver served by the hardware server, rate limit enforced",
          "[driver][net]") {
  const auto dir = hardware::test::scratch("lib_driver_net");
  hardware::test::write_keys(dir);
  runtime::DriverRegistry r;
  runtime::load_driver_library(MMCA_TEST_DRIVER_OK, r);
  auto d = r.create("echo");
  d->configure({});
  hardware::ServerOptions so;
  so.keys = hardware::load_server_keys(dir.string());
  hardware::test::ServerThread server(std::move(d), so);
  hardware::NetOptions o;
  o.connect = server.endpoint();
  o.keys_dir = dir.string();
  o.rate_hz = 1000.0;  // above the driver's 500 Hz
  CHECK_THROWS_WITH(hardware::NetInterface(o), Catch::Contains("rate above"));
  o.rate_hz = 250.0;
  hardware::NetInterface net(o);
  REQUIRE(net.info().name == "OneJoint");
  CHECK(net.driver_name() == "echo");
  runtime::State cmd(net.info().command), meas(net.info().sensors);
  REQUIRE(net.read(0.0, meas));
  CHECK(meas.at(0, 0) == 0.0);
  cmd.at(0, 0) = -1.25;
  cmd.set_updated(0);
  net.write(0.0, cmd);
  REQUIRE(net.read(0.004, meas));  // the command travels with the next cycle
  CHECK(meas.at(0, 0) == -1.25);
}

TEST_CASE("driver: the sim driver holds and restarts on activate", "[driver]") {
  auto d = hardware::test::sim_driver();
  CHECK(d->info().interface == "Puma560_XR4000");
  CHECK(d->info().command.size() == 2);
  d->activate();
  runtime::State meas(d->info().sensors);
  CHECK(d->read(0.01, meas));
  d->hold("test");
  d->hold("test");  // idempotent
  d->activate();
  CHECK(d->read(0.0, meas));  // a fresh plant: its time starts again
  auto bad = runtime::DriverRegistry();
  hardware::register_builtin_drivers(bad);
  auto s = bad.create("sim");
  CHECK_THROWS_AS(s->configure({{"no_such_key", "1"}}), std::invalid_argument);
}
