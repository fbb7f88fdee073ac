#pragma once
// A sweep's shard on disk: its directory (the spec and base copied beside a `.qocsim-sweep`
// identity, claimed exclusively), its journal of records, the index of where each item's record
// lies over one or more journals, and the run of the items it does not hold yet.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "batch/sweep.h"
#include "core/journal.h"
#include "core/result.h"

namespace qocsim::batch {

inline constexpr const char* kShardMarker = ".qocsim-sweep";

// What a shard directory holds besides its journal: which sweep, which items.
struct ShardIdentity {
  std::string sweep_id, version, base, command_line;
  std::size_t shard = 0, shards = 1, first = 0, last = 0, items = 0;
};
nlohmann::ordered_json ToJson(const ShardIdentity& s);
// The identity a shard directory holds; an error names the directory.
core::Result<ShardIdentity> ReadIdentity(const std::filesystem::path& dir);

// Claims the shard directory (the marker created exclusively, so of two sweeps started into one
// new directory only one owns it) or checks that an existing one is this very shard, to resume
// it; then the spec and base are copied beside it. Errors name --out.
core::Status PrepareShardDir(const std::filesystem::path& dir, const ShardIdentity& id,
                             const SweepSpec& spec);

// Where each item's record is, over one or more journals.
struct RecordIndex {
  std::vector<std::filesystem::path> journals;
  std::vector<std::pair<int, core::RecordSpan>> at;  // by item; journal -1: missing
  core::Result<std::string> operator()(std::size_t item) const;
};

// Adds a shard's journal to the index; counts its records in [first, last).
core::Result<std::size_t> IndexJournal(const std::filesystem::path& journal, std::size_t first,
                                       std::size_t last, RecordIndex& index);

// Progress of a shard's run: items done of its total; `resumed` once, before any item, with the
// items the journal already held.
using ShardProgress = std::function<void(std::size_t done, std::size_t total, bool resumed)>;

// Runs the items of `id` not yet in its journal on `threads` threads (0: one per core), each
// record appended as it finishes; `index` then holds every item of the shard.
core::Status RunShard(const SweepSpec& spec, const ShardIdentity& id,
                      const std::filesystem::path& dir, int threads, RecordIndex& index,
                      const ShardProgress& progress = {});

// Every item of the spec in memory on `threads` threads (0: one per core), merged as qocsim merge
// merges a sweep's shards: the files WriteSweepResults writes, by name (the Python module's
// sweep; the CLI journals its items instead, so that a sweep resumes). `progress(done, total)`
// after each item; an exception from it stops the work and is rethrown.
core::Result<std::map<std::string, std::string>> RunSweepInMemory(
    const SweepSpec& spec, int threads,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

// qocsim merge's check of its shards: which of `dirs` holds shard k (the result's k-th entry),
// every shard of one sweep, version and split given once, tiling [0, items); an error names the
// directory at fault.
core::Result<std::vector<int>> ShardHolders(const std::vector<ShardIdentity>& ids,
                                            const std::vector<std::string>& dirs);

// --shard K/N: shard K of N, 0 <= K < N.
core::Result<std::pair<std::size_t, std::size_t>> ParseShard(const std::string& text);
// The spec a shard directory was run with (its spec.yaml and base.yaml copies), checked against
// its identity's sweep id.
core::Result<SweepSpec> ReadShardSpec(const std::string& dir, const ShardIdentity& id);

// The shards of one sweep, read for qocsim merge: its spec, every item's record over their
// journals, and each shard's identity with its absolute directory (for provenance.json).
struct MergedShards {
  ShardIdentity first;
  SweepSpec spec;
  RecordIndex index;
  nlohmann::ordered_json shards;
};
// Checks the shards (ShardHolders) and that each holds all of its items; an error names the
// directory at fault.
core::Result<MergedShards> ReadShards(const std::vector<std::string>& dirs);

}  // namespace qocsim::batch
