// The results database as `forsense3d db merge` reads a shard: ResultsDb::Merge of the input
// (an SQLite file) into a fresh in-memory database, then Recordings() and Consistent() on what
// was merged. The input is another machine's file, so it is as untrusted as a recording.
#include <cstddef>
#include <cstdint>
#include <string>

#include "forsense3d/results/results_db.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("shard.db");
  fuzz::RemoveSqliteSidecars(path);
  fuzz::WriteFile(path, data, size);
  try {
    ResultsDb db = ResultsDb::Open(":memory:");
    try {
      db.Merge(path);
    } catch (const DbError&) {
    }
    db.Recordings();
    std::string why;
    db.Consistent(&why);
  } catch (const DbError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
