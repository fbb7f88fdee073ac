#include "batch/shard.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <atomic>
#include <mutex>
#include <optional>

#include "core/atomic_file.h"
#include "core/input_file.h"
#include "core/parallel.h"
#include "sim/scene.h"

namespace qocsim::batch {

namespace fs = std::filesystem;

nlohmann::ordered_json ToJson(const ShardIdentity& s) {
  return {{"format", 1},
          {"sweep_id", s.sweep_id},
          {"qocsim_version", s.version},
          {"base", s.base},
          {"shard", s.shard},
          {"shards", s.shards},
          {"first_item", s.first},
          {"last_item", s.last},
          {"items", s.items},
          {"command_line", s.command_line}};
}

core::Result<ShardIdentity> ReadIdentity(const fs::path& dir) {
  const fs::path marker = dir / kShardMarker;
  std::error_code ec;
  if (!fs::exists(marker, ec)) {
    return core::BadInput("is not a qocsim sweep directory (no .qocsim-sweep)",
                          core::AtFile(dir.string()));
  }
  auto text = core::ReadInputFile(marker.string(), core::kMiB, "sweep marker");
  if (!text.ok()) return text.error();
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(*text, nullptr, false);
  ShardIdentity s;
  try {
    s.sweep_id = j.at("sweep_id").get<std::string>();
    s.version = j.at("qocsim_version").get<std::string>();
    s.base = j.at("base").get<std::string>();
    s.command_line = j.at("command_line").get<std::string>();
    s.shard = j.at("shard").get<std::size_t>();
    s.shards = j.at("shards").get<std::size_t>();
    s.first = j.at("first_item").get<std::size_t>();
    s.last = j.at("last_item").get<std::size_t>();
    s.items = j.at("items").get<std::size_t>();
  } catch (const std::exception&) {
    return core::BadInput("its .qocsim-sweep is damaged", core::AtFile(dir.string()));
  }
  if (s.shards < 1 || s.shard >= s.shards || s.first > s.last || s.last > s.items) {
    return core::BadInput("its .qocsim-sweep is damaged", core::AtFile(dir.string()));
  }
  return s;
}

// Claims the shard directory (the marker created exclusively, so of two sweeps started into one
// new directory only one owns it) or checks that an existing one is this very shard, to resume
// it; then the spec and base are copied beside it.
core::Status PrepareShardDir(const fs::path& dir, const ShardIdentity& id, const SweepSpec& spec) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      return core::BadInput("exists and is not a directory", core::AtFlag("--out"));
    if (!fs::exists(dir / kShardMarker, ec) && !fs::is_empty(dir, ec)) {
      return core::BadInput(fmt::format("{} is not empty and not a qocsim sweep: give a new "
                                        "directory",
                                        dir.string()),
                            core::AtFlag("--out"));
    }
  }
  fs::create_directories(dir, ec);
  if (ec)
    return core::BadInput(fmt::format("cannot create {}: {}", dir.string(), ec.message()),
                          core::AtFlag("--out"));
  auto claimed = core::CreateFileExclusively(dir / kShardMarker, ToJson(id).dump(2) + "\n");
  if (!claimed.ok()) return claimed.error();
  if (!*claimed) {
    auto held = ReadIdentity(dir);
    if (!held.ok()) return core::BadInput(held.error().message, core::AtFlag("--out"));
    if (held->sweep_id != id.sweep_id || held->shard != id.shard || held->shards != id.shards ||
        held->first != id.first || held->last != id.last) {
      return core::BadInput(
          fmt::format("{} holds another sweep or shard (sweep {}, shard {}/{}); this is sweep {} "
                      "shard {}/{}: give another --out",
                      dir.string(), held->sweep_id, held->shard, held->shards, id.sweep_id,
                      id.shard, id.shards),
          core::AtFlag("--out"));
    }
  }
  // Rewritten on resume too: a kill right after the claim left only the marker.
  QOCSIM_TRY(core::WriteFileAtomically(dir / "spec.yaml", spec.text));
  return core::WriteFileAtomically(dir / "base.yaml", spec.base_text);
}

// Adds a shard's journal to the index; counts its records in [first, last).
core::Result<std::string> RecordIndex::operator()(std::size_t item) const {
  const auto& [j, span] = at[item];
  if (j < 0) return core::RuntimeFailure(fmt::format("item {} has no record", item));
  return core::ReadRecord(journals[static_cast<std::size_t>(j)], span);
}

core::Result<std::size_t> IndexJournal(const fs::path& journal, std::size_t first, std::size_t last,
                                       RecordIndex& index) {
  const int j = static_cast<int>(index.journals.size());
  index.journals.push_back(journal);
  std::size_t count = 0;
  std::error_code ec;
  if (!fs::exists(journal, ec)) return count;
  QOCSIM_TRY(core::ForEachRecord(
      journal, [&](std::string_view record, core::RecordSpan span) -> core::Status {
        auto item = RecordItem(record);
        if (!item.ok() || *item < first || *item >= last) {
          return core::BadInput(
              fmt::format("holds a record that is not one of its items [{}, {})", first, last),
              core::AtFile(journal.string()));
        }
        if (index.at[*item].first >= 0) {
          return core::BadInput(fmt::format("item {} is recorded twice", *item),
                                core::AtFile(journal.string()));
        }
        index.at[*item] = {j, span};
        ++count;
        return core::Ok{};
      }));
  return count;
}

