#include "vrf/io/ensight_case.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/listed_file.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

struct CaseLine {
  int number = 0;
  std::string_view text;  ///< Trimmed; never empty, never a comment.
};

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && isBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && isBlank(text.back())) text.remove_suffix(1);
  return text;
}

std::vector<CaseLine> caseLines(std::string_view text) {
  std::vector<CaseLine> lines;
  int number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = text.find('\n', pos);
    const std::size_t end = eol == std::string_view::npos ? text.size() : eol;
    ++number;
    const std::string_view line = trimmed(text.substr(pos, end - pos));
    if (!line.empty() && line.front() != '#') lines.push_back({number, line});
    if (eol == std::string_view::npos) break;
    pos = eol + 1;
  }
  return lines;
}

/// "FORMAT", "GEOMETRY", ...: a line of capitals and underscores only.
bool isSectionHeader(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return (c >= 'A' && c <= 'Z') || c == '_'; });
}

/// Lower-cased, runs of blanks folded to one space: "Vector  per Element" -> "vector per element".
std::string normalKey(std::string_view text) {
  std::string key;
  for (char c : trimmed(text)) {
    if (isBlank(c)) {
      if (!key.empty() && key.back() != ' ') key += ' ';
    } else {
      key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  return key;
}

/// Whitespace-separated tokens; a token in double quotes may hold blanks.
std::vector<std::string> tokens(std::string_view text, const std::string& source, const std::string& place) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (true) {
    while (pos < text.size() && isBlank(text[pos])) ++pos;
    if (pos >= text.size()) break;
    if (text[pos] == '"') {
      const std::size_t close = text.find('"', pos + 1);
      if (close == std::string_view::npos) throwInputError(source, place, "unterminated quoted name");
      out.emplace_back(text.substr(pos + 1, close - pos - 1));
      pos = close + 1;
    } else {
      const std::size_t start = pos;
      while (pos < text.size() && !isBlank(text[pos])) ++pos;
      out.emplace_back(text.substr(start, pos - start));
    }
  }
  return out;
}

std::optional<std::int64_t> parseInteger(std::string_view text) {
  std::int64_t value = 0;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<double> parseReal(std::string_view text) {
  double value = 0.0;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

/// File numbers, increments and step counts are EnSight's 32-bit integers.
constexpr std::int64_t kMaxFileNumber = std::numeric_limits<std::int32_t>::max();

std::string lineName(int number) { return "line " + std::to_string(number); }

/// The same confinement rule as `.pvtu` pieces (pvtu_reader.cpp): a name that is absolute or
/// whose lexically normal form starts with ".." leaves the case's folder.
fs::path resolveCaseFile(const fs::path& casePath, std::string_view name, bool allowOutside, std::string_view place) {
  const std::string source = casePath.string();
  if (name.empty()) throwInputError(source, place, "empty file name");
  if (std::any_of(name.begin(), name.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
    throwInputError(source, place, "file name holds a control character");
  const auto [resolved, outside] = resolveListedFile(casePath, name);
  if (outside && !allowOutside)
    throwInputError(source, place,
                    "file \"" + std::string(name) +
                        "\" leaves the folder of the .case; its files must lie in it or below it "
                        "(--allow-outside-pieces follows such paths)");
  return resolved;
}

class CaseParser {
 public:
  CaseParser(std::string_view text, const fs::path& path, bool allowOutside)
      : lines_(caseLines(text)), source_(path.string()), textSize_(text.size()) {
    case_.path = path;
    case_.allowOutside = allowOutside;
  }

  EnsightCase parse() {
    if (lines_.empty()) throwInputError(source_, "", "empty .case file (expected a FORMAT section)");
    std::string section;
    while (next_ < lines_.size()) {
      const CaseLine line = lines_[next_++];
      if (isSectionHeader(line.text)) {
        section = std::string(line.text);
        if (section == "FILE")
          fail(line, "file sets (the FILE section: several steps in one file) are not supported; write one file per step");
        if (section != "FORMAT" && section != "GEOMETRY" && section != "VARIABLE" && section != "TIME" &&
            section != "SCRIPTS")
          fail(line, "unknown section " + section + " (expected FORMAT, GEOMETRY, VARIABLE or TIME)");
        continue;
      }
      const std::size_t colon = line.text.find(':');
      if (section.empty()) fail(line, "entry before the first section (expected FORMAT)");
      if (section == "SCRIPTS") continue;  // EnSight's own start-up scripts: nothing to read.
      if (colon == std::string_view::npos) fail(line, "expected \"key: value\", got '" + shortText(line.text) + "'");
      const std::string key = normalKey(line.text.substr(0, colon));
      const std::string_view value = trimmed(line.text.substr(colon + 1));
      if (section == "FORMAT") parseFormat(line, key, value);
      if (section == "GEOMETRY") parseGeometry(line, key, value);
      if (section == "VARIABLE") parseVariable(line, key, value);
      if (section == "TIME") parseTime(line, key, value);
    }
    finish();
    return std::move(case_);
  }

 private:
  [[noreturn]] void fail(const CaseLine& line, std::string_view what) const {
    throwInputError(source_, lineName(line.number), what);
  }

  static std::string shortText(std::string_view text) {
    std::string out(text.substr(0, 40));
    for (char& c : out)
      if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    return text.size() > 40 ? out + "..." : out;
  }

  void note(const CaseLine& line, const std::string& what) {
    case_.notes.push_back(source_ + ": " + lineName(line.number) + ": " + what);
  }

  void parseFormat(const CaseLine& line, const std::string& key, std::string_view value) {
    if (key != "type") fail(line, "unknown FORMAT entry '" + key + "' (expected type)");
    const std::string type = normalKey(value);
    if (type == "ensight") fail(line, "EnSight6 cases (type: ensight) are not supported; vrf reads EnSight Gold");
    if (type != "ensight gold") fail(line, "type '" + shortText(value) + "' is not 'ensight gold'");
    formatSeen_ = true;
  }

  void parseGeometry(const CaseLine& line, const std::string& key, std::string_view value) {
    if (key == "measured" || key == "match" || key == "boundary") {
      note(line, key + " file skipped (vrf reads the model geometry only)");
      return;
    }
    if (key == "rigid_body") fail(line, "rigid body motion (rigid_body) is not supported");
    if (key != "model") fail(line, "unknown GEOMETRY entry '" + key + "' (expected model)");
    if (!case_.geometryFile.empty()) fail(line, "a second model entry (line " + std::to_string(case_.geometryLine) + " has one)");
    std::vector<std::string> t = tokens(value, source_, lineName(line.number));
    // "model: [ts] [fs] filename [change_coords_only [cstep]]"
    std::size_t i = 0;
    if (t.size() >= 2 && parseInteger(t[0])) case_.geometryTimeSet = timeSetNumber(line, t[i++]);
    if (t.size() - i >= 2 && parseInteger(t[i])) fail(line, "file sets (a file set number in model) are not supported");
    if (i >= t.size()) fail(line, "model has no file name");
    case_.geometryFile = t[i++];
    if (i < t.size()) {
      if (normalKey(t[i]) == "change_coords_only")
        fail(line, "change_coords_only geometry (connectivity in the first step only) is not supported");
      fail(line, "unexpected '" + shortText(t[i]) + "' after the model's file name");
    }
    case_.geometryLine = line.number;
    checkName(line, case_.geometryFile, case_.geometryTimeSet);
  }

  void parseVariable(const CaseLine& line, const std::string& key, std::string_view value) {
    static const std::pair<const char*, EnsightVariableKind> kRead[] = {
        {"scalar per node", EnsightVariableKind::ScalarPerNode},
        {"vector per node", EnsightVariableKind::VectorPerNode},
        {"scalar per element", EnsightVariableKind::ScalarPerElement},
        {"vector per element", EnsightVariableKind::VectorPerElement}};
    static const char* const kSkipped[] = {
        "constant per case",        "constant per case file",  "constant per part",        "tensor symm per node",
        "tensor asym per node",     "tensor symm per element", "tensor asym per element",  "scalar per measured node",
        "vector per measured node", "complex scalar per node", "complex vector per node",  "complex scalar per element",
        "complex vector per element"};
    for (const char* skipped : kSkipped)
      if (key == skipped) {
        note(line, "variable kind '" + key + "' skipped (vrf reads scalars and vectors per node or element)");
        return;
      }
    const auto kind = std::find_if(std::begin(kRead), std::end(kRead), [&](const auto& k) { return key == k.first; });
    if (kind == std::end(kRead)) fail(line, "unknown VARIABLE entry '" + shortText(key) + "'");
    std::vector<std::string> t = tokens(value, source_, lineName(line.number));
    // "<kind>: [ts] [fs] description filename"
    EnsightVariable variable;
    variable.kind = kind->second;
    variable.line = line.number;
    if (t.size() == 4) fail(line, "file sets (a file set number in a variable) are not supported");
    if (t.size() == 3) {
      if (!parseInteger(t[0])) fail(line, "expected a time set number, got '" + shortText(t[0]) + "'");
      variable.timeSet = timeSetNumber(line, t[0]);
    } else if (t.size() != 2) {
      fail(line, "expected \"[time set] description file\" after '" + key + ":'");
    }
    variable.name = t[t.size() - 2];
    variable.fileName = t[t.size() - 1];
    const bool pointKind =
        variable.kind == EnsightVariableKind::ScalarPerNode || variable.kind == EnsightVariableKind::VectorPerNode;
    const auto [earlier, inserted] = variableLines_.emplace(std::make_pair(variable.name, pointKind), line.number);
    if (!inserted)
      fail(line, "a second " + std::string(pointKind ? "per-node" : "per-element") + " variable named '" +
                     shortText(variable.name) + "' (line " + std::to_string(earlier->second) + ")");
    checkName(line, variable.fileName, variable.timeSet);
    case_.variables.push_back(std::move(variable));
  }

  int timeSetNumber(const CaseLine& line, const std::string& text) const {
    const std::optional<std::int64_t> number = parseInteger(text);
    if (!number || *number < 1 || *number > std::numeric_limits<int>::max())
      fail(line, "time set number '" + shortText(text) + "' is not a positive integer");
    return static_cast<int>(*number);
  }

  /// A name is checked once, as written: a wildcard run turns into digits only, so it cannot
  /// make a confined name leave the folder.
  void checkName(const CaseLine& line, const std::string& name, int timeSet) const {
    (void)substituteEnsightWildcards(name, 0, source_, lineName(line.number));
    if (name.find('*') != std::string::npos && timeSet == 0)
      fail(line, "file name '" + shortText(name) + "' has wildcards but no time set");
    (void)resolveCaseFile(case_.path, name, case_.allowOutside, lineName(line.number));
  }

  void parseTime(const CaseLine& line, const std::string& key, std::string_view value) {
    if (key == "time set") {
      const std::vector<std::string> t = tokens(value, source_, lineName(line.number));
      if (t.empty()) fail(line, "time set has no number");
      EnsightTimeSet set;
      set.number = timeSetNumber(line, t[0]);
      set.line = line.number;
      const auto [earlier, inserted] = timeSetIndex_.emplace(set.number, case_.timeSets.size());
      if (!inserted)
        fail(line, "time set " + std::to_string(set.number) + " is defined twice (line " +
                       std::to_string(case_.timeSets[earlier->second].line) + ")");
      case_.timeSets.push_back(std::move(set));
      return;
    }
    if (case_.timeSets.empty()) fail(line, "'" + key + "' before the first 'time set'");
    EnsightTimeSet& set = case_.timeSets.back();
    if (key == "number of steps") {
      const std::optional<std::int64_t> steps = parseInteger(value);
      // Each step needs a time value in this text, so more steps than characters cannot be right.
      if (!steps || *steps < 1 || static_cast<std::uint64_t>(*steps) > textSize_ || *steps > kMaxFileNumber)
        fail(line, "number of steps '" + shortText(value) + "' is not a positive integer that the file can list");
      set.steps = static_cast<std::uint64_t>(*steps);
    } else if (key == "filename start number" || key == "filename increment") {
      const std::optional<std::int64_t> number = parseInteger(value);
      if (!number || *number < -kMaxFileNumber || *number > kMaxFileNumber) fail(line, key + " '" + shortText(value) + "' is not an integer");
      (key == "filename start number" ? set.start : set.increment) = *number;
    } else if (key == "filename numbers") {
      for (const std::string& token : listTokens(line, value)) {
        const std::optional<std::int64_t> number = parseInteger(token);
        if (!number || *number < 0) fail(line, "filename number '" + shortText(token) + "' is not a non-negative integer");
        set.numbers.push_back(*number);
      }
    } else if (key == "time values") {
      for (const std::string& token : listTokens(line, value)) {
        const std::optional<double> time = parseReal(token);
        if (!time) fail(line, "time value '" + shortText(token) + "' is not a finite number");
        set.times.push_back(*time);
      }
    } else if (key == "filename numbers file" || key == "time values file") {
      fail(line, "'" + key + "' (lists in a separate file) is not supported; list them in the .case");
    } else {
      fail(line, "unknown TIME entry '" + shortText(key) + "'");
    }
  }

  /// A list's values: those after the colon, then those of every following line that is neither
  /// a section nor a "key: value" entry.
  std::vector<std::string> listTokens(const CaseLine& line, std::string_view value) {
    std::vector<std::string> out = tokens(value, source_, lineName(line.number));
    while (next_ < lines_.size() && !isSectionHeader(lines_[next_].text) &&
           lines_[next_].text.find(':') == std::string_view::npos) {
      std::vector<std::string> more = tokens(lines_[next_].text, source_, lineName(lines_[next_].number));
      out.insert(out.end(), more.begin(), more.end());
      ++next_;
    }
    return out;
  }

  void finish() {
    if (!formatSeen_) throwInputError(source_, "FORMAT", "no 'type: ensight gold' entry");
    if (case_.geometryFile.empty()) throwInputError(source_, "GEOMETRY", "no model entry (the geometry file)");
    for (const EnsightTimeSet& set : case_.timeSets) {
      const std::string place = "time set " + std::to_string(set.number) + " (" + lineName(set.line) + ")";
      if (set.steps == 0) throwInputError(source_, place, "no 'number of steps'");
      if (set.times.size() != set.steps)
        throwInputError(source_, place,
                        std::to_string(set.times.size()) + " time values for " + std::to_string(set.steps) + " steps");
      if (!set.numbers.empty() && set.numbers.size() != set.steps)
        throwInputError(source_, place,
                        std::to_string(set.numbers.size()) + " filename numbers for " + std::to_string(set.steps) +
                            " steps");
      if (set.numbers.empty()) {
        // start + (steps - 1) * increment is bounded by 2^31 + 2^62: no overflow; the sign is checked.
        const std::int64_t first = set.start;
        const std::int64_t last = set.start + static_cast<std::int64_t>(set.steps - 1) * set.increment;
        if (first < 0 || last < 0)
          throwInputError(source_, place, "filename numbers from start and increment become negative");
      }
    }
    const auto find = [&](int number) -> const EnsightTimeSet* {
      const auto it = timeSetIndex_.find(number);
      return it == timeSetIndex_.end() ? nullptr : &case_.timeSets[it->second];
    };
    const auto check = [&](int number, int line) {
      if (number != 0 && !find(number))
        throwInputError(source_, lineName(line), "time set " + std::to_string(number) + " is not defined in TIME");
    };
    check(case_.geometryTimeSet, case_.geometryLine);
    for (const EnsightVariable& v : case_.variables) check(v.timeSet, v.line);
    // vrf renders one frame per step: every transient file must follow the same times (each time
    // set compared once).
    const EnsightTimeSet* timeline = nullptr;
    std::set<int> agreeing;
    const auto same = [&](int number, int line) {
      const EnsightTimeSet* set = find(number);
      if (!set || agreeing.count(number)) return;
      if (!timeline) {
        timeline = set;
        agreeing.insert(number);
      } else if (set->times == timeline->times) {
        agreeing.insert(number);
      } else {
        throwInputError(source_, lineName(line),
                        "time set " + std::to_string(set->number) + " has other times than time set " +
                            std::to_string(timeline->number) + "; vrf needs one timeline for all files");
      }
    };
    same(case_.geometryTimeSet, case_.geometryLine);
    for (const EnsightVariable& v : case_.variables) same(v.timeSet, v.line);
  }

  std::vector<CaseLine> lines_;
  std::size_t next_ = 0;
  std::map<int, std::size_t> timeSetIndex_;                   ///< Time set number -> index.
  std::map<std::pair<std::string, bool>, int> variableLines_;  ///< (name, per node) -> line.
  std::string source_;
  std::uint64_t textSize_ = 0;
  bool formatSeen_ = false;
  EnsightCase case_;
};

}  // namespace

std::int64_t EnsightTimeSet::fileNumber(std::uint64_t step) const {
  if (!numbers.empty()) return numbers.at(step);
  return start + static_cast<std::int64_t>(step) * increment;
}

const EnsightTimeSet* EnsightCase::findTimeSet(int number) const {
  for (const EnsightTimeSet& set : timeSets)
    if (set.number == number) return &set;
  return nullptr;
}

namespace {

/// The time set that decides the steps: the first one a file uses (parse checked that all agree).
const EnsightTimeSet* timeline(const EnsightCase& c) {
  if (const EnsightTimeSet* set = c.findTimeSet(c.geometryTimeSet)) return set;
  for (const EnsightVariable& v : c.variables)
    if (const EnsightTimeSet* set = c.findTimeSet(v.timeSet)) return set;
  return nullptr;
}

}  // namespace

std::uint64_t EnsightCase::stepCount() const {
  const EnsightTimeSet* set = timeline(*this);
  return set ? set->steps : 1;
}

std::vector<double> EnsightCase::stepTimes() const {
  const EnsightTimeSet* set = timeline(*this);
  return set ? set->times : std::vector<double>{0.0};
}

namespace {

fs::path stepFile(const EnsightCase& c, const std::string& name, int timeSet, int line, std::uint64_t step) {
  const std::string source = c.path.string();
  if (step >= c.stepCount())
    throwInputError(source, "", "step " + std::to_string(step) + " requested, the case has " +
                                    std::to_string(c.stepCount()) + " steps");
  const EnsightTimeSet* set = c.findTimeSet(timeSet);
  const std::string place = lineName(line);
  const std::string resolved = set ? substituteEnsightWildcards(name, set->fileNumber(step), source, place) : name;
  return resolveCaseFile(c.path, resolved, c.allowOutside, place);
}

}  // namespace

fs::path EnsightCase::geometryPath(std::uint64_t step) const {
  return stepFile(*this, geometryFile, geometryTimeSet, geometryLine, step);
}

fs::path EnsightCase::variablePath(const EnsightVariable& variable, std::uint64_t step) const {
  return stepFile(*this, variable.fileName, variable.timeSet, variable.line, step);
}

std::vector<fs::path> EnsightCase::allFiles() const {
  // A short hostile .case can declare many steps and many variables: their product is bounded.
  constexpr std::uint64_t kMaxFiles = 1000000;
  if (saturatingProduct(stepCount(), variables.size() + 1) > kMaxFiles)
    throwInputError(path.string(), "", std::to_string(stepCount()) + " steps of " + std::to_string(variables.size() + 1) +
                                           " files each are more than the " + std::to_string(kMaxFiles) +
                                           " files vrf lists for a case");
  std::vector<fs::path> files;
  std::set<fs::path> seen;
  const auto add = [&](fs::path file) {
    if (seen.insert(file).second) files.push_back(std::move(file));
  };
  for (std::uint64_t step = 0; step < stepCount(); ++step) {
    add(geometryPath(step));
    for (const EnsightVariable& v : variables) add(variablePath(v, step));
  }
  return files;
}

std::string substituteEnsightWildcards(std::string_view pattern, std::int64_t number, std::string_view source,
                                       std::string_view place) {
  const std::size_t first = pattern.find('*');
  if (first == std::string_view::npos) return std::string(pattern);
  const std::size_t last = pattern.find_first_not_of('*', first);
  const std::size_t width = (last == std::string_view::npos ? pattern.size() : last) - first;
  if (last != std::string_view::npos && pattern.find('*', last) != std::string_view::npos)
    throwInputError(source, place, "file name '" + std::string(pattern) + "' has two runs of wildcards");
  std::string digits = std::to_string(number);
  if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
  return std::string(pattern.substr(0, first)) + digits +
         std::string(last == std::string_view::npos ? std::string_view{} : pattern.substr(last));
}

EnsightCase parseEnsightCase(std::string_view text, const fs::path& path, bool allowOutsidePieces) {
  return CaseParser(text, path, allowOutsidePieces).parse();
}

EnsightCase readEnsightCase(const fs::path& path, bool allowOutsidePieces) {
  return parseEnsightCase(readInputFile(path), path, allowOutsidePieces);
}

std::vector<double> listEnsightSteps(const fs::path& path) { return readEnsightCase(path).stepTimes(); }

}  // namespace vrf::io
