#pragma once
// Strict reading of JSON configs and scenarios: every key is typed and range-checked, unknown
// keys are errors, and every error names the file, the line, the key and the rule broken.
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace ambd::config {

/// A config or scenario that cannot be used. what() is the whole message for the user.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parsed JSON document with the line of every value, for error messages.
struct JsonSource {
  std::string name;  ///< file path (or a label for in-memory text)
  nlohmann::json root;
  std::map<std::string, int> line_of_pointer;  ///< JSON pointer -> 1-based line

  /// "name:line: " for the value at pointer (or its nearest ancestor that has a line).
  [[nodiscard]] std::string where(const std::string& pointer) const;
};

/// Parses text; a syntax error throws ConfigError with the line and column.
JsonSource parse_json(std::string_view text, std::string name);
/// Reads and parses a file; a missing file throws ConfigError.
JsonSource load_json_file(const std::string& path);

/// A path as written in a config, scenario or on the command line: absolute, relative to the
/// working directory if it exists there, else relative to the repository root (AMBD_SOURCE_DIR).
[[nodiscard]] std::string resolve_repo_path(const std::string& path);

/// Inclusive numeric range.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};
inline constexpr Range kPositive{std::numeric_limits<double>::min(),
                                 std::numeric_limits<double>::infinity()};
inline constexpr Range kNonNegative{0.0, std::numeric_limits<double>::infinity()};
inline constexpr Range kAnyFinite{};

class ArrayReader;

/// Reads one JSON object. Each accessor marks its key used; finish() rejects the rest.
class ObjectReader {
 public:
  ObjectReader(const JsonSource& source, const nlohmann::json& value, std::string pointer);

  [[nodiscard]] bool has(std::string_view key) const;

  [[nodiscard]] double number(std::string_view key, Range range = kAnyFinite);
  [[nodiscard]] double number(std::string_view key, double fallback, Range range = kAnyFinite);
  [[nodiscard]] long integer(std::string_view key, long min, long max);
  [[nodiscard]] long integer(std::string_view key, long fallback, long min, long max);
  [[nodiscard]] bool boolean(std::string_view key);
  [[nodiscard]] bool boolean(std::string_view key, bool fallback);
  [[nodiscard]] std::string string(std::string_view key);
  [[nodiscard]] std::string string(std::string_view key, std::string fallback);
  /// A string that must be one of choices.
  [[nodiscard]] std::string choice(std::string_view key, const std::vector<std::string>& choices);
  [[nodiscard]] std::string choice(std::string_view key, const std::vector<std::string>& choices,
                                   std::string fallback);
  [[nodiscard]] ObjectReader object(std::string_view key);
  [[nodiscard]] std::optional<ObjectReader> optional_object(std::string_view key);
  /// A section written inline or as the path of a JSON file (resolve_repo_path) holding it;
  /// with wrapper non-empty the file is {"description", wrapper: {...}} and the section is
  /// its wrapper member. The reader keeps the file it loaded alive.
  [[nodiscard]] ObjectReader object_or_file(std::string_view key, std::string_view wrapper = {});
  [[nodiscard]] ArrayReader array(std::string_view key);
  /// The raw value (for sections read elsewhere); marks the key used.
  [[nodiscard]] const nlohmann::json& raw(std::string_view key);

  /// Throws ConfigError naming the first key that no accessor asked for.
  void finish() const;

  /// A key of an older schema: present, it throws "`old` is now new_name" (old as a dotted
  /// path from the document's root), so an old file fails clearly rather than silently.
  void refuse_renamed(std::string_view old_key, std::string_view new_name) const;
  /// The dotted path of key from the document's root ("loop.stuck_samples").
  [[nodiscard]] std::string dotted(std::string_view key) const;

  /// Throws ConfigError "file:line: /pointer/key: rule".
  [[noreturn]] void fail(std::string_view key, std::string_view rule) const;
  [[noreturn]] void fail_here(std::string_view rule) const;

  [[nodiscard]] const std::string& pointer() const { return pointer_; }
  [[nodiscard]] const JsonSource& source() const { return *source_; }
  [[nodiscard]] const nlohmann::json& value() const { return *value_; }

 private:
  const nlohmann::json& require(std::string_view key);
  [[nodiscard]] std::string child_pointer(std::string_view key) const;

  std::shared_ptr<const JsonSource> owned_source_;  ///< a file object_or_file loaded
  const JsonSource* source_;
  const nlohmann::json* value_;
  std::string pointer_;
  std::set<std::string, std::less<>> used_;
};

/// Reads one JSON array element by element.
class ArrayReader {
 public:
  ArrayReader(const JsonSource& source, const nlohmann::json& value, std::string pointer);
  [[nodiscard]] std::size_t size() const { return value_->size(); }
  [[nodiscard]] ObjectReader object(std::size_t index) const;
  [[nodiscard]] double number(std::size_t index, Range range = kAnyFinite) const;
  [[nodiscard]] long integer(std::size_t index, long min, long max) const;
  [[noreturn]] void fail(std::size_t index, std::string_view rule) const;
  [[noreturn]] void fail_here(std::string_view rule) const;

 private:
  const JsonSource* source_;
  const nlohmann::json* value_;
  std::string pointer_;
};

/// Formats a double the way errors and summaries print it (shortest round-trip form).
[[nodiscard]] std::string format_number(double value);

}  // namespace ambd::config