namespace {
// An item's failure, with the item and its point's axis values.
core::Error AtItem(const SweepSpec& spec, std::size_t item, core::Error e) {
  e.message = fmt::format("{} (item {}, point {}: {})", e.message, item, item / spec.runs(),
                          fmt::join(spec.PointValues(item / spec.runs()), ", "));
  return e;
}

// Runs `items` on `threads` threads; `keep(item, record)` is called under one lock as each
// finishes. The first failure, of an item or of `keep`, stops the rest and is returned, named
// with its item and point. `on_done(n)` after each item, as ParallelFor's.
core::Status RunItems(const SweepSpec& spec, const std::vector<std::size_t>& items, int threads,
                      const std::function<core::Status(std::size_t, std::string)>& keep,
                      const std::function<void(std::size_t)>& on_done) {
  std::mutex mutex;
  std::optional<core::Error> failure;
  std::atomic<bool> failed{false};
  core::ParallelFor(
      items.size(), static_cast<unsigned>(threads),
      [&](std::size_t k) {
        if (failed) return;
        auto record = RunSweepItem(spec, items[k]);
        std::lock_guard<std::mutex> lock(mutex);
        const core::Status kept =
            record.ok() ? keep(items[k], std::move(*record)) : core::Status(record.error());
        if (!kept.ok() && !failure) {
          failure = AtItem(spec, items[k], kept.error());
          failed = true;
        }
      },
      on_done);
  if (failure) return *failure;
  return core::Ok{};
}
}  // namespace

core::Status RunShard(const SweepSpec& spec, const ShardIdentity& id, const fs::path& dir,
                      int threads, RecordIndex& index, const ShardProgress& progress) {
  auto journal = core::Journal::Open(dir / "journal.jsonl");
  if (!journal.ok()) return journal.error();
  index.at.assign(spec.items(), {-1, {}});
  auto done = IndexJournal(dir / "journal.jsonl", id.first, id.last, index);
  if (!done.ok()) return done.error();
  std::vector<std::size_t> pending;
  for (std::size_t i = id.first; i < id.last; ++i) {
    if (index.at[i].first < 0) pending.push_back(i);
  }
  const std::size_t total = id.last - id.first;
  if (progress) progress(*done, total, true);
  const core::Status run = RunItems(
      spec, pending, threads,
      [&](std::size_t item, std::string record) -> core::Status {
        auto span = journal->Append(record);
        if (!span.ok()) return span.error();
        index.at[item] = {0, *span};  // where the merge reads it back
        return core::Ok{};
      },
      [&](std::size_t n) {
        if (progress) progress(*done + n, total, false);
      });
  const core::Status synced = journal->Sync();
  if (!run.ok()) return run.error();
  if (!synced.ok()) return synced.error();
  return core::Ok{};
}

// Which directory holds shard k of one split (holder[k]): every shard of one sweep, version and
// split, each once, tiling [0, items).
core::Result<std::vector<int>> ShardHolders(const std::vector<ShardIdentity>& ids,
                                            const std::vector<std::string>& dirs) {
  const ShardIdentity& first = ids.front();
  std::vector<int> holder(first.shards, -1);
  for (std::size_t s = 0; s < ids.size(); ++s) {
    const ShardIdentity& id = ids[s];
    if (id.sweep_id != first.sweep_id || id.version != first.version) {
      return core::BadInput(
          fmt::format(
              "is sweep {} (qocsim {}), but {} is sweep {} (qocsim {}): shards of different "
              "specs, scenes or versions do not merge",
              id.sweep_id, id.version, dirs[0], first.sweep_id, first.version),
          core::AtFile(dirs[s]));
    }
    if (id.shards != first.shards || id.items != first.items) {
      return core::BadInput(
          fmt::format("is shard {}/{}, but {} is shard {}/{}: shards of one split only", id.shard,
                      id.shards, dirs[0], first.shard, first.shards),
          core::AtFile(dirs[s]));
    }
    if (holder[id.shard] >= 0) {
      return core::BadInput(
          fmt::format("shard {}/{} is given twice: {} and {}", id.shard, id.shards,
                      dirs[static_cast<std::size_t>(holder[id.shard])], dirs[s]),
          core::AtFile(dirs[s]));
    }
    holder[id.shard] = static_cast<int>(s);
  }
  std::vector<std::size_t> missing;
  for (std::size_t k = 0; k < first.shards; ++k) {
    if (holder[k] < 0) missing.push_back(k);
  }
  if (!missing.empty()) {
    return core::BadInput(fmt::format("shard{} {} of {} {} missing (give every shard's directory)",
                                      missing.size() > 1 ? "s" : "", fmt::join(missing, ", "),
                                      first.shards, missing.size() > 1 ? "are" : "is"),
                          core::AtStage("merge"));
  }
  std::size_t next = 0;  // the shards must tile [0, items)
  for (std::size_t k = 0; k < first.shards; ++k) {
    const ShardIdentity& id = ids[static_cast<std::size_t>(holder[k])];
    if (id.first != next) {
      return core::BadInput(
          fmt::format("shard {} starts at item {}, not {}: the shards were split differently", k,
                      id.first, next),
          core::AtFile(dirs[static_cast<std::size_t>(holder[k])]));
    }
    next = id.last;
  }
  if (next != first.items) {
    return core::BadInput(fmt::format("the shards cover items [0, {}) of {}", next, first.items),
                          core::AtStage("merge"));
  }
  return holder;
}

