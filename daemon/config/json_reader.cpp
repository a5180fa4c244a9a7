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

}  // namespace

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
  try {
    src.root = nlohmann::json::parse(text.begin(), text.end(), nullptr, true,
                                     /*ignore_comments=*/false);
  } catch (const nlohmann::json::parse_error& e) {
    // byte is the 1-based offset where parsing stopped: turn it into line and column.
    const std::size_t byte = e.byte == 0 ? 0 : std::min<std::size_t>(e.byte - 1, text.size());
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    std::string msg = e.what();
    if (auto pos = msg.find("syntax error"); pos != std::string::npos) msg = msg.substr(pos);
    throw ConfigError(src.name + ":" + std::to_string(line) + ":" +
                      std::to_string(byte - line_start + 1) + ": invalid JSON: " + msg);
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

std::string resolve_repo_path(const std::string& path) {
  if (path.empty() || path.front() == '/' || std::filesystem::exists(path)) return path;
  return std::string(AMBD_SOURCE_DIR) + "/" + path;
}

ObjectReader::ObjectReader(const JsonSource& source, const nlohmann::json& value,
                           std::string pointer)
    : source_(&source), value_(&value), pointer_(std::move(pointer)) {
  if (!value.is_object()) fail_here("must be an object, got " + describe(value));
}

std::string ObjectReader::child_pointer(std::string_view key) const {
  return pointer_ + "/" + escape_pointer_token(key);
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
  return value_->contains(key);
}

const nlohmann::json& ObjectReader::require(std::string_view key) {
  auto it = value_->find(key);
  if (it == value_->end()) fail(key, "required key is missing");
  used_.emplace(key);
  return *it;
}

const nlohmann::json& ObjectReader::raw(std::string_view key) {
  return require(key);
}

double ObjectReader::number(std::string_view key, Range range) {
  const auto& v = require(key);
  if (!v.is_number()) fail(key, "must be a number, got " + describe(v));
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < range.min || d > range.max) {
    fail(key, describe_range(range) + ", got " + format_number(d));
  }
  return d;
}

double ObjectReader::number(std::string_view key, double fallback, Range range) {
  if (!has(key)) return fallback;
  return number(key, range);
}

long ObjectReader::integer(std::string_view key, long min, long max) {
  const auto& v = require(key);
  if (!v.is_number_integer()) fail(key, "must be an integer, got " + describe(v));
  const long n = v.get<long>();
  if (n < min || n > max) {
    fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                  std::to_string(n));
  }
  return n;
}

long ObjectReader::integer(std::string_view key, long fallback, long min, long max) {
  if (!has(key)) return fallback;
  return integer(key, min, max);
}

bool ObjectReader::boolean(std::string_view key) {
  const auto& v = require(key);
  if (!v.is_boolean()) fail(key, "must be true or false, got " + describe(v));
  return v.get<bool>();
}

bool ObjectReader::boolean(std::string_view key, bool fallback) {
  if (!has(key)) return fallback;
  return boolean(key);
}

std::string ObjectReader::string(std::string_view key) {
  const auto& v = require(key);
  if (!v.is_string()) fail(key, "must be a string, got " + describe(v));
  return v.get<std::string>();
}

std::string ObjectReader::string(std::string_view key, std::string fallback) {
  if (!has(key)) return fallback;
  return string(key);
}

std::string ObjectReader::choice(std::string_view key, const std::vector<std::string>& choices) {
  std::string s = string(key);
  for (const auto& c : choices) {
    if (c == s) return s;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
  fail(key, "must be one of " + list + ", got \"" + s + "\"");
}

std::string ObjectReader::choice(std::string_view key, const std::vector<std::string>& choices,
                                 std::string fallback) {
  if (!has(key)) return fallback;
  return choice(key, choices);
}

ObjectReader ObjectReader::object(std::string_view key) {
  const auto& v = require(key);
  return ObjectReader(*source_, v, child_pointer(key));
}

std::optional<ObjectReader> ObjectReader::optional_object(std::string_view key) {
  if (!has(key)) return std::nullopt;
  return object(key);
}

ObjectReader ObjectReader::object_or_file(std::string_view key, std::string_view wrapper) {
  const auto& v = require(key);
  if (v.is_object()) return ObjectReader(*source_, v, child_pointer(key));
  if (!v.is_string()) fail(key, "must be an object or the path of a file, got " + describe(v));
  auto file =
      std::make_shared<const JsonSource>(load_json_file(resolve_repo_path(v.get<std::string>())));
  if (wrapper.empty()) {
    ObjectReader section(*file, file->root, "");
    section.owned_source_ = std::move(file);
    return section;
  }
  ObjectReader root(*file, file->root, "");
  (void)root.string("description", "");
  ObjectReader section = root.object(wrapper);
  root.finish();
  section.owned_source_ = std::move(file);
  return section;
}

ArrayReader ObjectReader::array(std::string_view key) {
  const auto& v = require(key);
  return ArrayReader(*source_, v, child_pointer(key));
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

ObjectReader ArrayReader::object(std::size_t index) const {
  return ObjectReader(*source_, value_->at(index), pointer_ + "/" + std::to_string(index));
}

double ArrayReader::number(std::size_t index, Range range) const {
  const auto& v = value_->at(index);
  if (!v.is_number()) fail(index, "must be a number, got " + describe(v));
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < range.min || d > range.max) {
    fail(index, describe_range(range) + ", got " + format_number(d));
  }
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
  return n;
}

}  // namespace ambd::config
