// Text helpers of the REPL: splitting a line into words, "did you mean", numbers, file names.
#include <dirent.h>
#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "repl/repl.h"

namespace roboplace::app {

std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
      ++i;
    } else if (c == '#' && !in_word) {
      break;
    } else if (c == '\'') {
      const size_t end = line.find('\'', i + 1);
      if (end == std::string::npos) throw LineSyntaxError("unterminated ' quote");
      word += line.substr(i + 1, end - i - 1);
      in_word = true;
      i = end + 1;
    } else if (c == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          closed = true;
          ++i;
          break;
        }
        if (line[i] == '\\' && i + 1 < line.size() && (line[i + 1] == '"' || line[i + 1] == '\\')) {
          ++i;
        }
        word += line[i++];
      }
      if (!closed) throw LineSyntaxError("unterminated \" quote");
      in_word = true;
    } else if (c == '\\') {
      if (i + 1 >= line.size()) throw LineSyntaxError("a backslash ends the line");
      word += line[i + 1];
      in_word = true;
      i += 2;
    } else {
      word += c;
      in_word = true;
      ++i;
    }
  }
  if (in_word) words.push_back(word);
  return words;
}

int EditDistance(const std::string& a, const std::string& b) {
  // Optimal string alignment: Levenshtein plus swapped neighbours ("sohw") counted as one edit,
  // the commonest typing slip.
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::vector<std::string> ClosestMatches(const std::string& word,
                                        const std::vector<std::string>& candidates) {
  // Up to a third of the word may be mistyped (at least one letter, at most three).
  const int limit = std::clamp(static_cast<int>(word.size()) / 3, 1, 3);
  std::vector<std::pair<int, std::string>> scored;
  for (const std::string& candidate : candidates) {
    if (candidate == word) continue;
    const bool prefix = !word.empty() && candidate.rfind(word, 0) == 0;
    const int distance = EditDistance(word, candidate);
    if (prefix || distance <= limit) scored.emplace_back(prefix ? 0 : distance, candidate);
  }
  std::sort(scored.begin(), scored.end());
  scored.erase(std::unique(scored.begin(), scored.end()), scored.end());
  std::vector<std::string> best;
  for (const auto& [distance, candidate] : scored) {
    if (best.size() == 3) break;
    if (std::find(best.begin(), best.end(), candidate) == best.end()) best.push_back(candidate);
  }
  return best;
}

std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::vector<std::string> best = ClosestMatches(word, candidates);
  if (best.empty()) return "";
  std::string text = "; did you mean ";
  for (size_t i = 0; i < best.size(); ++i) {
    if (i > 0) text += i + 1 == best.size() ? " or " : ", ";
    text += "'" + best[i] + "'";
  }
  return text + "?";
}

double ParseFiniteNumber(const std::string& word, const std::string& what) {
  const char* begin = word.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (word.empty() || end != begin + word.size() ||
      std::isspace(static_cast<unsigned char>(word[0]))) {
    throw std::runtime_error(fmt::format("{}: not a number: '{}'", what, word));
  }
  if (!std::isfinite(value) || errno == ERANGE) {
    throw std::runtime_error(fmt::format("{}: not a finite number: '{}'", what, word));
  }
  return value;
}

std::vector<std::string> SplitNumberWords(const std::vector<std::string>& words) {
  std::vector<std::string> parts;
  for (const std::string& word : words) {
    size_t start = 0;
    while (start <= word.size()) {
      const size_t comma = word.find(',', start);
      const std::string part =
          word.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!part.empty()) parts.push_back(part);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return parts;
}

std::string ExpandHome(const std::string& path) {
  if (path == "~" || path.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    if (home != nullptr && *home != '\0') return std::string(home) + path.substr(1);
  }
  return path;
}

std::vector<std::string> CompleteFileName(const std::string& partial) {
  const size_t slash = partial.rfind('/');
  const std::string typed_folder = slash == std::string::npos ? "" : partial.substr(0, slash + 1);
  const std::string prefix = slash == std::string::npos ? partial : partial.substr(slash + 1);
  std::string folder = typed_folder.empty() ? "." : ExpandHome(typed_folder);
  std::vector<std::string> names;
  DIR* dir = opendir(folder.c_str());
  if (dir == nullptr) return names;
  while (const dirent* entry = readdir(dir)) {
    const std::string name = entry->d_name;
    if (name == "." || name == "..") continue;
    if (name[0] == '.' && (prefix.empty() || prefix[0] != '.')) continue;
    if (name.rfind(prefix, 0) != 0) continue;
    struct stat info {};
    const std::string full = folder + (folder.back() == '/' ? "" : "/") + name;
    const bool is_folder = ::stat(full.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
    names.push_back(typed_folder + name + (is_folder ? "/" : ""));
  }
  closedir(dir);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace roboplace::app
