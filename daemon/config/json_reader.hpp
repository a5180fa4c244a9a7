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

/// A path written inside a config or scenario file (from): as written if absolute, else
/// relative to the folder of that file (from.name), so that a config finds the files it names
/// wherever it is installed and whatever the working directory. Text parsed from memory has
/// no folder: its relative paths stay relative to the working directory. Paths given on the
/// command line are used as given (relative to the working directory).
[[nodiscard]] std::string resolve_config_path(const JsonSource& from, const std::string& path);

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

/// One key the readers asked for, as docs/config.md lists it (SchemaRecording).
struct SchemaKey {
  std::size_t order = 0;           ///< when it was first asked for
  std::set<std::string> types;     ///< "number", "integer", "boolean", "string", ...
  std::set<std::string> rules;     ///< ranges and choices
  std::set<std::string> defaults;  ///< the fallbacks the readers gave
  bool optional = false;           ///< read with a fallback, or asked whether it is there
};
/// Section name -> dotted path in it ("limiter.current_limit_A", "windows[].name") -> key.
using Schema = std::map<std::string, std::map<std::string, SchemaKey>>;

/// While one is alive, every reader of a named section (ObjectReader::schema_section) on this
/// thread records the keys it is asked for: the schema as the readers themselves apply it,
/// for `ambd config --schema` (docs/config.md). Nests: the innermost one records.
class SchemaRecording {
 public:
  SchemaRecording();
  ~SchemaRecording();
  SchemaRecording(const SchemaRecording&) = delete;
  SchemaRecording& operator=(const SchemaRecording&) = delete;
  [[nodiscard]] const Schema& schema() const { return schema_; }

 private:
  Schema schema_;
  Schema* previous_;
};

/// Where a reader's keys go besides its caller: the schema section and path they are
/// documented under, and the effective document (`ambd config --effective`) with this
/// object's place in it. Children inherit it, one level down.
struct ReadTrace {
  std::string section;  ///< empty: not documented
  std::string path;     ///< dotted, "[]" for an array's elements
  nlohmann::ordered_json* effective = nullptr;
  std::string effective_pointer;  ///< JSON pointer of this value in *effective
};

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
  /// An optional section whose absence means its defaults: absent, a reader of an empty
  /// object (so the defaults are documented and written out all the same).
  [[nodiscard]] ObjectReader object_or_empty(std::string_view key);
  /// A required string naming a file, resolved against this reader's file (resolve_config_path);
  /// the effective config gets it absolute.
  [[nodiscard]] std::string file_path(std::string_view key);
  /// A section written inline or as the path of a JSON file (resolve_config_path: relative to this
  /// file) holding it; with wrapper non-empty the file is {"description", wrapper: {...}} and the
  /// section is its wrapper member. The reader keeps the file it loaded alive.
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

  /// Documents the keys read from here on under section name (docs/config.md), their paths
  /// starting again at this object (a section the daemon config and a scenario share, a
  /// file's root).
  void schema_section(std::string name);
  /// Writes every value read from here on, fallbacks included, into out at this object's
  /// place: the effective document (`ambd config --effective`).
  void record_effective(nlohmann::ordered_json& out);

  /// Throws ConfigError "file:line: /pointer/key: rule".
  [[noreturn]] void fail(std::string_view key, std::string_view rule) const;
  [[noreturn]] void fail_here(std::string_view rule) const;

  [[nodiscard]] const std::string& pointer() const { return pointer_; }
  [[nodiscard]] const JsonSource& source() const { return *source_; }
  [[nodiscard]] const nlohmann::json& value() const { return *value_; }

 private:
  const nlohmann::json& require(std::string_view key);
  [[nodiscard]] std::string child_pointer(std::string_view key) const;
  [[nodiscard]] ReadTrace child_trace(std::string_view key) const;
  [[nodiscard]] ObjectReader child(const nlohmann::json& value, std::string_view key) const;
  // Records key in the schema (type empty: only asked whether it is there) and, with a
  // value, in the effective document.
  void note(std::string_view key, std::string_view type, const std::string& rule,
            const std::optional<std::string>& fallback, bool optional) const;
  void put(std::string_view key, nlohmann::ordered_json value) const;

  friend class ArrayReader;
  ReadTrace trace_;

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
  friend class ObjectReader;
  void note(std::string_view type, const std::string& rule) const;
  void put(std::size_t index, nlohmann::ordered_json value) const;

  ReadTrace trace_;
  const JsonSource* source_;
  const nlohmann::json* value_;
  std::string pointer_;
};

/// Formats a double the way errors and summaries print it (shortest round-trip form).
[[nodiscard]] std::string format_number(double value);

}  // namespace ambd::config
