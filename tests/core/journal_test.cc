#include "core/journal.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace qocsim::core {
namespace {

std::filesystem::path Scratch(const std::string& name) {
  auto dir =
      std::filesystem::temp_directory_path() / ("qocsim_journal_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::filesystem::remove(path);
  return path;
}

std::vector<std::string> Records(const std::filesystem::path& path) {
  std::vector<std::string> out;
  EXPECT_TRUE(ForEachRecord(path, [&](std::string_view r, RecordSpan span) {
                out.emplace_back(r);
                auto back = ReadRecord(path, span);  // the span reads the same bytes back
                EXPECT_TRUE(back.ok());
                EXPECT_EQ(*back, r);
                return Status(Ok{});
              }).ok());
  return out;
}

TEST(Journal, RecordsSurviveReopeningAndATornLastLineIsDropped) {
  const auto path = Scratch("torn.jsonl");
  {
    auto j = Journal::Open(path);
    ASSERT_TRUE(j.ok());
    ASSERT_TRUE(j->Append("{\"item\":0}").ok());
    ASSERT_TRUE(j->Append("{\"item\":1}").ok());
  }
  {  // a kill in the middle of a write leaves a line without its newline
    std::ofstream f(path, std::ios::app);
    f << "{\"item\":2,\"resu";
  }
  EXPECT_EQ(Records(path), (std::vector<std::string>{"{\"item\":0}", "{\"item\":1}"}));
  {
    auto j = Journal::Open(path);  // cuts the torn line off, then appends after the last record
    ASSERT_TRUE(j.ok());
    auto span = j->Append("{\"item\":2}");
    ASSERT_TRUE(span.ok());
    EXPECT_EQ(span->offset, 40u);  // after two lines of 10 + 9 (checksum) + 1; the torn one is gone
    EXPECT_EQ(*ReadRecord(path, *span), "{\"item\":2}");
  }
  EXPECT_EQ(Records(path),
            (std::vector<std::string>{"{\"item\":0}", "{\"item\":1}", "{\"item\":2}"}));
  EXPECT_EQ(std::filesystem::file_size(path), 60u);
}

// Each line ends in a tab and its record's CRC32C ("123456789" -> e3069283, RFC 3720's check
// value); a changed digit or a deleted field is reported with its line and never read.
TEST(Journal, ADamagedRecordIsReportedWithItsLineAndNeverRead) {
  const auto path = Scratch("damaged.jsonl");
  {
    auto j = Journal::Open(path);
    ASSERT_TRUE(j.ok());
    ASSERT_TRUE(j->Append("123456789").ok());
    ASSERT_TRUE(j->Append("{\"item\":1,\"auc\":0.25}").ok());
  }
  std::string text;
  {
    std::ifstream f(path);
    text.assign(std::istreambuf_iterator<char>(f), {});
  }
  EXPECT_EQ(text.substr(0, 19), "123456789\te3069283\n");
  auto damage = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    std::ofstream(path, std::ios::trunc) << t;
  };
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"0.25", "0.35"}, {",\"auc\":0.25", ""}}) {
    damage(from, to);
    const Status st =
        ForEachRecord(path, [](std::string_view, RecordSpan) { return Status(Ok{}); });
    ASSERT_FALSE(st.ok()) << from;
    EXPECT_EQ(st.error().where, path.string() + ":2");
    EXPECT_NE(st.error().message.find("checksum"), std::string::npos);
    EXPECT_FALSE(ReadRecord(path, RecordSpan{20, 23}).ok());  // the span of line 2
  }
}

TEST(Journal, LongRecordsCrossTheReadBlocks) {
  const auto path = Scratch("long.jsonl");
  const std::string big(3'000'000, 'x');  // longer than the 1 MiB read block
  {
    auto j = Journal::Open(path);
    ASSERT_TRUE(j.ok());
    ASSERT_TRUE(j->Append("a").ok());
    ASSERT_TRUE(j->Append(big).ok());
    ASSERT_TRUE(j->Append("b").ok());
  }
  const auto r = Records(path);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[1], big);
  EXPECT_EQ(r[2], "b");
}

TEST(Journal, ASecondWriterIsRefusedAndANewlineInARecordIsAnError) {
  const auto path = Scratch("locked.jsonl");
  auto first = Journal::Open(path);
  ASSERT_TRUE(first.ok());
  auto second = Journal::Open(path);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("another process"), std::string::npos);
  EXPECT_FALSE(first->Append("two\nlines").ok());
  EXPECT_TRUE(Records(path).empty());
}

}  // namespace
}  // namespace qocsim::core