// K/N of --shard.
core::Result<std::pair<std::size_t, std::size_t>> ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  auto whole = [](const std::string& t, std::size_t& v) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) {
      return false;
    }
    v = std::stoul(t);
    return true;
  };
  std::size_t k = 0, n = 0;
  if (slash == std::string::npos || !whole(text.substr(0, slash), k) ||
      !whole(text.substr(slash + 1), n)) {
    return core::BadInput(fmt::format("'{}' is not K/N (shard K of N, 0 <= K < N)", text),
                          core::AtFlag("--shard"));
  }
  if (n < 1) return core::BadInput("N must be >= 1", core::AtFlag("--shard"));
  if (k >= n)
    return core::BadInput(fmt::format("K must be below N (0..{}), got {}", n - 1, k),
                          core::AtFlag("--shard"));
  return std::make_pair(k, n);
}

// The spec a shard directory was run with (its spec.yaml and base.yaml copies), checked
// against the shard's sweep id.
core::Result<SweepSpec> ReadShardSpec(const std::string& dir, const ShardIdentity& id) {
  namespace fs = std::filesystem;
  const fs::path spec_copy = fs::path(dir) / "spec.yaml";
  auto spec_text = core::ReadInputFile(spec_copy.string(), core::kMiB, "sweep spec");
  if (!spec_text.ok()) return spec_text.error();
  auto spec = ParseSweepSpec(*spec_text, spec_copy.string());
  if (!spec.ok()) return spec.error();
  auto base_text = core::ReadInputFile((fs::path(dir) / "base.yaml").string(), sim::kMaxSceneBytes,
                                       "base scene copy");
  if (!base_text.ok()) return base_text.error();
  spec->base = id.base;
  spec->base_text = *base_text;
  if (SweepId(*spec) != id.sweep_id || spec->items() != id.items) {
    return core::BadInput("its spec.yaml or base.yaml no longer match its sweep id",
                          core::AtFile(dir));
  }
  return std::move(*spec);
}

core::Result<MergedShards> ReadShards(const std::vector<std::string>& dirs) {
  if (dirs.empty()) return core::BadInput("no shard directory to merge");
  std::vector<ShardIdentity> ids;
  for (const auto& d : dirs) {
    auto id = ReadIdentity(d);
    if (!id.ok()) return id.error();
    ids.push_back(*id);
  }
  auto holders = ShardHolders(ids, dirs);
  if (!holders.ok()) return holders.error();
  auto spec = ReadShardSpec(dirs[0], ids.front());
  if (!spec.ok()) return spec.error();
  MergedShards merged{ids.front(), std::move(*spec), {}, nlohmann::ordered_json::array()};
  merged.index.at.assign(merged.spec.items(), {-1, {}});
  for (std::size_t k = 0; k < merged.first.shards; ++k) {
    const std::size_t s = static_cast<std::size_t>((*holders)[k]);
    const ShardIdentity& id = ids[s];
    auto count = IndexJournal(fs::path(dirs[s]) / "journal.jsonl", id.first, id.last, merged.index);
    if (!count.ok()) return count.error();
    if (*count != id.last - id.first) {
      return core::BadInput(
          fmt::format("shard {}/{} has {} of its {} items: run it again (the same command resumes "
                      "it) before merging",
                      k, merged.first.shards, *count, id.last - id.first),
          core::AtFile(dirs[s]));
    }
    nlohmann::ordered_json j = ToJson(id);
    j["dir"] = fs::absolute(dirs[s]).lexically_normal().string();
    merged.shards.push_back(j);
  }
  return merged;
}

core::Result<std::map<std::string, std::string>> RunSweepInMemory(
    const SweepSpec& spec, int threads,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<std::string> records(spec.items());
  std::vector<std::size_t> items(spec.items());
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = i;
  QOCSIM_TRY(RunItems(
      spec, items, threads,
      [&](std::size_t item, std::string record) -> core::Status {
        records[item] = std::move(record);
        return core::Ok{};
      },
      [&](std::size_t done) {
        if (progress) progress(done, spec.items());
      }));
  std::map<std::string, std::string> files;
  auto summary = WriteSweepResults(
      spec, [&](std::size_t item) -> core::Result<std::string> { return records[item]; },
      [&](const std::string& name, const std::string& content, bool append) -> core::Status {
        if (append) {
          files[name] += content;
        } else {
          files[name] = content;
        }
        return core::Ok{};
      });
  if (!summary.ok()) return summary.error();
  return files;
}

}  // namespace qocsim::batch
