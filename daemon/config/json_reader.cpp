#include "daemon/config/json_reader.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ambd::config {
namespace {

std::string escape_pointer_token(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// Maps every value of a (syntactically valid) JSON text to the line it starts on. nlohmann's
// parser keeps no positions, so this small scanner walks the text once after it has parsed.
std::map<std::string, int> index_lines(std::string_view text) {
  struct Frame {
    bool object;
    std::string pointer;
    std::string key;
    std::size_t index = 0;
    bool expecting_key = true;
  };
  std::map<std::string, int> lines;
  std::vector<Frame> stack;
  int line = 1;
  auto value_pointer = [&]() -> std::string {
    if (stack.empty()) return "";
    const Frame& f = stack.back();
    return f.pointer + "/" + (f.object ? escape_pointer_token(f.key) : std::to_string(f.index));
  };
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == ':') {
      ++i;
    } else if (c == '"') {
      std::string s;
      ++i;
      while (i < text.size() && text[i] != '"') {
        if (text[i] == '\\' && i + 1 < text.size()) ++i;
        s += text[i++];
      }
      ++i;
      if (!stack.empty() && stack.back().object && stack.back().expecting_key) {
        stack.back().key = s;
        stack.back().expecting_key = false;
      } else {
        lines.emplace(value_pointer(), line);
      }
    } else if (c == '{' || c == '[') {
      std::string p = value_pointer();
      lines.emplace(p, line);
      stack.push_back(Frame{c == '{', p, {}, 0, true});
      ++i;
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
      ++i;
    } else if (c == ',') {
      if (!stack.empty()) {
        if (stack.back().object) {
          stack.back().expecting_key = true;
        } else {
          ++stack.back().index;
        }
      }
      ++i;
    } else {
      lines.emplace(value_pointer(), line);
      while (i < text.size() && text[i] != ',' && text[i] != '}' && text[i] != ']' &&
             text[i] != '\n' && text[i] != ' ') {
        ++i;
      }
    }
  }
  return lines;
}

std::string describe_range(Range r) {
  if (r.min == std::numeric_limits<double>::min()) {
    return "must be > 0" + (std::isinf(r.max) ? std::string() : " and <= " + format_number(r.max));
  }
  return "must be in [" + format_number(r.min) + ", " + format_number(r.max) + "]";
}

std::string describe(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

thread_local Schema* g_schema = nullptr;

// A range as docs/config.md states it.
std::string range_text(Range r) {
  const bool low = std::isfinite(r.min);
  const bool high = std::isfinite(r.max);
  if (r.min == std::numeric_limits<double>::min()) {
    return "> 0" + (high ? " and <= " + format_number(r.max) : std::string());
  }
  if (low && high) return format_number(r.min) + " .. " + format_number(r.max);
  if (low) return ">= " + format_number(r.min);
  if (high) return "<= " + format_number(r.max);
  return "";
}

std::string integer_range_text(long min, long max) {
  return std::to_string(min) + " .. " + std::to_string(max);
}

std::string choices_text(const std::vector<std::string>& choices) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "one of \"" : ", \"") + c + "\"";
  return list;
}

std::string in_quotes(const std::string& s) {
  return "\"" + s + "\"";
}

const nlohmann::json& empty_object() {
  static const nlohmann::json kEmpty = nlohmann::json::object();
  return kEmpty;
}

}  // namespace

SchemaRecording::SchemaRecording() : previous_(g_schema) {
  g_schema = &schema_;
}

SchemaRecording::~SchemaRecording() {
  g_schema = previous_;
}

std::string format_number(double value) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  return ec == std::errc{} ? std::string(buf, end) : std::to_string(value);
}

std::string JsonSource::where(const std::string& pointer) const {
  std::string p = pointer;
  while (true) {
    auto it = line_of_pointer.find(p);
    if (it != line_of_pointer.end()) return name + ":" + std::to_string(it->second) + ": ";
    if (p.empty()) break;
    p = p.substr(0, p.rfind('/'));
  }
  return name + ": ";
}

