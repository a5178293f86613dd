// End-to-end: rpk scan2d odometry / eval / sweep and rpk eval relations on a synthetic CARMEN log with
// exact ground-truth relations; malformed lines under --on-error stop|skip; usage errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "scan2d/room_raycaster.hpp"
#include "rpk/io/carmen.hpp"
#include "rpk/io/relations.hpp"
#include "testing/shared_data.hpp"

using rpk::test::run_rpk;

namespace {
/// A 40-scan drive in the L-shaped room written as a CARMEN log, plus relations between scans i, i+5.
void write_synthetic_log(const std::filesystem::path& log_path, const std::filesystem::path& rel_path) {
  rpk::io::CarmenLog log;
  std::vector<rpk::SE2> truth;
  rpk::SE2 pose{0, 0, 0}, odom = pose;
  for (int i = 0; i < 40; ++i) {
    const rpk::SE2 step{0.08, 0.0, 0.02};
    pose = pose * step;
    odom = odom * rpk::SE2{0.085, 0.0, 0.028};  // biased wheel odometry
    rpk::test::RenderSettings rs;
    rs.noise_sigma = 0.005;
    rs.seed = std::uint64_t(7 + i);
    const auto scan = rpk::test::render_scan(rpk::test::l_shaped_room(), pose, rs);
    rpk::io::CarmenLaserScan c;
    c.ranges = scan.ranges;
    c.robot_pose = c.laser_pose = odom;
    c.timestamp = c.logger_timestamp = 1000.0 + 0.2 * i;
    log.scans.push_back(c);
    truth.push_back(pose);
  }
  rpk::io::write_carmen_log(log_path, log);
  std::vector<rpk::io::Relation> rels;
  for (int i = 0; i + 5 < 40; i += 3)
    rels.push_back(rpk::io::Relation::from_transform(1000.0 + 0.2 * i, 1000.0 + 0.2 * (i + 5),
                                                     (truth[i].inverse() * truth[i + 5]).to_isometry3d()));
  rpk::io::write_relations(rel_path, rels);
}

std::size_t count_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l[0] != '#') ++n;
  return n;
}
}  // namespace

TEST(CliScan2d, OdometryThenRelationEvalBeatsWheelOdometry) {
  const auto dir = rpk::test::scratch_dir("cli_scan2d");
  const auto log = dir / "room.clf", rel = dir / "room.relations";
  write_synthetic_log(log, rel);
  const auto traj = dir / "traj.txt", odo = dir / "odo.txt";
  auto r = run_rpk({"scan2d", "odometry", log.string(), "--method", "directional+icp", "-o", traj.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scans"], 40);
  EXPECT_EQ(j["fallbacks"], 0);
  EXPECT_EQ(count_lines(traj), 40u);
  ASSERT_EQ(run_rpk({"scan2d", "odometry", log.string(), "--method", "odometry", "-o", odo.string(), "-q"}).exit_code, 0);
  r = run_rpk({"scan2d", "eval", traj.string(), rel.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto e = nlohmann::json::parse(r.out);
  EXPECT_EQ(e["used"], 12);
  EXPECT_LT(e["translation_m"]["mean"].get<double>(), 0.03);
  EXPECT_LT(e["rotation_deg"]["mean"].get<double>(), 0.5);
  r = run_rpk({"eval", "relations", odo.string(), rel.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto eo = nlohmann::json::parse(r.out);
  EXPECT_GT(eo["rotation_deg"]["mean"].get<double>(), 3 * e["rotation_deg"]["mean"].get<double>());
  r = run_rpk({"eval", "relations", traj.string(), rel.string()});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("translation [m]"), std::string::npos);
}

TEST(CliScan2d, MalformedLineStopsWithLineNumberOrIsSkipped) {
  const auto dir = rpk::test::scratch_dir("cli_scan2d_bad");
  const auto log = dir / "room.clf", rel = dir / "room.relations";
  write_synthetic_log(log, rel);
  {
    std::ofstream out(log, std::ios::app);
    out << "FLASER 180 1 2 3\n";  // truncated scan at the end of the file
  }
  const auto lines = count_lines(log) + 3;  // + 3 comment lines in the header
  const auto traj = dir / "traj.txt";
  auto r = run_rpk({"scan2d", "odometry", log.string(), "-o", traj.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("line " + std::to_string(lines)), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(traj));
  r = run_rpk({"scan2d", "odometry", log.string(), "-o", traj.string(), "--on-error", "skip", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["skipped_lines"], 1);
}

TEST(CliScan2d, SweepPrintsThePaperTables) {
  const auto dir = rpk::test::scratch_dir("cli_scan2d_sweep");
  const auto log = dir / "room.clf", rel = dir / "room.relations";
  write_synthetic_log(log, rel);
  const auto r = run_rpk({"scan2d", "sweep", log.string(), rel.string(), "--max-scans", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Table 1"), std::string::npos);
  EXPECT_NE(r.out.find("Table 2"), std::string::npos);
  EXPECT_NE(r.out.find("directional+icp"), std::string::npos);
}

TEST(CliScan2d, UsageAndMissingFiles) {
  const auto dir = rpk::test::scratch_dir("cli_scan2d_usage");
  EXPECT_EQ(run_rpk({"scan2d", "odometry", "x.clf", "-o", "t.txt", "--method", "magic"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"scan2d", "odometry", "x.clf"}).exit_code, 2);
  const auto r = run_rpk({"scan2d", "odometry", (dir / "missing.clf").string(), "-o", (dir / "t.txt").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.clf"), std::string::npos);
}
