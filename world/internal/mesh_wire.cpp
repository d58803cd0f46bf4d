#include "world/internal/mesh_wire.h"

#include <cstdint>
#include <cstring>
#include <type_traits>

namespace uavrhc::internal {
namespace {

constexpr char kMagic[4] = {'U', 'M', 'R', '1'};
constexpr std::uint8_t kParts = 0;
constexpr std::uint8_t kRefusal = 1;

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_ += s;
  }
  void put_bytes(const void* data, std::size_t n) {
    out_.append(static_cast<const char*>(data), n);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    T value;
    std::memcpy(&value, take(sizeof value), sizeof value);
    return value;
  }
  /// A count of items of `item_bytes` each that the remaining bytes can hold.
  std::size_t count(std::size_t item_bytes) {
    const std::uint64_t n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / item_bytes)
      throw MeshWireError("mesh wire: count past the end");
    return static_cast<std::size_t>(n);
  }
  std::string get_string() {
    const std::size_t n = count(1);
    return std::string(take(n), n);
  }
  const char* take(std::size_t n) {
    if (n > bytes_.size() - at_) throw MeshWireError("mesh wire: reply cut short");
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  std::size_t at_ = 0;
};

}  // namespace

std::string encode_mesh_parts(const MeshFileContent& content) {
  Writer w;
  w.put_bytes(kMagic, sizeof kMagic);
  w.put(kParts);
  w.put<std::uint64_t>(content.parts.size());
  for (const MeshPart& p : content.parts) {
    w.put<std::int32_t>(p.node);
    w.put_string(p.node_name);
    w.put_string(p.mesh_name);
    w.put<std::int32_t>(p.mesh_id);
    w.put<std::int32_t>(p.material);
    w.put_bytes(p.world.data(), 16 * sizeof(double));
    w.put<std::uint64_t>(p.positions.size());
    for (const Eigen::Vector3d& v : p.positions) w.put_bytes(v.data(), 3 * sizeof(double));
    w.put<std::uint64_t>(p.triangles.size());
    for (const auto& t : p.triangles) {
      for (const int i : t) w.put<std::int32_t>(i);
    }
    w.put<std::int32_t>(p.points);
    w.put<std::int32_t>(p.lines);
  }
  return w.take();
}

std::string encode_mesh_refusal(const std::string& message) {
  Writer w;
  w.put_bytes(kMagic, sizeof kMagic);
  w.put(kRefusal);
  w.put_string(message);
  return w.take();
}

MeshFileContent decode_mesh_reply(const std::string& bytes, std::string* refusal) {
  Reader r(bytes);
  if (std::memcmp(r.take(sizeof kMagic), kMagic, sizeof kMagic) != 0) {
    throw MeshWireError("mesh wire: not a mesh reader reply");
  }
  MeshFileContent content;
  const auto kind = r.get<std::uint8_t>();
  if (kind == kRefusal) {
    *refusal = r.get_string();
  } else if (kind == kParts) {
    // The smallest part: four 4-byte fields, two empty strings, the matrix, two empty arrays.
    constexpr std::size_t kMinPart = 4 * 4 + 2 * 8 + 16 * 8 + 2 * 8;
    content.parts.resize(r.count(kMinPart));
    for (MeshPart& p : content.parts) {
      p.node = r.get<std::int32_t>();
      p.node_name = r.get_string();
      p.mesh_name = r.get_string();
      p.mesh_id = r.get<std::int32_t>();
      p.material = r.get<std::int32_t>();
      std::memcpy(p.world.data(), r.take(16 * sizeof(double)), 16 * sizeof(double));
      p.positions.resize(r.count(3 * sizeof(double)));
      for (Eigen::Vector3d& v : p.positions) {
        std::memcpy(v.data(), r.take(3 * sizeof(double)), 3 * sizeof(double));
      }
      p.triangles.resize(r.count(3 * sizeof(std::int32_t)));
      for (auto& t : p.triangles) {
        for (int& i : t) i = r.get<std::int32_t>();
      }
      p.points = r.get<std::int32_t>();
      p.lines = r.get<std::int32_t>();
    }
  } else {
    throw MeshWireError("mesh wire: a reply of unknown kind");
  }
  if (!r.done()) throw MeshWireError("mesh wire: bytes after the reply");
  return content;
}

}  // namespace uavrhc::internal
