// The deployment library: what the exported header holds and says of its
// origin, and the replay rows it is checked against (the C side of both is
// compiled and run by CliExportTest).

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "core/controller.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "core/wire.h"
#include "deploy/c_export.h"
#include "deploy/hil_plant.h"

namespace asmc {
namespace {

/// The value of `#define NAME ASMC_R(v)` in `header`, NaN when absent.
double Constant(const std::string& header, const std::string& name) {
  const std::string key = "#define " + name + " ASMC_R(";
  const std::size_t at = header.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(header.c_str() + at + key.size(), nullptr);
}

template <typename L>
void ExpectConstantsOf(const L*) {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  sc.controller.type = L::kNames[0];
  L& law = sc.controller.template law<L>();
  // Values no default has, a factor per channel that keeps every order
  // between a law's parameters: a constant of another channel cannot pass.
  const double factor[2] = {1.0123456789012345, 1.0234567890123456};
  for (const auto& p : L::kParameters)
    for (int i = 0; i < 2; ++i) (law.*p.value)[i] *= factor[i];
  const std::string header = deploy::ControllerHeader(sc, {});
  for (const auto& p : L::kParameters) {
    std::string upper = p.name;
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    for (int i = 0; i < 2; ++i)
      EXPECT_EQ(Constant(header, "ASMC_" + upper + "_" + std::to_string(i)), (law.*p.value)[i])
          << L::kNames[0] << " " << p.name << "[" << i << "]";
  }
}

// Every parameter of every law of the registry is in the header, to the last bit.
TEST(DeployTest, EveryLawParameterIsAConstantThatReadsBackToItsValue) {
  Laws::ForEach([](const auto* tag) { ExpectConstantsOf(tag); });
}

// The surface and the nominal model, to the last bit.
TEST(DeployTest, TheSurfaceAndTheNominalModelAreTheControllers) {
  Scenario sc = PaperScenario(TrajectoryType::kCircle);
  sc.controller.lambda = {1.2345678901234567, 2.3456789012345678};
  sc.simulation.torque_limit = 12.345678901234567;
  const Controller ctl(sc.controller, sc.nominal);
  const std::string header = deploy::ControllerHeader(sc, {});
  EXPECT_EQ(Constant(header, "ASMC_LAMBDA_0"), ctl.model().lambda[0]);
  EXPECT_EQ(Constant(header, "ASMC_LAMBDA_1"), ctl.model().lambda[1]);
  EXPECT_EQ(Constant(header, "ASMC_H11"), ctl.model().nominal.h11);
  EXPECT_EQ(Constant(header, "ASMC_H12"), ctl.model().nominal.h12);
  EXPECT_EQ(Constant(header, "ASMC_D"), ctl.model().d);
  EXPECT_EQ(Constant(header, "ASMC_TORQUE_LIMIT"), sc.simulation.torque_limit);
}

// The header's comment names the gain file's fingerprint and carries the
// conditions and findings as one comment that no text can close early.
TEST(DeployTest, TheHeaderRecordsItsOriginInACommentNoTextCanClose) {
  deploy::ExportSource src;
  src.gains_path = "gains*/.json";
  src.gains_text = "{\"k\": 1}";
  src.scenario = "built-in paper-infinity";
  src.conditions = {{"plant.m", "[4.0,4.0]"}, {"long", std::string(300, 'x')}};
  src.findings = {"first */ line\nsecond"};
  const std::string header = deploy::ControllerHeader(PaperScenario(TrajectoryType::kInfinity), src);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(wire::Fingerprint(src.gains_text)));
  EXPECT_NE(header.find(hex), std::string::npos);
  EXPECT_NE(header.find("plant.m: [4.0,4.0]"), std::string::npos);
  EXPECT_NE(header.find("long: " + std::string(97, 'x') + "...\n"), std::string::npos);
  EXPECT_EQ(header.find(std::string(98, 'x')), std::string::npos);
  // One comment: the first "*/" ends the header's opening comment block.
  const std::size_t close = header.find("*/");
  ASSERT_NE(close, std::string::npos);
  EXPECT_GT(close, header.find("first * / line second"));
  EXPECT_LT(header.find("gains* /.json"), close);
}

/// The replay rows as numbers (the header line dropped).
std::vector<std::vector<double>> Rows(const std::string& csv) {
  std::vector<std::vector<double>> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    out.push_back(row);
  }
  return out;
}

// A row per control step; the torque of row n is the command the
// controller gave at step n, within the limit, though the drive applies it
// d samples later: the rows are the simulator's log shifted back by d.
TEST(DeployTest, ReplayRowsAreTheCommandsOfEachStepWithinTheLimit) {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  sc.simulation.torque_limit = 3.0;
  sc.simulation.delay = 2;
  const double duration = 1.0;
  const auto rows = Rows(deploy::ReplayCsv(sc, duration));
  Scenario run = sc;
  run.simulation.duration = duration;
  std::vector<LogRow> log;
  RunScenario(run, nullptr, 0, &log);
  ASSERT_EQ(rows.size() + 2, log.size());
  bool saturated = false;
  for (std::size_t n = 0; n < rows.size(); ++n) {
    ASSERT_EQ(rows[n].size(), 15U);
    EXPECT_EQ(rows[n][0], log[n][0]);
    EXPECT_EQ(rows[n][1], sc.simulation.control_period);
    EXPECT_EQ(rows[n][13], log[n + 2][8]);
    EXPECT_EQ(rows[n][14], log[n + 2][9]);
    EXPECT_LE(std::fabs(rows[n][13]), 3.0);
    EXPECT_LE(std::fabs(rows[n][14]), 3.0);
    saturated = saturated || std::fabs(rows[n][13]) == 3.0;
  }
  EXPECT_TRUE(saturated) << "the limit never bound: the check above proves nothing";
}

TEST(DeployTest, ADivergingLoopIsRefusedAsBadInput) {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  sc.simulation.divergence_bound = 1e-12;
  try {
    deploy::ReplayCsv(sc, 1.0);
    FAIL() << "a diverging replay run was exported";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("diverges"), std::string::npos) << e.what();
  }
}

// The plant server takes a hello of its own protocol version only: a hello
// of another version is refused in one line that names both, and datagrams
// that are no hello are passed over.
TEST(HilPlantTest, AHelloOfAnotherProtocolVersionIsRefused) {
  for (const std::uint32_t version : {1u, 2u}) {
    int port = 0;
    const int server = deploy::BindLoopback(0, &port);
    const int client = ::socket(AF_INET, SOCK_DGRAM, 0);
    ASSERT_GE(client, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const unsigned char noise[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    ::sendto(client, noise, sizeof noise, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    unsigned char hello[8];
    const std::uint32_t magic = 0x4c48534d;
    std::memcpy(hello, &magic, 4);
    std::memcpy(hello + 4, &version, 4);
    ::sendto(client, hello, sizeof hello, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    sockaddr_in peer{};
    if (version == 1) {
      EXPECT_NO_THROW(deploy::AwaitHello(server, 5.0, &peer));
    } else {
      try {
        deploy::AwaitHello(server, 5.0, &peer);
        ADD_FAILURE() << "a hello of version 2 was taken";
      } catch (const std::invalid_argument& e) {
        EXPECT_STREQ(e.what(), "a controller said hello in protocol version 2; this plant server speaks version 1 "
                               "(docs/deploy.md gives the wire format)");
      }
    }
    ::close(client);
    ::close(server);
  }
}

}  // namespace
}  // namespace asmc
