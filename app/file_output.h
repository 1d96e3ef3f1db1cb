// Writing output files so that nothing is ever half written: the text goes to a temporary file
// beside the target, is flushed, and is renamed over it. An output path equal to an input is
// refused.
#pragma once

#include <string>
#include <vector>

namespace roboplace::app {

/// Writes `text` to `path` atomically; throws std::runtime_error naming the path on failure.
void WriteFileAtomically(const std::string& path, const std::string& text);

/// Throws when `output` names the same file as any of `inputs` (after resolving paths).
void RefuseOverwritingInput(const std::string& output, const std::vector<std::string>& inputs);

/// Reads a whole file; throws std::runtime_error naming it when missing or unreadable.
std::string ReadTextFile(const std::string& path);

}  // namespace roboplace::app
