#include "recording.hpp"

#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "csv_format.hpp"

namespace selfmotion::viewer {

namespace {

// The recorder's visitor run backwards: each field it names is parsed from the next column
// and written into the sample (visit() passes the sample's own members).
class RowReader {
 public:
  RowReader(std::string_view line, std::string where) : line_(line), where_(std::move(where)) {}

  template <class T>
  void field(const char*, const char* name, const T& value) {
    const std::string_view cell = next(name);
    T& out = const_cast<T&>(value);
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::uint8_t>) {
      unsigned v = 0;
      parse(cell, v, name);
      out = static_cast<T>(v);
    } else {
      parse(cell, out, name);
    }
  }
  void text(const char*, const char* name, const char* value, std::size_t max) {
    const std::string_view cell = next(name);
    char* out = const_cast<char*>(value);
    const std::size_t n = std::min(cell.size(), max - 1);
    std::memcpy(out, cell.data(), n);
    out[n] = '\0';
  }
  void end_row() {
    if (pos_ < line_.size()) throw std::runtime_error(where_ + ": more columns than the header names");
  }

 private:
  std::string_view next(const char* name) {
    if (pos_ > line_.size()) throw std::runtime_error(where_ + ": expected a value for '" + name + "', got the end of the row");
    const std::size_t comma = line_.find(',', pos_);
    const std::size_t end = comma == std::string_view::npos ? line_.size() : comma;
    const std::string_view cell = line_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return cell;
  }
  template <class T>
  void parse(std::string_view cell, T& out, const char* name) {
    const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), out);
    if (r.ec != std::errc() || r.ptr != cell.data() + cell.size()) {  // from_chars also reads inf and nan
      throw std::runtime_error(where_ + ": column '" + name + "': expected a number, got '" + std::string(cell) + "'");
    }
  }

  std::string_view line_;
  std::string where_;
  std::size_t pos_ = 0;
};

template <class T>
void load_file(const std::filesystem::path& file, std::vector<T>& out) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::string line;
  std::getline(in, line);
  std::string expected = recorder::csv_header<T>();
  expected.pop_back();  // its newline
  if (line != expected) {
    throw std::runtime_error(file.string() + ":1: expected the recorder's header '" + expected.substr(0, 60) +
                             "...', got '" + line.substr(0, 60) + "...'");
  }
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    T sample{};
    RowReader reader(line, file.string() + ":" + std::to_string(number));
    recorder::visit(reader, sample);
    reader.end_row();
    out.push_back(sample);
  }
}

}  // namespace

Recording load_recording(const std::string& dir) {
  const std::filesystem::path d(dir);
  if (!std::filesystem::is_directory(d)) throw std::runtime_error("'" + dir + "': expected a recorder folder, got no folder");
  Recording r;
  if (!std::filesystem::exists(d / "joint_state.csv") && std::filesystem::exists(d / "recording.mcap")) {
    return load_mcap_recording((d / "recording.mcap").string());
  }
  if (!std::filesystem::exists(d / "joint_state.csv")) {
    throw std::runtime_error("'" + dir + "': expected joint_state.csv or recording.mcap (a recorder folder), got neither");
  }
  load_file(d / "joint_state.csv", r.joint_state);
  if (r.joint_state.empty()) throw std::runtime_error((d / "joint_state.csv").string() + ": expected rows, got only the header");
  if (std::filesystem::exists(d / "distance.csv")) load_file(d / "distance.csv", r.distance);
  if (std::filesystem::exists(d / "status.csv")) load_file(d / "status.csv", r.status);
  if (std::filesystem::exists(d / "reference.csv")) load_file(d / "reference.csv", r.reference);
  return r;
}

std::int64_t Recording::t_begin_ns() const { return joint_state.front().stamp.time_ns; }
std::int64_t Recording::t_end_ns() const { return joint_state.back().stamp.time_ns; }

}  // namespace selfmotion::viewer