JsonSource parse_json(std::string_view text, std::string name) {
  JsonSource src;
  src.name = std::move(name);
  // "name:line:column: invalid JSON: why", at the 0-based byte offset.
  auto fail_at = [&](std::size_t byte, std::string why) {
    byte = std::min(byte, text.size());
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    throw ConfigError(src.name + ":" + std::to_string(line) + ":" +
                      std::to_string(byte - line_start + 1) + ": invalid JSON: " + why);
  };
  try {
    src.root = nlohmann::json::parse(text.begin(), text.end(), nullptr, true,
                                     /*ignore_comments=*/false);
  } catch (const nlohmann::json::parse_error& e) {
    // byte is the 1-based offset where parsing stopped.
    std::string msg = e.what();
    if (auto pos = msg.find("syntax error"); pos != std::string::npos) msg = msg.substr(pos);
    fail_at(e.byte == 0 ? 0 : e.byte - 1, msg);
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond a double ("1e400"): nlohmann names the number, not where it is.
    std::string msg = e.what();
    if (auto pos = msg.find("number overflow"); pos != std::string::npos) msg = msg.substr(pos);
    const std::size_t quote = msg.find('\'');
    const std::string number =
        quote == std::string::npos ? "" : msg.substr(quote + 1, msg.rfind('\'') - quote - 1);
    fail_at(number.empty() ? 0 : text.find(number), msg + " (beyond a double)");
  }
  src.line_of_pointer = index_lines(text);
  return src;
}

JsonSource load_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_json(text.str(), path);
}

std::string resolve_config_path(const JsonSource& from, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.empty() || p.is_absolute()) return path;
  return (std::filesystem::path(from.name).parent_path() / p).string();
}

ObjectReader::ObjectReader(const JsonSource& source, const nlohmann::json& value,
                           std::string pointer)
    : source_(&source), value_(&value), pointer_(std::move(pointer)) {
  if (!value.is_object()) fail_here("must be an object, got " + describe(value));
}

std::string ObjectReader::child_pointer(std::string_view key) const {
  return pointer_ + "/" + escape_pointer_token(key);
}

ReadTrace ObjectReader::child_trace(std::string_view key) const {
  ReadTrace t = trace_;
  t.path = t.path.empty() ? std::string(key) : t.path + "." + std::string(key);
  t.effective_pointer.append("/").append(escape_pointer_token(key));  // see ArrayReader::object
  return t;
}

ObjectReader ObjectReader::child(const nlohmann::json& value, std::string_view key) const {
  ObjectReader r(*source_, value, child_pointer(key));
  r.trace_ = child_trace(key);
  if (r.trace_.effective != nullptr) {
    // Once: a section read twice keeps what its first reader wrote.
    const nlohmann::ordered_json::json_pointer at(r.trace_.effective_pointer);
    if (!r.trace_.effective->contains(at))
      (*r.trace_.effective)[at] = nlohmann::ordered_json::object();
  }
  return r;
}

void ObjectReader::schema_section(std::string name) {
  trace_.section = std::move(name);
  trace_.path.clear();
}

void ObjectReader::record_effective(nlohmann::ordered_json& out) {
  trace_.effective = &out;
  trace_.effective_pointer.clear();
  out = nlohmann::ordered_json::object();
}

void ObjectReader::note(std::string_view key, std::string_view type, const std::string& rule,
                        const std::optional<std::string>& fallback, bool optional) const {
  if (g_schema == nullptr || trace_.section.empty()) return;
  auto& keys = (*g_schema)[trace_.section];
  const std::string path = child_trace(key).path;
  auto [it, added] = keys.try_emplace(path);
  if (added) it->second.order = keys.size();
  SchemaKey& k = it->second;
  if (!type.empty()) k.types.emplace(type);
  if (!rule.empty()) k.rules.insert(rule);
  if (fallback) k.defaults.insert(*fallback);
  k.optional = k.optional || optional;
}

void ObjectReader::put(std::string_view key, nlohmann::ordered_json value) const {
  if (trace_.effective == nullptr) return;
  if (value.is_number_float() && !std::isfinite(value.get<double>())) return;  // "none"
  (*trace_.effective)[nlohmann::ordered_json::json_pointer(child_trace(key).effective_pointer)] =
      std::move(value);
}

void ObjectReader::fail(std::string_view key, std::string_view rule) const {
  const std::string p = child_pointer(key);
  throw ConfigError(source_->where(p) + p + ": " + std::string(rule));
}

void ObjectReader::fail_here(std::string_view rule) const {
  throw ConfigError(source_->where(pointer_) + (pointer_.empty() ? "/" : pointer_) + ": " +
                    std::string(rule));
}

bool ObjectReader::has(std::string_view key) const {
  note(key, "", "", std::nullopt, true);
  return value_->contains(key);
}

