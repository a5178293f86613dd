#include <gtest/gtest.h>

#include <fstream>

#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;

TEST(AtomicFile, FailedWriteLeavesTargetUntouched) {
  const auto dir = test::scratch_dir("atomic_file");
  const auto target = dir / "out.txt";
  { std::ofstream(target) << "original"; }
  try {
    io::write_file_atomically(target, [](std::ostream& os) {
      os << "partial";
      throw InvalidArgument("writer failed half way");
    });
    FAIL() << "expected the writer's exception";
  } catch (const InvalidArgument&) {
  }
  std::ifstream in(target);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "original");
  std::size_t files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u) << "temporary file left behind";
}

TEST(AtomicFile, CommitReplacesTargetAndBadTargetsAreNamed) {
  const auto dir = test::scratch_dir("atomic_file2");
  io::write_file_atomically(dir / "a.txt", [](std::ostream& os) { os << "new"; });
  std::ifstream in(dir / "a.txt");
  std::string s;
  in >> s;
  EXPECT_EQ(s, "new");
  EXPECT_THROW(io::AtomicFile{dir}, IoError);  // a directory
  EXPECT_THROW(io::AtomicFile{dir / "missing" / "x.txt"}, IoError);  // no such folder
  EXPECT_THROW(io::require_readable_file(dir / "nope"), IoError);
  EXPECT_THROW(io::require_readable_file(dir), IoError);
}
