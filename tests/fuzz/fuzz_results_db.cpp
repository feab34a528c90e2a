// The results database as `forsense3d db merge` reads a shard: ResultsDb::Merge of the input
// (an SQLite file) into an in-memory database, then Recordings() and Consistent() on what was
// merged. The input is another machine's file, so it is as untrusted as a recording.
//
// The in-memory database is opened once per process and each input's recordings are removed
// after it (RemoveRecording), so that an input costs its merge, not a schema built anew (two
// thirds of the time under ASan). What an input leaves besides rows, a protocol's height column
// a shard added, stays for the inputs after it, as in a database that merges many shards.
#include <cstddef>
#include <cstdint>
#include <string>

#include "forsense3d/results/results_db.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static ResultsDb db = ResultsDb::Open(":memory:");
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("shard.db");
  fuzz::RemoveSqliteSidecars(path);
  fuzz::WriteFile(path, data, size);
  try {
    try {
      db.Merge(path);
    } catch (const DbError&) {
    }
    std::string why;
    db.Consistent(&why);
  } catch (const DbError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  // The database is this process's own: a removal that fails is a finding.
  for (const DbRecording& r : db.Recordings()) db.RemoveRecording(r.path);
  return 0;
}
