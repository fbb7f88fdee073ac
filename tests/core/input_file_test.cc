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

// Exactly the columns asked for, each a finite number, spaces around cells and a CR allowed.
TEST(ParseCsvNumbers, TakesExactlyTheColumnsAskedFor) {
  const auto row = ParseCsvNumbers(" 0.5, -2e-3 ,7\r", 3);
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(*row, (std::vector<double>{0.5, -2e-3, 7}));
  for (const char* bad : {"1,2", "1,2,3,4", "1,,3", "1,2,3,", "1,2ms,3", "1,two,3", "1,nan,3",
                          "1,inf,3", "", "1;2;3", "0x1,2,3"}) {
    EXPECT_FALSE(ParseCsvNumbers(bad, 3).has_value()) << bad;
  }
}

}  // namespace
}  // namespace qocsim::core