const nlohmann::json& ObjectReader::require(std::string_view key) {
  auto it = value_->find(key);
  if (it == value_->end()) fail(key, "required key is missing");
  used_.emplace(key);
  return *it;
}

const nlohmann::json& ObjectReader::raw(std::string_view key) {
  const auto& v = require(key);
  note(key, "any", "", std::nullopt, false);
  put(key, nlohmann::ordered_json(v));
  return v;
}

double ObjectReader::number(std::string_view key, Range range) {
  const auto& v = require(key);
  if (!v.is_number()) fail(key, "must be a number, got " + describe(v));
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < range.min || d > range.max) {
    fail(key, describe_range(range) + ", got " + format_number(d));
  }
  note(key, "number", range_text(range), std::nullopt, false);
  put(key, d);
  return d;
}

double ObjectReader::number(std::string_view key, double fallback, Range range) {
  note(key, "number", range_text(range), format_number(fallback), true);
  if (has(key)) return number(key, range);
  put(key, fallback);
  return fallback;
}

long ObjectReader::integer(std::string_view key, long min, long max) {
  const auto& v = require(key);
  if (!v.is_number_integer()) fail(key, "must be an integer, got " + describe(v));
  const long n = v.get<long>();
  if (n < min || n > max) {
    fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                  std::to_string(n));
  }
  note(key, "integer", integer_range_text(min, max), std::nullopt, false);
  put(key, n);
  return n;
}

long ObjectReader::integer(std::string_view key, long fallback, long min, long max) {
  note(key, "integer", integer_range_text(min, max), std::to_string(fallback), true);
  if (has(key)) return integer(key, min, max);
  put(key, fallback);
  return fallback;
}

bool ObjectReader::boolean(std::string_view key) {
  const auto& v = require(key);
  if (!v.is_boolean()) fail(key, "must be true or false, got " + describe(v));
  note(key, "boolean", "", std::nullopt, false);
  put(key, v.get<bool>());
  return v.get<bool>();
}

bool ObjectReader::boolean(std::string_view key, bool fallback) {
  note(key, "boolean", "", fallback ? "true" : "false", true);
  if (has(key)) return boolean(key);
  put(key, fallback);
  return fallback;
}

std::string ObjectReader::string(std::string_view key) {
  const auto& v = require(key);
  if (!v.is_string()) fail(key, "must be a string, got " + describe(v));
  note(key, "string", "", std::nullopt, false);
  put(key, v.get<std::string>());
  return v.get<std::string>();
}

std::string ObjectReader::file_path(std::string_view key) {
  const std::string resolved = resolve_config_path(*source_, string(key));
  // The effective config names the file absolutely: it is valid wherever it is written.
  put(key, std::filesystem::absolute(resolved).lexically_normal().string());
  return resolved;
}

std::string ObjectReader::string(std::string_view key, std::string fallback) {
  note(key, "string", "", in_quotes(fallback), true);
  if (has(key)) return string(key);
  put(key, fallback);
  return fallback;
}

std::string ObjectReader::choice(std::string_view key, const std::vector<std::string>& choices) {
  std::string s = string(key);
  note(key, "", choices_text(choices), std::nullopt, false);
  for (const auto& c : choices) {
    if (c == s) return s;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
  fail(key, "must be one of " + list + ", got \"" + s + "\"");
}

std::string ObjectReader::choice(std::string_view key, const std::vector<std::string>& choices,
                                 std::string fallback) {
  note(key, "string", choices_text(choices), in_quotes(fallback), true);
  if (has(key)) return choice(key, choices);
  put(key, fallback);
  return fallback;
}

ObjectReader ObjectReader::object(std::string_view key) {
  const auto& v = require(key);
  note(key, "object", "", std::nullopt, false);
  return child(v, key);
}

ObjectReader ObjectReader::object_or_empty(std::string_view key) {
  note(key, "object", "", "{}", true);
  if (has(key)) return object(key);
  return child(empty_object(), key);
}

std::optional<ObjectReader> ObjectReader::optional_object(std::string_view key) {
  if (!has(key)) return std::nullopt;
  return object(key);
}

ObjectReader ObjectReader::object_or_file(std::string_view key, std::string_view wrapper) {
  const auto& v = require(key);
  note(key, "object or file path", "", std::nullopt, false);
  if (v.is_object()) return child(v, key);
  if (!v.is_string()) fail(key, "must be an object or the path of a file, got " + describe(v));
  auto file = std::make_shared<const JsonSource>(
      load_json_file(resolve_config_path(*source_, v.get<std::string>())));
  if (wrapper.empty()) {
    ObjectReader section(*file, file->root, "");
    section.owned_source_ = std::move(file);
    section.trace_ = child_trace(key);
    put(key, nlohmann::ordered_json::object());
    return section;
  }
  ObjectReader root(*file, file->root, "");
  (void)root.string("description", "");
  ObjectReader section = root.object(wrapper);
  root.finish();
  section.owned_source_ = std::move(file);
  section.trace_ = child_trace(key);  // the effective document holds the section inline
  put(key, nlohmann::ordered_json::object());
  return section;
}

ArrayReader ObjectReader::array(std::string_view key) {
  const auto& v = require(key);
  note(key, "array", "", std::nullopt, false);
  ArrayReader a(*source_, v, child_pointer(key));
  a.trace_ = child_trace(key);
  a.trace_.path += "[]";
  put(key, nlohmann::ordered_json::array());
  return a;
}

void ObjectReader::finish() const {
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    if (used_.find(it.key()) == used_.end()) {
      std::string known;
      for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
      fail(it.key(),
           "unknown key" + (known.empty() ? std::string() : " (known here: " + known + ")"));
    }
  }
}

