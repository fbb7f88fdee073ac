// The qocsim binary end to end: exit codes, messages, outputs.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {
namespace fs = std::filesystem;

struct Outcome {
  int code;
  std::string output;  // stdout and stderr
};

Outcome Qocsim(const std::string& args) {
  const std::string cmd = std::string(QOCSIM_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) out += buf.data();
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), out};
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}

TEST(Cli, HelpAndVersion) {
  EXPECT_EQ(Qocsim("--help").code, 0);
  const Outcome v = Qocsim("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("qocsim " QOCSIM_VERSION), std::string::npos);
  EXPECT_EQ(Qocsim("table --help").code, 0);
}

TEST(Cli, BadArgumentsExitTwoNamingTheArgument) {
  const fs::path dir = FreshDir("qocsim_cli_bad");
  struct Case {
    std::string args, must_mention;
  } cases[] = {
      {"table --sigma 1", "--sigma"},
      {"table --horizon 2parsecs", "--horizon"},
      {"table --period 10", "--period"},
      {"table --curve wobbly", "--curve"},
      {"table --law squash", "--law"},
      {"table --runs 1", "runs"},
      {"table --robots 1", "robots"},
      {"table --pattern UXD --curve grid", "pattern"},
      {"table --runs many", "--runs"},
      {"nosuchcommand", "nosuchcommand"},
  };
  for (const auto& c : cases) {
    const Outcome o = Qocsim(c.args + " --out " + dir.string());
    EXPECT_EQ(o.code, 2) << c.args << "\n" << o.output;
    EXPECT_NE(o.output.find(c.must_mention), std::string::npos) << c.args << "\n" << o.output;
    EXPECT_FALSE(fs::exists(dir)) << "bad input must not create outputs: " << c.args;
  }
}

TEST(Cli, TableWritesCsvJsonAndFigure) {
  const fs::path dir = FreshDir("qocsim_cli_table");
  const Outcome o = Qocsim("table --runs 3 --robots 10 --curve deterministic,stochastic --out " +
                           dir.string());
  ASSERT_EQ(o.code, 0) << o.output;
  for (const char* f : {"table.csv", "table.json", "table.svg"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  std::ifstream json(dir / "table.json");
  std::stringstream ss;
  ss << json.rdbuf();
  EXPECT_NE(ss.str().find("\"seed\": 1"), std::string::npos);
  EXPECT_NE(ss.str().find("\"sigma\": \"1ms\""), std::string::npos);
  EXPECT_NE(ss.str().find("\"qocsim_version\""), std::string::npos);
  // Nothing temporary left behind.
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
  }
}

TEST(Cli, SameSeedSameBytesAnyThreadCount) {
  const fs::path a = FreshDir("qocsim_cli_seed_a"), b = FreshDir("qocsim_cli_seed_b");
  const std::string common = "table --runs 4 --robots 16 --curve stochastic,grid --pattern UDUUD ";
  ASSERT_EQ(Qocsim(common + "--threads 1 --out " + a.string()).code, 0);
  ASSERT_EQ(Qocsim(common + "--threads 2 --out " + b.string()).code, 0);
  for (const char* f : {"table.csv", "table.svg"}) {
    std::ifstream fa(a / f), fb(b / f);
    std::stringstream sa, sb;
    sa << fa.rdbuf();
    sb << fb.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << f;
  }
}

}  // namespace
