#include "core/input_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

namespace qocsim::core {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / name;
  fs::remove_all(p);
  return p;
}

TEST(ReadInputFile, ReadsARegularFileWhole) {
  const fs::path p = Fresh("qocsim_input_regular.txt");
  std::ofstream(p) << "a,b\n1,2\n";
  const auto text = ReadInputFile(p.string(), kMiB, "test file");
  ASSERT_TRUE(text.ok()) << text.error().What();
  EXPECT_EQ(*text, "a,b\n1,2\n");
  fs::remove(p);
}

// A FIFO would block a reader forever and /dev/zero never ends: both are refused at once, as
// are directories, missing paths and files over the cap; the error names the path.
TEST(ReadInputFile, RefusesWhatIsNotABoundedRegularFile) {
  const fs::path fifo = Fresh("qocsim_input_fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const fs::path dir = Fresh("qocsim_input_dir");
  fs::create_directories(dir);
  const fs::path big = Fresh("qocsim_input_big.txt");
  std::ofstream(big) << std::string(2 * kMiB, 'x');
  for (const std::string& path :
       {fifo.string(), std::string("/dev/zero"), dir.string(), (dir / "missing").string()}) {
    const auto r = ReadInputFile(path, kMiB, "test file");
    ASSERT_FALSE(r.ok()) << path;
    EXPECT_EQ(r.error().where, path);
    EXPECT_NE(r.error().message.find("test file"), std::string::npos) << r.error().message;
  }
  const auto r = ReadInputFile(big.string(), kMiB, "test file");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("over the limit of 1 MiB"), std::string::npos);
  fs::remove(fifo);
  fs::remove_all(dir);
  fs::remove(big);
}

}  // namespace
}  // namespace qocsim::core
