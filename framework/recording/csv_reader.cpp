#include "selfmotion/recording/csv_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "selfmotion/recording/csv_format.hpp"

namespace selfmotion::recording {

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

// The sample every row starts from, after the header was checked: the type's fixed columns,
// then (a ControllerStatus only) one column per diagnostic, whose names the prototype takes.
template <class T>
T prototype_from_header(const std::string& line, const std::string& path) {
  std::string expected = csv_header<T>();
  expected.pop_back();  // its newline
  T prototype{};
  if constexpr (std::is_same_v<T, msg::ControllerStatus>) {
    if (line.compare(0, expected.size(), expected) == 0 && (line.size() == expected.size() || line[expected.size()] == ',')) {
      std::string_view rest = std::string_view(line).substr(expected.size());
      while (!rest.empty()) {
        rest.remove_prefix(1);  // the ','
        const std::size_t comma = rest.find(',');
        const std::string_view name = rest.substr(0, comma);
        const std::size_t k = prototype.diagnostic_count;
        if (k == kStatusDiagnostics)
          throw std::runtime_error(path + ":1: more than " + std::to_string(kStatusDiagnostics) + " diagnostic columns");
        if (name.empty() || name.size() >= sizeof(prototype.diagnostics[k].name))
          throw std::runtime_error(path + ":1: diagnostic column " + std::to_string(k) + ": expected a name of 1-" +
                                   std::to_string(sizeof(prototype.diagnostics[k].name) - 1) + " characters, got '" +
                                   std::string(name) + "'");
        std::memcpy(prototype.diagnostics[k].name, name.data(), name.size());
        prototype.diagnostic_count = static_cast<std::uint32_t>(k + 1);
        rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma);
      }
      return prototype;
    }
  }
  if (line != expected) {
    throw std::runtime_error(path + ":1: expected the recorder's header '" + expected.substr(0, 60) +
                             "...', got '" + line.substr(0, 60) + "...'");
  }
  return prototype;
}

}  // namespace

template <class T>
std::vector<T> read_csv_file(const std::string& path) {
  std::vector<T> out;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  const T prototype = prototype_from_header<T>(line, path);
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    T sample = prototype;
    RowReader reader(line, path + ":" + std::to_string(number));
    visit(reader, sample);
    reader.end_row();
    out.push_back(sample);
  }
  return out;
}

template std::vector<msg::JointState> read_csv_file<msg::JointState>(const std::string&);
template std::vector<msg::JointCommand> read_csv_file<msg::JointCommand>(const std::string&);
template std::vector<msg::CartesianReference> read_csv_file<msg::CartesianReference>(const std::string&);
template std::vector<msg::DistanceReport> read_csv_file<msg::DistanceReport>(const std::string&);
template std::vector<msg::ControllerStatus> read_csv_file<msg::ControllerStatus>(const std::string&);
template std::vector<msg::SimTruth> read_csv_file<msg::SimTruth>(const std::string&);
template std::vector<msg::Health> read_csv_file<msg::Health>(const std::string&);

}  // namespace selfmotion::recording
