// recorder: writes every signal it is wired to as CSV, one file per input port, into a run folder.
//
// Ports (all optional inputs; only connected ones get a file <output_dir>/<port>.csv):
//   joint_state (JointState), command (JointCommand), reference (CartesianReference),
//   distance (DistanceReport), status (ControllerStatus), truth (SimTruth), health (Health)
// Columns: time_ns, cycle (the sample's stamp), then every field flattened: the framework's
//   recording format (selfmotion/recording/csv_format.hpp), which the viewer's replay reads back.
// Params:  output_dir (created if missing), decimation (keep every Nth sample of each port),
//          mcap (also write <output_dir>/recording.mcap: mcap_recording.hpp), urdf (joint names, /tf).
// Trigger: `trigger: [every connected input]`, `dispatch: thread`: the step runs on the node's own
//   thread and takes every waiting sample (take_each), so DDS delivery never waits on the disk.
//   Wire the connections with a deep history (`qos: {depth: 1000}`) so that a late wake-up at
//   1 kHz loses nothing; a shallower one is warned about at configure.
// Writing is buffered (1 MiB per file); deactivate takes what is left, flushes and closes.
// Not in the real-time loop: it may block on the disk, which only delays its own thread.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <type_traits>
#include <vector>

#include "mcap_recording.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/recording/csv_format.hpp"
#include "selfmotion/runtime/component.hpp"

namespace selfmotion::components {

namespace {

constexpr std::size_t kFileBuffer = 1 << 20;
constexpr std::int32_t kWarnDepth = 16;

class PortLog {
 public:
  virtual ~PortLog() = default;
  virtual const std::string& port() const = 0;
  virtual std::string open(const std::filesystem::path& dir, std::int64_t decimation) = 0;
  virtual void drain() = 0;
  // Also writes every sample that gets a CSV row to the MCAP file (its channels added here).
  virtual void record_to(recorder::McapRecording& mcap) = 0;
  // Flushes and closes; the summary line for the log, or the write error.
  virtual std::string close(bool& ok) = 0;
  // Samples missing between two that were taken (cycle numbers not consecutive): lost from a
  // queue too shallow. Health samples are not per cycle: 0.
  virtual std::uint64_t gaps() const = 0;
};

template <class T>
class TypedLog final : public PortLog {
 public:
  explicit TypedLog(InputPort<T>* input) : input_(input) {}
  ~TypedLog() override {
    bool ok;
    close(ok);
  }
  const std::string& port() const override { return input_->spec().name; }
  std::uint64_t gaps() const override { return std::is_same_v<T, msg::Health> ? 0 : gaps_; }

  std::string open(const std::filesystem::path& dir, std::int64_t decimation) override {
    path_ = dir / (port() + ".csv");
    decimation_ = static_cast<std::uint64_t>(decimation);
    file_ = std::fopen(path_.c_str(), "w");
    if (!file_) return "cannot open '" + path_.string() + "' for writing: " + std::strerror(errno);
    buffer_ = std::make_unique_for_overwrite<char[]>(kFileBuffer);  // not zeroed: its pages stay untouched until written
    std::setvbuf(file_, buffer_.get(), _IOFBF, kFileBuffer);
    header_written_ = false;  // with the first sample: a ControllerStatus names columns after it
    return {};
  }

  void drain() override {
    if (!file_) return;
    input_->take_each(scratch_, [this](const T& m) {
      if (last_cycle_ && m.stamp.cycle != *last_cycle_ + 1) ++gaps_;
      last_cycle_ = m.stamp.cycle;
      if (taken_++ % decimation_ != 0) return;
      if (!header_written_) write_header(m);
      if constexpr (std::is_same_v<T, msg::ControllerStatus>) {
        aligned_ = m;
        recording::align_diagnostics(layout_, aligned_);
        recording::csv_row(row_, aligned_);
      } else {
        recording::csv_row(row_, m);
      }
      std::fwrite(row_.data(), 1, row_.size(), file_);
      ++rows_;
      if (mcap_) mcap_->write(channels_, m);
    });
  }

  void record_to(recorder::McapRecording& mcap) override {
    mcap_ = &mcap;
    mcap.add_port<T>(port(), channels_);
  }

