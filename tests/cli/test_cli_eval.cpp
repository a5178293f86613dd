// rpk eval ate|rpe end to end: small trajectories written here with known errors, numbers and exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "testing/shared_data.hpp"

using rpk::test::run_rpk;

namespace {
/// Ground truth on a helix and an estimate shifted by (0.3, -0.4, 0): ATE without alignment is exactly
/// 0.5 m for every pose, and 0 after rigid alignment.
std::filesystem::path write_pair(const std::string& name) {
  const auto dir = rpk::test::scratch_dir(name);
  rpk::Trajectory gt, est;
  for (int i = 0; i < 40; ++i) {
    const double s = 0.1 * i;
    rpk::Isometry3d T = rpk::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(std::cos(s), std::sin(s), 0.2 * s);
    T.linear() = Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    gt.push_back({1000.0 + s, T});
    T.translation() += Eigen::Vector3d(0.3, -0.4, 0.0);
    est.push_back({1000.0 + s + 0.005, T});
  }
  rpk::io::write_tum_trajectory(dir / "gt.txt", gt);
  rpk::io::write_tum_trajectory(dir / "est.txt", est);
  rpk::io::write_kitti_trajectory(dir / "gt.kitti", gt);
  rpk::io::write_kitti_trajectory(dir / "est.kitti", est);
  return dir;
}
}  // namespace

TEST(CliEval, AteNumbersAlignmentsAndTable) {
  const auto dir = write_pair("cli_eval_ate");
  const auto gt = (dir / "gt.txt").string(), est = (dir / "est.txt").string();
  auto none = run_rpk({"eval", "ate", gt, est, "--align", "none", "--json"});
  ASSERT_EQ(none.exit_code, 0) << none.err;
  const auto j = nlohmann::json::parse(none.out);
  EXPECT_EQ(j["pairs"], 40);
  EXPECT_NEAR(j["translation_m"]["rmse"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(j["translation_m"]["max"].get<double>(), 0.5, 1e-9);

  auto rigid = run_rpk({"eval", "ate", gt, est, "--json", "-o", (dir / "aligned.txt").string()});
  ASSERT_EQ(rigid.exit_code, 0) << rigid.err;
  const auto jr = nlohmann::json::parse(rigid.out);
  EXPECT_LT(jr["translation_m"]["rmse"].get<double>(), 1e-9);
  EXPECT_EQ(jr["alignment"], "rigid");
  // The aligned estimate lands on the ground truth.
  const auto aligned = rpk::io::read_tum_trajectory(dir / "aligned.txt");
  const auto truth = rpk::io::read_tum_trajectory(dir / "gt.txt");
  ASSERT_EQ(aligned.size(), truth.size());
  EXPECT_LT((aligned[7].pose.translation() - truth[7].pose.translation()).norm(), 1e-9);

  // --max-dt below the 5 ms clock offset: nothing associates -> failure, exit 1.
  auto tight = run_rpk({"eval", "ate", gt, est, "--max-dt", "0.001"});
  EXPECT_EQ(tight.exit_code, 1);
  EXPECT_NE(tight.err.find("max_dt"), std::string::npos) << tight.err;

  // KITTI files carry no timestamps: poses pair by line index.
  auto kitti = run_rpk({"eval", "ate", (dir / "gt.kitti").string(), (dir / "est.kitti").string(), "--format", "kitti",
                        "--align", "none", "--json"});
  ASSERT_EQ(kitti.exit_code, 0) << kitti.err;
  EXPECT_NEAR(nlohmann::json::parse(kitti.out)["translation_m"]["mean"].get<double>(), 0.5, 1e-9);

  auto table = run_rpk({"eval", "ate", gt, est, "--align", "none"});
  ASSERT_EQ(table.exit_code, 0);
  EXPECT_NE(table.out.find("rmse"), std::string::npos);
  EXPECT_NE(table.out.find("0.500000 m"), std::string::npos) << table.out;
}

TEST(CliEval, RpeNumbers) {
  const auto dir = write_pair("cli_eval_rpe");
  // A world-frame translation does not change relative motions: RPE is 0.
  auto r = run_rpk({"eval", "rpe", (dir / "gt.txt").string(), (dir / "est.txt").string(), "--delta", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pairs"], 38);
  EXPECT_LT(j["translation_m"]["max"].get<double>(), 1e-9);
  EXPECT_LT(j["rotation_deg"]["max"].get<double>(), 1e-5);
  auto m = run_rpk({"eval", "rpe", (dir / "gt.txt").string(), (dir / "est.txt").string(), "--delta", "0.5", "--delta-unit", "m"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(m.out.find("rotation"), std::string::npos);
  auto far = run_rpk({"eval", "rpe", (dir / "gt.txt").string(), (dir / "est.txt").string(), "--delta", "100"});
  EXPECT_EQ(far.exit_code, 1);
}

TEST(CliEval, BadFilesAndUsage) {
  const auto dir = write_pair("cli_eval_bad");
  { std::ofstream(dir / "broken.txt") << "1 0 0 0 0 0 0 1\n2 0 0 zero 0 0 0 1\n"; }
  auto broken = run_rpk({"eval", "ate", (dir / "gt.txt").string(), (dir / "broken.txt").string()});
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_NE(broken.err.find("broken.txt"), std::string::npos) << broken.err;
  EXPECT_NE(broken.err.find("line 2"), std::string::npos) << broken.err;
  auto missing = run_rpk({"eval", "rpe", (dir / "nope.txt").string(), (dir / "est.txt").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.txt"), std::string::npos) << missing.err;
  EXPECT_EQ(run_rpk({"eval", "ate", (dir / "gt.txt").string()}).exit_code, 2);  // EST missing
  EXPECT_EQ(run_rpk({"eval", "ate", (dir / "gt.txt").string(), (dir / "est.txt").string(), "--align", "affine"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"eval"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"eval", "ate", "--help"}).exit_code, 0);
}

// The published TUM number through the CLI (same as the library test, end to end).
TEST(CliEval, PublishedFr2DeskOrbAte) {
  RPK_REQUIRE_SHARED_DATA(dir, "tum_rgbd_trajectories");
  auto r = run_rpk({"eval", "ate", (dir / "fr2_desk_groundtruth.txt").string(), (dir / "fr2_desk_ORB.txt").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pairs"], 2223);
  EXPECT_NEAR(j["translation_m"]["rmse"].get<double>(), 0.008144, 1e-6);
}
