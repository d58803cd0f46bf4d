#include "planner/internal/milp_wire.h"

#include <cstring>
#include <utility>

namespace uavrhc::internal {

namespace {

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    out_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  void put_string(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    out_.append(s);
  }
  template <typename T>
  void put_array(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Every read checks what is left first (no arithmetic that can overflow).
class Reader {
 public:
  explicit Reader(const std::string& bytes) : data_(bytes.data()), left_(bytes.size()) {}
  template <typename T>
  T get() {
    T value;
    take(&value, sizeof value);
    return value;
  }
  std::string get_string() {
    const std::uint32_t n = get<std::uint32_t>();
    if (n > left_) throw WireError("solver wire: a string runs past the end of its frame");
    std::string s(data_, n);
    data_ += n;
    left_ -= n;
    return s;
  }
  template <typename T>
  std::vector<T> get_array() {
    const std::uint64_t n = get<std::uint64_t>();
    if (n > left_ / sizeof(T)) throw WireError("solver wire: an array runs past its frame");
    std::vector<T> v(static_cast<std::size_t>(n));
    take(v.data(), v.size() * sizeof(T));
    return v;
  }
  void finish() const {
    if (left_ != 0) throw WireError("solver wire: bytes left after the end of a frame");
  }

 private:
  void take(void* p, std::size_t n) {
    if (n > left_) throw WireError("solver wire: truncated frame");
    if (n > 0) std::memcpy(p, data_, n);  // p is null for an empty vector's data()
    data_ += n;
    left_ -= n;
  }
  const char* data_;
  std::size_t left_;
};

}  // namespace

std::string encode_request(const MilpModel& model, const SolveOptions& options) {
  Writer w;
  w.put(options.time_limit_s);
  w.put<std::int32_t>(options.threads);
  w.put(options.relative_gap);
  w.put<std::uint8_t>(options.verbose ? 1 : 0);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(options.solver_arguments.size()));
  for (const std::string& a : options.solver_arguments) w.put_string(a);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(options.mip_start.size()));
  for (const auto& [name, value] : options.mip_start) {
    w.put_string(name);
    w.put(value);
  }
  w.put<std::uint32_t>(static_cast<std::uint32_t>(model.num_columns()));
  for (const MilpModel::Column& c : model.columns()) {
    w.put_string(c.name);
    w.put(c.lower);
    w.put(c.upper);
    w.put(c.objective);
    w.put<std::uint8_t>(c.integer ? 1 : 0);
  }
  w.put<std::uint32_t>(static_cast<std::uint32_t>(model.num_rows()));
  for (const MilpModel::Row& r : model.rows()) {
    w.put_string(r.name);
    w.put<std::uint8_t>(static_cast<std::uint8_t>(r.sense));
    w.put(r.rhs);
    w.put_array(r.columns);
    w.put_array(r.coefficients);
  }
  return w.take();
}

void decode_request(const std::string& bytes, MilpModel& model, SolveOptions& options) {
  Reader r(bytes);
  options = SolveOptions{};
  options.time_limit_s = r.get<double>();
  options.threads = r.get<std::int32_t>();
  options.relative_gap = r.get<double>();
  options.verbose = r.get<std::uint8_t>() != 0;
  const std::uint32_t arguments = r.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < arguments; ++i) options.solver_arguments.push_back(r.get_string());
  const std::uint32_t starts = r.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < starts; ++i) {
    std::string name = r.get_string();
    options.mip_start.emplace_back(std::move(name), r.get<double>());
  }
  model = MilpModel{};
  const std::uint32_t columns = r.get<std::uint32_t>();
  for (std::uint32_t j = 0; j < columns; ++j) {
    std::string name = r.get_string();
    const double lower = r.get<double>(), upper = r.get<double>(), objective = r.get<double>();
    model.add_column(std::move(name), lower, upper, objective, r.get<std::uint8_t>() != 0);
  }
  const std::uint32_t rows = r.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < rows; ++i) {
    std::string name = r.get_string();
    const std::uint8_t sense = r.get<std::uint8_t>();
    if (sense > static_cast<std::uint8_t>(MilpModel::Sense::kEq)) {
      throw WireError("solver wire: a row sense out of range");
    }
    const double rhs = r.get<double>();
    std::vector<int> cols = r.get_array<int>();
    std::vector<double> coefficients = r.get_array<double>();
    if (cols.size() != coefficients.size()) {
      throw WireError("solver wire: a row's columns and coefficients differ in number");
    }
    for (int c : cols) {
      if (c < 0 || c >= static_cast<int>(columns)) {
        throw WireError("solver wire: a row names a column out of range");
      }
    }
    model.add_row(std::move(name), std::move(cols), std::move(coefficients),
                  static_cast<MilpModel::Sense>(sense), rhs);
  }
  r.finish();
}

std::string encode_solution(const MilpSolution& s) {
  Writer w;
  w.put<std::int32_t>(static_cast<std::int32_t>(s.status));
  w.put(s.objective);
  w.put<std::int64_t>(s.nodes);
  w.put(s.solve_s);
  w.put(s.cpu_s);
  w.put_string(s.message);
  w.put_array(s.values);
  return w.take();
}

MilpSolution decode_solution(const std::string& bytes) {
  Reader r(bytes);
  MilpSolution s;
  const std::int32_t status = r.get<std::int32_t>();
  if (status < 0 || status > static_cast<std::int32_t>(SolveStatus::kError)) {
    throw WireError("solver wire: a status out of range");
  }
  s.status = static_cast<SolveStatus>(status);
  s.objective = r.get<double>();
  s.nodes = static_cast<long>(r.get<std::int64_t>());
  s.solve_s = r.get<double>();
  s.cpu_s = r.get<double>();
  s.message = r.get_string();
  s.values = r.get_array<double>();
  r.finish();
  return s;
}

std::string encode_incumbent(const std::vector<double>& values, double objective, long nodes) {
  Writer w;
  w.put(objective);
  w.put<std::int64_t>(nodes);
  w.put_array(values);
  return w.take();
}

void decode_incumbent(const std::string& bytes, std::vector<double>& values, double& objective,
                      long& nodes) {
  Reader r(bytes);
  objective = r.get<double>();
  nodes = static_cast<long>(r.get<std::int64_t>());
  values = r.get_array<double>();
  r.finish();
}

std::string encode_hello() {
  Writer w;
  w.put(kWireVersion);
  return w.take();
}

void decode_hello(const std::string& bytes) {
  Reader r(bytes);
  const std::uint32_t version = r.get<std::uint32_t>();
  r.finish();
  if (version != kWireVersion) {
    throw WireError("solver worker speaks protocol " + std::to_string(version) + ", expected " +
                    std::to_string(kWireVersion) + " (a worker of another build?)");
  }
}

}  // namespace uavrhc::internal