  std::string close(bool& ok) override {
    ok = true;
    if (!file_) return {};
    if (!header_written_) write_header(T{});  // no sample: the type's fixed columns
    ok = std::fflush(file_) == 0 && !std::ferror(file_);
    const int err = errno;
    ok = (std::fclose(file_) == 0) && ok;
    file_ = nullptr;
    buffer_.reset();
    if (!ok) return "writing '" + path_.string() + "' failed: " + std::strerror(err);
    return port() + ": " + std::to_string(taken_) + " samples, " + std::to_string(rows_) + " rows, " +
           std::to_string(gaps_) + " cycle gaps -> " + path_.string();
  }

 private:
  InputPort<T>* input_;
  // Once per file (allocates; the first sample of a port, or close).
  void write_header(const T& first) {
    const std::string header = recording::csv_header(first);
    std::fwrite(header.data(), 1, header.size(), file_);
    if constexpr (std::is_same_v<T, msg::ControllerStatus>) layout_ = first;
    header_written_ = true;
  }

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  bool header_written_ = false;
  T layout_{}, aligned_{};  // ControllerStatus: the file's diagnostic columns; a row brought to them
  std::unique_ptr<char[]> buffer_;
  T scratch_{};
  recording::RowWriter row_;
  std::uint64_t decimation_ = 1, taken_ = 0, rows_ = 0, gaps_ = 0;
  std::optional<std::uint64_t> last_cycle_;
  recorder::McapRecording* mcap_ = nullptr;
  std::uint16_t channels_[3] = {};
};

}  // namespace

class Recorder final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("recorder", PluginKind::kComponent, "writes every wired signal as CSV, one file per port")
        .observer()  // it may record the simulator's ground truth: it feeds no node
        .input<msg::JointState>("joint_state", "joint states", false)
        .input<msg::JointCommand>("command", "joint commands", false)
        .input<msg::CartesianReference>("reference", "Cartesian references", false)
        .input<msg::DistanceReport>("distance", "distance reports", false)
        .input<msg::ControllerStatus>("status", "controller status", false)
        .input<msg::SimTruth>("truth", "simulator ground truth", false)
        .input<msg::Health>("health", "health counters", false)
        .param_string("output_dir", std::string("recordings/run"), {},
                      "folder of the CSV files, created if missing, relative to the working directory; files in it "
                      "are overwritten")
        .param_int("decimation", 1, 1, 1000000, "write every Nth sample of each port (1: all)")
        .param_int("drain_every", 1, 1, 1000,
                   "take the waiting samples every Nth step (1: every step); the connections must keep N "
                   "steps' samples (configure refuses one that keeps fewer than N)")
        .param_bool("mcap", false, "also write <output_dir>/recording.mcap (ROS /joint_states and /tf, every port as CDR)")
        .param_string("urdf", "", {},
                      "the arm, for the MCAP file's joint names and /tf (relative: to the graph's folder; validate "
                      "opens and parses it); empty: no /joint_states, no /tf")
        .from_section("robot.urdf")
        .rule(file_rules::urdf_file_rule("urdf"))
        .build();
  }

  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    logger_ = ctx.logger();
    drain_every_ = static_cast<std::uint64_t>(ctx.params().get_int("drain_every"));
    too_shallow_.clear();
    add<msg::JointState>(ctx, "joint_state");
    add<msg::JointCommand>(ctx, "command");
    add<msg::CartesianReference>(ctx, "reference");
    add<msg::DistanceReport>(ctx, "distance");
    add<msg::ControllerStatus>(ctx, "status");
    add<msg::SimTruth>(ctx, "truth");
    add<msg::Health>(ctx, "health");
    if (logs_.empty()) logger_->warn("no input is connected: nothing to record");
    if (!too_shallow_.empty()) return Status::Invalid(too_shallow_);

    // A folder that cannot be written is the graph's bad input (exit 2), found here before the
    // first cycle, not a failure of the run.
    const std::filesystem::path dir = ctx.params().get_string("output_dir");
    std::error_code ec;
    if (dir.empty()) return Status::Invalid("output_dir: empty path");
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) {
      return Status::Invalid("output_dir '" + dir.string() + "': exists and is not a directory");
    }
    std::filesystem::create_directories(dir, ec);
    if (ec) return Status::Invalid("output_dir '" + dir.string() + "': cannot create: " + ec.message());
    for (auto& log : logs_) {
      if (std::string e = log->open(dir, ctx.params().get_int("decimation")); !e.empty()) {
        return Status::Invalid("output_dir: " + e);
      }
    }
    if (ctx.params().get_bool("mcap")) {
      if (Status s = open_mcap(ctx, dir); !s.ok()) return s;
    }
    logger_->info("recording {} port(s) into '{}'", logs_.size(), dir.string());
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    // Every Nth step: the same samples, in the same order, in fewer takes (each take of a
    // queue ends with one that finds it empty).
    if (++steps_ % drain_every_ != 0) return StepResult::kOk;
    for (auto& log : logs_) log->drain();
    return StepResult::kOk;
  }

  Status deactivate() override {
    // Samples that arrived after the last step are still in the readers.
    for (auto& log : logs_) log->drain();
    std::uint64_t gaps = 0;
    for (const auto& log : logs_) gaps += log->gaps();
    // A recording with holes is not the run: say so in the summary.
    ctx_->report(ctx_->node_name() + ".cycle_gaps", static_cast<std::int64_t>(gaps));
    if (gaps > 0) logger_->warn("{} sample(s) lost before they were recorded: deepen the inputs' queues", gaps);
    return close_all();
  }

  Status cleanup() override {
    Status s = close_all();
    logs_.clear();
    mcap_.reset();
    return s;
  }

 private:
  template <class T>
  void add(Context& ctx, const std::string& name) {
    InputPort<T>* input = ctx.input<T>(name);
    if (!input->connected()) return;
    const auto depth = input->history_depth();
    // Taken every Nth step, a queue must hold at least N samples, or it overflows between takes.
    if (depth && static_cast<std::uint64_t>(*depth) < drain_every_ && too_shallow_.empty()) {
      too_shallow_ = "drain_every (" + std::to_string(drain_every_) + "): input '" + name + "' keeps only " +
                     std::to_string(*depth) + " sample(s), fewer than one take's; wire it with qos: {depth: " +
                     std::to_string(std::max<std::uint64_t>(1000, drain_every_)) + "}";
    }
    if (depth && *depth < kWarnDepth) {
      logger_->warn("input '{}' keeps only {} sample(s): a late wake-up loses samples; wire it with "
                    "qos: {{depth: 1000}}", name, *depth);
    }
    logs_.push_back(std::make_unique<TypedLog<T>>(input));
  }

  Status open_mcap(Context& ctx, const std::filesystem::path& dir) {
    std::shared_ptr<const arm::ArmModel> model;
    const std::string& urdf = ctx.params().get_string("urdf");
    if (!urdf.empty()) {
      try {
        model = std::make_shared<const arm::ArmModel>(arm::ArmModel::from_urdf_file(ctx.resolve_path(urdf)));
      } catch (const std::exception& e) {
        return Status::Invalid(std::string("urdf: ") + e.what());
      }
    } else if (ctx.input<msg::JointState>("joint_state")->connected()) {
      logger_->warn("mcap: no urdf (and no robot section): the MCAP file has no /joint_states and no /tf");
    }
    mcap_ = std::make_unique<recorder::McapRecording>(std::move(model));
    if (std::string e = mcap_->open((dir / "recording.mcap").string()); !e.empty()) {
      return Status::Invalid("output_dir: " + e);
    }
    for (auto& log : logs_) log->record_to(*mcap_);
    return Status::Ok();
  }

  Status close_all() {
    std::string errors;
    for (auto& log : logs_) {
      bool ok;
      const std::string line = log->close(ok);
      if (line.empty()) continue;
      if (ok) logger_->info("{}", line);
      else errors += (errors.empty() ? "" : "; ") + line;
    }
    if (mcap_) {
      bool ok;
      const std::string line = mcap_->close(ok);
      if (ok && !line.empty()) logger_->info("{}", line);
      else if (!ok) errors += (errors.empty() ? "" : "; ") + line;
    }
    return errors.empty() ? Status::Ok() : Status::Error(errors);
  }

  Context* ctx_ = nullptr;
  std::vector<std::unique_ptr<PortLog>> logs_;
  std::uint64_t drain_every_ = 1, steps_ = 0;
  std::string too_shallow_;  // configure: the first input too shallow for drain_every
  std::unique_ptr<recorder::McapRecording> mcap_;  // the logs write into it (mcap: true)
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::Recorder);
