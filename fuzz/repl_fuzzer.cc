// Fuzzes the REPL's line parser and command handlers: each input is a script of up to 64 lines
// run by a fresh ReplSession on tests/bad_inputs/scenes/valid_base.yaml. Execute must never
// throw and must return 0, 1 or 2. Lines that would plan (slow), write files (save, report) or
// load files named by the input are skipped; everything else runs.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "repl/repl.h"

namespace {

bool Skipped(const std::string& line) {
  std::vector<std::string> words;
  try {
    words = roboplace::app::SplitLine(line);
  } catch (const std::exception&) {
    return false;  // The session must report it: run it.
  }
  if (words.empty()) return false;
  for (const char* command : {"plan", "save", "report", "load"}) {
    if (words[0] == command) return true;
  }
  // `set robot NAME tool FILE` reads a file: only the shipped tools and "none".
  for (size_t k = 0; k + 1 < words.size(); ++k) {
    if (words[k] == "tool" && words[k + 1] != "none" &&
        words[k + 1].find("data/tools/") == std::string::npos) {
      return true;
    }
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string scene =
      std::string(ROBOPLACE_SOURCE_DIR) + "/tests/bad_inputs/scenes/valid_base.yaml";
  std::ostringstream out, err;
  roboplace::app::ReplOptions options;
  options.no_scene = true;
  roboplace::app::ReplSession session(roboplace::app::Io{&out, &err, false}, options);
  if (session.Load(scene) != 0) std::abort();
  std::istringstream script(std::string(reinterpret_cast<const char*>(data), size));
  std::string line;
  for (int n = 1; n <= 64 && std::getline(script, line) && !session.quit_requested(); ++n) {
    if (Skipped(line)) continue;
    const int status = session.Execute(line, n);
    if (status < 0 || status > 2) std::abort();
    (void)session.Complete(line);
  }
  return 0;
}
