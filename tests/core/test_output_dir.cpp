// core::OutputDirectory (docs/decisions.md 91): --out directories written atomically.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/output_dir.hpp"

namespace fs = std::filesystem;
using tubewalk::InputError;
using tubewalk::core::OutputDirectory;

namespace {

fs::path freshRoot(const std::string& name) {
  const fs::path root = fs::temp_directory_path() / ("tubewalk-outdir-" + std::to_string(::getpid())) / name;
  fs::remove_all(root);
  fs::create_directories(root);
  return root;
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string get(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int entries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

}  // namespace

TEST(OutputDirectory, NothingAppearsBeforeCommitAndEverythingAfter) {
  const fs::path root = freshRoot("commit");
  const fs::path out = root / "run";
  {
    OutputDirectory d(out.string());
    EXPECT_NE(d.path(), out.string());
    EXPECT_EQ(fs::path(d.path()).parent_path(), root);  // beside the target: one rename publishes it
    put(fs::path(d.path()) / "a.txt", "1");
    EXPECT_FALSE(fs::exists(out));
    d.commit();
    EXPECT_EQ(d.path(), out.string());
  }
  EXPECT_EQ(get(out / "a.txt"), "1");
  EXPECT_EQ(entries(root), 1) << "no temporary directory or lock file is left beside the target";
}

TEST(OutputDirectory, AnInterruptedWriteLeavesTheTargetAsItWas) {
  const fs::path root = freshRoot("interrupted");
  const fs::path out = root / "run";
  // A first run that throws half way: no directory at all.
  try {
    OutputDirectory d(out.string());
    put(fs::path(d.path()) / "design.json", "half");
    throw std::runtime_error("killed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(entries(root), 0);
  // An existing directory keeps its previous contents when the next run fails.
  fs::create_directories(out);
  put(out / "report.md", "old");
  try {
    OutputDirectory d(out.string());
    EXPECT_EQ(get(fs::path(d.path()) / "report.md"), "old");  // seeded: caches are found
    put(fs::path(d.path()) / "report.md", "half");
    throw std::runtime_error("killed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(get(out / "report.md"), "old");
  // A killed run's temporary directory (it could not clean up) is removed by the next writer.
  fs::create_directories(root / ".run.tubewalk-tmp-999999");
  {
    OutputDirectory d(out.string());
    put(fs::path(d.path()) / "report.md", "new");
    put(fs::path(d.path()) / "log.csv", "t");
    d.commit();
  }
  EXPECT_EQ(get(out / "report.md"), "new");
  EXPECT_EQ(get(out / "log.csv"), "t");
  EXPECT_EQ(entries(root), 1);
}

TEST(OutputDirectory, ASecondWriterOfTheSameDirectoryIsRefusedByName) {
  const fs::path root = freshRoot("lock");
  const fs::path out = root / "run";
  OutputDirectory first(out.string());
  try {
    OutputDirectory second(out.string());
    FAIL() << "a second writer was accepted";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("--out"), std::string::npos) << w;
    EXPECT_NE(w.find(out.string()), std::string::npos) << w;
    EXPECT_NE(w.find("being written by another tubewalk process"), std::string::npos) << w;
  }
  // Another directory in the same parent is independent.
  OutputDirectory other((root / "other").string());
  first.commit();
  OutputDirectory again(out.string());  // the lock is released with the commit
}

TEST(OutputDirectory, ATargetThatIsAFileOrTheWorkingDirectoryIsRefused) {
  const fs::path root = freshRoot("file");
  put(root / "f", "x");
  EXPECT_THROW(OutputDirectory((root / "f").string()), InputError);
  EXPECT_THROW(OutputDirectory("."), InputError);
}