std::string ObjectReader::dotted(std::string_view key) const {
  std::string path = pointer_.empty() ? std::string() : pointer_.substr(1);
  for (char& c : path) {
    if (c == '/') c = '.';
  }
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

void ObjectReader::refuse_renamed(std::string_view old_key, std::string_view new_name) const {
  if (value_->contains(old_key)) {
    fail(old_key, "`" + dotted(old_key) + "` is now " + std::string(new_name));
  }
}

ArrayReader::ArrayReader(const JsonSource& source, const nlohmann::json& value, std::string pointer)
    : source_(&source), value_(&value), pointer_(std::move(pointer)) {
  if (!value.is_array()) fail_here("must be an array, got " + describe(value));
}

void ArrayReader::fail(std::size_t index, std::string_view rule) const {
  const std::string p = pointer_ + "/" + std::to_string(index);
  throw ConfigError(source_->where(p) + p + ": " + std::string(rule));
}

void ArrayReader::fail_here(std::string_view rule) const {
  throw ConfigError(source_->where(pointer_) + pointer_ + ": " + std::string(rule));
}

void ArrayReader::note(std::string_view type, const std::string& rule) const {
  if (g_schema == nullptr || trace_.section.empty()) return;
  auto& keys = (*g_schema)[trace_.section];
  auto [it, added] = keys.try_emplace(trace_.path);
  if (added) it->second.order = keys.size();
  it->second.types.emplace(type);
  if (!rule.empty()) it->second.rules.insert(rule);
}

void ArrayReader::put(std::size_t index, nlohmann::ordered_json value) const {
  if (trace_.effective == nullptr) return;
  (*trace_.effective)[nlohmann::ordered_json::json_pointer(
      trace_.effective_pointer + "/" + std::to_string(index))] = std::move(value);
}

ObjectReader ArrayReader::object(std::size_t index) const {
  ObjectReader r(*source_, value_->at(index), pointer_ + "/" + std::to_string(index));
  note("object", "");
  r.trace_ = trace_;
  // Appended piece by piece: `s += "/" + std::to_string(i)` trips g++ 12's -Wrestrict false
  // positive at -O3 (the release build).
  r.trace_.effective_pointer.append("/").append(std::to_string(index));
  put(index, nlohmann::ordered_json::object());
  return r;
}

double ArrayReader::number(std::size_t index, Range range) const {
  const auto& v = value_->at(index);
  if (!v.is_number()) fail(index, "must be a number, got " + describe(v));
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < range.min || d > range.max) {
    fail(index, describe_range(range) + ", got " + format_number(d));
  }
  note("number", range_text(range));
  put(index, d);
  return d;
}

long ArrayReader::integer(std::size_t index, long min, long max) const {
  const auto& v = value_->at(index);
  if (!v.is_number_integer()) fail(index, "must be an integer, got " + describe(v));
  const long n = v.get<long>();
  if (n < min || n > max) {
    fail(index, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                    std::to_string(n));
  }
  note("integer", integer_range_text(min, max));
  put(index, n);
  return n;
}

}  // namespace ambd::config
