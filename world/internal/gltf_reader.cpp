#include "world/internal/gltf_reader.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include "world/error.h"
#include "world/internal/json_limits.h"

namespace uavrhc::internal {
namespace {

using json = nlohmann::json;
using u64 = std::uint64_t;

// Largest element count of one accessor (indices and local vertex numbers are ints).
constexpr u64 kMaxCount = static_cast<u64>(std::numeric_limits<int>::max());
// Integers above 2^53 are not exact as JSON numbers in most writers; nothing here needs them.
constexpr u64 kMaxInteger = u64{1} << 53;
// Largest coordinate or transform entry accepted in a node transform.
constexpr double kMaxTransformValue = 1e12;

struct BufferView {
  std::size_t buffer = 0;
  u64 offset = 0;
  u64 length = 0;
  u64 stride = 0;  // 0: tightly packed
};

struct Accessor {
  std::optional<std::size_t> view;
  u64 offset = 0;
  u64 count = 0;
  int component_type = 0;
  int components = 0;
  u64 element_size = 0;
  bool normalized = false;
  bool sparse = false;
  std::string type;
};

struct Primitive {
  std::optional<std::size_t> position;
  std::optional<std::size_t> indices;
  int mode = 4;
  int material = 0;
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
};

struct Node {
  std::string name;
  std::optional<std::size_t> mesh;
  std::vector<std::size_t> children;
  Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
};

int component_size(int type) {
  switch (type) {
    case 5120:
    case 5121:
      return 1;
    case 5122:
    case 5123:
      return 2;
    case 5125:
    case 5126:
      return 4;
    default:
      return 0;
  }
}

int component_count(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

// Element size with the matrix column padding of the glTF 2.0 data alignment rules.
u64 element_size(int component_type, const std::string& type) {
  const u64 c = static_cast<u64>(component_size(component_type));
  if (type == "MAT2" && c == 1) return 8;
  if (type == "MAT3" && c == 1) return 12;
  if (type == "MAT3" && c == 2) return 24;
  return c * static_cast<u64>(component_count(type));
}

std::string read_whole(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(fmt::format("{} {}: not found or not a regular file", what, path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot open {} {}", what, path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool decode_base64(std::string_view text, std::vector<std::uint8_t>* out) {
  static const std::array<int, 256> kTable = [] {
    std::array<int, 256> t{};
    t.fill(-1);
    const char* chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(chars[i])] = i;
    t['-'] = 62;
    t['_'] = 63;
    return t;
  }();
  out->clear();
  out->reserve(text.size() * 3 / 4);
  int bits = 0;
  unsigned value = 0;
  for (unsigned char c : text) {
    if (c == '=') break;
    const int v = kTable[c];
    if (v < 0) return false;
    value = ((value << 6) | static_cast<unsigned>(v)) & 0xffffffu;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out->push_back(static_cast<std::uint8_t>((value >> bits) & 0xffu));
    }
  }
  return true;
}

bool percent_decode(const std::string& uri, std::string* out) {
  const auto hex = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  out->clear();
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] != '%') {
      out->push_back(uri[i]);
      continue;
    }
    if (i + 2 >= uri.size() || hex(uri[i + 1]) < 0 || hex(uri[i + 2]) < 0) return false;
    out->push_back(static_cast<char>(hex(uri[i + 1]) * 16 + hex(uri[i + 2])));
    i += 2;
  }
  return out->find('\0') == std::string::npos;
}

}  // namespace

struct GltfFile::Impl {
  std::string file;  // for messages
  std::filesystem::path dir;
  bool allow_buffer_files = true;
  json doc;
  std::vector<std::vector<std::uint8_t>> buffers;
  std::vector<BufferView> views;
  std::vector<Accessor> accessors;
  std::vector<Mesh> meshes;
  std::vector<Node> nodes;
  std::vector<std::size_t> roots;
  std::size_t material_count = 0;
  GltfRoute route = GltfRoute::kOwnReader;
  std::string reason;

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw Error(fmt::format("{}: {}: {}", file, pointer.empty() ? "/" : pointer, what));
  }
  void to_assimp(const std::string& why) {
    if (route == GltfRoute::kOwnReader) {
      route = GltfRoute::kAssimp;
      reason = why;
    }
  }

  // ---- typed access: every JSON value is checked before it is used -------------------------

  static std::string show(const json& v) {
    std::string s = v.dump();
    return s.size() > 40 ? s.substr(0, 37) + "..." : s;
  }
  const json* member(const json& object, const char* key) const {
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }
  u64 as_uint(const json& v, const std::string& pointer, u64 max_value) const {
    u64 x = 0;
    if (v.is_number_unsigned()) {
      x = v.get<u64>();
    } else if (v.is_number_float() && v.get<double>() >= 0 && v.get<double>() <= 9e15 &&
               std::floor(v.get<double>()) == v.get<double>()) {
      x = static_cast<u64>(v.get<double>());
    } else {
      fail(pointer, fmt::format("expected an integer in [0, {}], got {}", max_value, show(v)));
    }
    if (x > max_value) {
      fail(pointer, fmt::format("expected an integer in [0, {}], got {}", max_value, show(v)));
    }
    return x;
  }
  u64 uint_field(const json& object, const char* key, const std::string& pointer, u64 fallback,
                 u64 max_value = kMaxInteger) const {
    const json* v = member(object, key);
    return v == nullptr ? fallback : as_uint(*v, pointer + "/" + key, max_value);
  }
  u64 required_uint(const json& object, const char* key, const std::string& pointer,
                    u64 max_value = kMaxInteger) const {
    const json* v = member(object, key);
    if (v == nullptr) fail(pointer + "/" + key, "missing (required by glTF 2.0)");
    return as_uint(*v, pointer + "/" + key, max_value);
  }
  std::size_t index_field(const json& object, const char* key, const std::string& pointer,
                          std::size_t size, const char* what) const {
    const json* v = member(object, key);
    if (v == nullptr) fail(pointer + "/" + key, "missing (required by glTF 2.0)");
    return index_value(*v, pointer + "/" + key, size, what);
  }
  std::size_t index_value(const json& v, const std::string& pointer, std::size_t size,
                          const char* what) const {
    if (size == 0) fail(pointer, fmt::format("refers to {} but the file has none", what));
    return static_cast<std::size_t>(as_uint(v, pointer, size - 1));
  }
  std::string name_field(const json& object, const std::string& pointer) const {
    const json* v = member(object, "name");
    if (v == nullptr) return {};
    if (!v->is_string()) fail(pointer + "/name", "expected a string, got " + show(*v));
    std::string s = v->get<std::string>();
    if (s.size() > kMaxMeshNameLength) {
      fail(pointer + "/name", fmt::format("expected a name of at most {} characters, got {}",
                                          kMaxMeshNameLength, s.size()));
    }
    return s;
  }
  const json& array_field(const json& object, const char* key, const std::string& pointer) const {
    static const json kEmpty = json::array();
    const json* v = member(object, key);
    if (v == nullptr) return kEmpty;
    if (!v->is_array()) fail(pointer + "/" + key, "expected an array, got " + show(*v));
    return *v;
  }
  void require_object(const json& v, const std::string& pointer) const {
    if (!v.is_object()) fail(pointer, "expected an object, got " + show(v));
  }
  std::vector<double> numbers(const json& object, const char* key, const std::string& pointer,
                              std::size_t n) const {
    const json& a = *member(object, key);
    if (!a.is_array() || a.size() != n) {
      fail(pointer + "/" + key, fmt::format("expected an array of {} numbers, got {}", n, show(a)));
    }
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!a[i].is_number() || !std::isfinite(a[i].get<double>()) ||
          std::abs(a[i].get<double>()) > kMaxTransformValue) {
        fail(fmt::format("{}/{}/{}", pointer, key, i),
             fmt::format("expected a finite number of magnitude <= {:g}, got {}",
                         kMaxTransformValue, show(a[i])));
      }
      out[i] = a[i].get<double>();
    }
    return out;
  }

  // ---- parsing ------------------------------------------------------------------------------

  void parse(const std::string& data) {
    std::string json_text;
    std::optional<std::vector<std::uint8_t>> glb_bin;
    if (data.size() >= 4 && std::memcmp(data.data(), "glTF", 4) == 0) {
      split_glb(data, &json_text, &glb_bin);
    } else {
      json_text = data;
    }
    check_json_depth(json_text, file);
    try {
      doc = json::parse(json_text);
    } catch (const json::exception& e) {
      throw Error(fmt::format("{}: not valid glTF JSON: {}", file, e.what()));
    }
    require_object(doc, "");
    const json* asset = member(doc, "asset");
    if (asset == nullptr || !asset->is_object()) fail("/asset", "missing (required by glTF 2.0)");
    const json* version = member(*asset, "version");
    if (version == nullptr || !version->is_string() ||
        version->get<std::string>().rfind("2.", 0) != 0) {
      fail("/asset/version", "expected \"2.0\" (glTF 2)");
    }
    const json& required = array_field(doc, "extensionsRequired", "");
    for (std::size_t i = 0; i < required.size(); ++i) {
      if (!required[i].is_string()) {
        fail(fmt::format("/extensionsRequired/{}", i), "expected a string");
      }
      to_assimp("extension " + required[i].get<std::string>() + " is required");
    }
    read_buffers(glb_bin);
    read_views();
    read_accessors();
    const json& materials = array_field(doc, "materials", "");
    material_count = materials.size();
    read_meshes();
    read_nodes();
    read_scene();
  }

  void split_glb(const std::string& data, std::string* json_text,
                 std::optional<std::vector<std::uint8_t>>* bin) const {
    if (data.size() < 20) fail("", "truncated GLB header");
    std::uint32_t version = 0;
    std::uint32_t length = 0;
    std::memcpy(&version, data.data() + 4, 4);
    std::memcpy(&length, data.data() + 8, 4);
    if (version != 2) fail("", fmt::format("expected GLB version 2, got {}", version));
    if (length > data.size() || length < 20) {
      fail("", fmt::format("GLB header length {} does not match the file size {}", length,
                           data.size()));
    }
    std::size_t offset = 12;
    bool first = true;
    while (offset + 8 <= length) {
      std::uint32_t chunk = 0;
      std::uint32_t type = 0;
      std::memcpy(&chunk, data.data() + offset, 4);
      std::memcpy(&type, data.data() + offset + 4, 4);
      if (chunk > length - offset - 8) fail("", "truncated GLB chunk");
      const char* begin = data.data() + offset + 8;
      if (first && type != 0x4E4F534Au) fail("", "the first GLB chunk is not JSON");
      if (type == 0x4E4F534Au && first) json_text->assign(begin, chunk);
      if (type == 0x004E4942u && !*bin) {
        bin->emplace(reinterpret_cast<const std::uint8_t*>(begin),
                     reinterpret_cast<const std::uint8_t*>(begin) + chunk);
      }
      first = false;
      offset += 8 + ((static_cast<std::size_t>(chunk) + 3u) & ~std::size_t{3});
    }
    if (first) fail("", "GLB file without a JSON chunk");
  }

  void read_buffers(const std::optional<std::vector<std::uint8_t>>& glb_bin) {
    const json& list = array_field(doc, "buffers", "");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string ptr = fmt::format("/buffers/{}", i);
      const json& b = list[i];
      require_object(b, ptr);
      const u64 length = required_uint(b, "byteLength", ptr);
      if (length < 1) fail(ptr + "/byteLength", "expected an integer >= 1, got 0");
      std::vector<std::uint8_t> bytes;
      const json* uri_value = member(b, "uri");
      if (uri_value == nullptr) {
        if (i != 0 || !glb_bin) fail(ptr, "has no uri and is not the GLB binary chunk");
        bytes = *glb_bin;
      } else {
        if (!uri_value->is_string()) fail(ptr + "/uri", "expected a string");
        const std::string uri = uri_value->get<std::string>();
        if (uri.rfind("data:", 0) == 0) {
          const std::size_t comma = uri.find(',');
          if (comma == std::string::npos || uri.find(";base64") > comma) {
            fail(ptr + "/uri", "expected a base64 data URI (data:...;base64,...)");
          }
          if (!decode_base64(std::string_view(uri).substr(comma + 1), &bytes)) {
            fail(ptr + "/uri", "invalid base64 data");
          }
        } else {
          std::string relative;
          if (!percent_decode(uri, &relative)) fail(ptr + "/uri", "invalid percent-encoding");
          if (!allow_buffer_files) fail(ptr + "/uri", "buffer files are not read here");
          const std::filesystem::path path = dir / relative;
          std::error_code ec;
          if (!std::filesystem::exists(path, ec)) {
            fail(ptr + "/uri", fmt::format("its buffer file {} is missing", path.string()));
          }
          if (!std::filesystem::is_regular_file(path, ec)) {
            fail(ptr + "/uri", fmt::format("its buffer {} is not a regular file", path.string()));
          }
          const std::string data = read_whole(path, "buffer file");
          bytes.assign(data.begin(), data.end());
        }
      }
      if (bytes.size() < length) {
        fail(ptr + "/byteLength",
             fmt::format("is {} but the buffer holds {} bytes", length, bytes.size()));
      }
      bytes.resize(static_cast<std::size_t>(length));
      buffers.push_back(std::move(bytes));
    }
  }

  void read_views() {
    const json& list = array_field(doc, "bufferViews", "");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string ptr = fmt::format("/bufferViews/{}", i);
      const json& v = list[i];
      require_object(v, ptr);
      BufferView view;
      view.buffer = index_field(v, "buffer", ptr, buffers.size(), "a buffer");
      view.offset = uint_field(v, "byteOffset", ptr, 0);
      view.length = required_uint(v, "byteLength", ptr);
      if (view.length < 1) fail(ptr + "/byteLength", "expected an integer >= 1, got 0");
      const u64 size = buffers[view.buffer].size();
      if (view.offset > size || view.length > size - view.offset) {
        fail(ptr, fmt::format("byteOffset {} + byteLength {} runs past the end of buffer {} ({} "
                              "bytes)",
                              view.offset, view.length, view.buffer, size));
      }
      if (member(v, "byteStride") != nullptr) {
        view.stride = uint_field(v, "byteStride", ptr, 0, 252);
        if (view.stride < 4 || view.stride % 4 != 0) {
          fail(ptr + "/byteStride",
               fmt::format("expected a multiple of 4 in [4, 252], got {}", view.stride));
        }
      }
      views.push_back(view);
    }
  }

  void read_accessors() {
    const json& list = array_field(doc, "accessors", "");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string ptr = fmt::format("/accessors/{}", i);
      const json& a = list[i];
      require_object(a, ptr);
      Accessor acc;
      acc.component_type = static_cast<int>(required_uint(a, "componentType", ptr, 1u << 16));
      if (component_size(acc.component_type) == 0) {
        fail(ptr + "/componentType",
             fmt::format("expected one of 5120, 5121, 5122, 5123, 5125, 5126, got {}",
                         acc.component_type));
      }
      const json* type = member(a, "type");
      if (type == nullptr || !type->is_string() || component_count(type->get<std::string>()) == 0) {
        fail(ptr + "/type",
             "expected one of \"SCALAR\", \"VEC2\", \"VEC3\", \"VEC4\", \"MAT2\", "
             "\"MAT3\", \"MAT4\"");
      }
      acc.type = type->get<std::string>();
      acc.components = component_count(acc.type);
      acc.element_size = element_size(acc.component_type, acc.type);
      acc.count = required_uint(a, "count", ptr, kMaxCount);
      if (acc.count < 1) fail(ptr + "/count", "expected an integer >= 1, got 0");
      acc.offset = uint_field(a, "byteOffset", ptr, 0);
      if (const json* n = member(a, "normalized")) {
        if (!n->is_boolean()) fail(ptr + "/normalized", "expected true or false");
        acc.normalized = n->get<bool>();
      }
      const u64 csize = static_cast<u64>(component_size(acc.component_type));
      if (acc.offset % csize != 0) {
        fail(
            ptr + "/byteOffset",
            fmt::format("expected a multiple of the component size {}, got {}", csize, acc.offset));
      }
      if (const json* v = member(a, "bufferView")) {
        acc.view = index_value(*v, ptr + "/bufferView", views.size(), "a bufferView");
        const BufferView& view = views[*acc.view];
        const u64 stride = view.stride != 0 ? view.stride : acc.element_size;
        if (view.stride != 0 && view.stride < acc.element_size) {
          fail(ptr, fmt::format("its bufferView's byteStride {} is smaller than its element ({} "
                                "bytes)",
                                view.stride, acc.element_size));
        }
        // offset + stride * (count - 1) + element_size <= length, without overflow.
        if (acc.offset > view.length || acc.element_size > view.length - acc.offset ||
            acc.count - 1 > (view.length - acc.offset - acc.element_size) / stride) {
          fail(ptr, fmt::format("byteOffset {} with count {} of {}-byte elements (stride {}) "
                                "runs past the end of bufferView {} ({} bytes)",
                                acc.offset, acc.count, acc.element_size, stride, *acc.view,
                                view.length));
        }
      } else if (acc.offset != 0) {
        fail(ptr + "/byteOffset", "expected no byteOffset without a bufferView");
      }
      if (const json* s = member(a, "sparse")) {
        read_sparse(*s, ptr + "/sparse", acc);
        acc.sparse = true;
      }
      accessors.push_back(acc);
    }
  }

  // A range of `count` elements of `size` bytes from the object's byteOffset in its bufferView.
  const std::uint8_t* sparse_range(const json& s, const std::string& ptr, u64 count,
                                   u64 size) const {
    require_object(s, ptr);
    const std::size_t v = index_field(s, "bufferView", ptr, views.size(), "a bufferView");
    const BufferView& view = views[v];
    if (view.stride != 0) fail(ptr + "/bufferView", "expected a bufferView without byteStride");
    const u64 offset = uint_field(s, "byteOffset", ptr, 0);
    if (offset > view.length || count > (view.length - offset) / size) {
      fail(ptr, fmt::format("{} elements of {} bytes from byteOffset {} run past the end of "
                            "bufferView {} ({} bytes)",
                            count, size, offset, v, view.length));
    }
    return buffers[view.buffer].data() + view.offset + offset;
  }

  void read_sparse(const json& s, const std::string& ptr, const Accessor& acc) const {
    require_object(s, ptr);
    const u64 count = required_uint(s, "count", ptr, acc.count);
    if (count < 1) fail(ptr + "/count", "expected an integer >= 1, got 0");
    const json* indices = member(s, "indices");
    const json* values = member(s, "values");
    if (indices == nullptr) fail(ptr + "/indices", "missing (required by glTF 2.0)");
    if (values == nullptr) fail(ptr + "/values", "missing (required by glTF 2.0)");
    require_object(*indices, ptr + "/indices");
    const int type =
        static_cast<int>(required_uint(*indices, "componentType", ptr + "/indices", 1u << 16));
    if (type != 5121 && type != 5123 && type != 5125) {
      fail(ptr + "/indices/componentType",
           fmt::format("expected 5121, 5123 or 5125, got {}", type));
    }
    const u64 size = static_cast<u64>(component_size(type));
    const std::uint8_t* bytes = sparse_range(*indices, ptr + "/indices", count, size);
    sparse_range(*values, ptr + "/values", count, acc.element_size);
    u64 previous = 0;
    for (u64 k = 0; k < count; ++k) {
      u64 index = 0;
      if (size == 1) index = bytes[k];
      if (size == 2) {
        std::uint16_t x = 0;
        std::memcpy(&x, bytes + 2 * k, 2);
        index = x;
      }
      if (size == 4) {
        std::uint32_t x = 0;
        std::memcpy(&x, bytes + 4 * k, 4);
        index = x;
      }
      if (index >= acc.count || (k > 0 && index <= previous)) {
        fail(ptr + "/indices",
             fmt::format("index {} is {}: expected strictly increasing indices below count {}", k,
                         index, acc.count));
      }
      previous = index;
    }
  }

  void read_meshes() {
    const json& list = array_field(doc, "meshes", "");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string ptr = fmt::format("/meshes/{}", i);
      const json& m = list[i];
      require_object(m, ptr);
      Mesh mesh;
      mesh.name = name_field(m, ptr);
      const json& prims = array_field(m, "primitives", ptr);
      if (prims.empty()) fail(ptr + "/primitives", "expected at least one primitive");
      for (std::size_t k = 0; k < prims.size(); ++k) {
        const std::string pp = fmt::format("{}/primitives/{}", ptr, k);
        const json& p = prims[k];
        require_object(p, pp);
        Primitive prim;
        const json* attributes = member(p, "attributes");
        if (attributes == nullptr) fail(pp + "/attributes", "missing (required by glTF 2.0)");
        require_object(*attributes, pp + "/attributes");
        for (const auto& item : attributes->items()) {
          index_value(item.value(), pp + "/attributes/" + item.key(), accessors.size(),
                      "an accessor");
        }
        if (const json* pos = member(*attributes, "POSITION")) {
          prim.position =
              index_value(*pos, pp + "/attributes/POSITION", accessors.size(), "an accessor");
          const Accessor& a = accessors[*prim.position];
          if (a.type != "VEC3") fail(pp + "/attributes/POSITION", "expected a VEC3 accessor");
          if (a.component_type != 5126) to_assimp("quantised positions (" + pp + ")");
          if (a.sparse) to_assimp("a sparse POSITION accessor (" + pp + ")");
        }
        if (const json* idx = member(p, "indices")) {
          prim.indices = index_value(*idx, pp + "/indices", accessors.size(), "an accessor");
          const Accessor& a = accessors[*prim.indices];
          if (a.type != "SCALAR" ||
              (a.component_type != 5121 && a.component_type != 5123 && a.component_type != 5125)) {
            fail(pp + "/indices",
                 "expected a SCALAR accessor of unsigned bytes, shorts or ints (5121, 5123, 5125)");
          }
          if (a.sparse) to_assimp("a sparse index accessor (" + pp + ")");
        }
        prim.mode = static_cast<int>(uint_field(p, "mode", pp, 4, 6));
        if (member(p, "material") != nullptr) {
          prim.material =
              static_cast<int>(index_field(p, "material", pp, material_count, "a material"));
        }
        if (member(p, "extensions") != nullptr) to_assimp("primitive extensions (" + pp + ")");
        mesh.primitives.push_back(prim);
      }
      meshes.push_back(std::move(mesh));
    }
  }

  void read_nodes() {
    const json& list = array_field(doc, "nodes", "");
    nodes.resize(list.size());
    std::vector<std::optional<std::size_t>> parent(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string ptr = fmt::format("/nodes/{}", i);
      const json& n = list[i];
      require_object(n, ptr);
      Node& node = nodes[i];
      node.name = name_field(n, ptr);
      if (member(n, "mesh") != nullptr) {
        node.mesh = index_field(n, "mesh", ptr, meshes.size(), "a mesh");
      }
      const json& children = array_field(n, "children", ptr);
      for (std::size_t k = 0; k < children.size(); ++k) {
        const std::string cp = fmt::format("{}/children/{}", ptr, k);
        const std::size_t c = index_value(children[k], cp, list.size(), "a node");
        if (parent[c]) {
          fail(cp, fmt::format("node {} is already a child of node {}: glTF node hierarchies are "
                               "trees (one parent per node)",
                               c, *parent[c]));
        }
        if (c == i) fail(cp, "a node cannot be its own child");
        parent[c] = i;
        node.children.push_back(c);
      }
      node.local = local_transform(n, ptr);
    }
    // Each node has one parent at most: following parents from every node finds any cycle.
    std::vector<char> state(list.size(), 0);  // 0 unknown, 1 on the current path, 2 done
    std::vector<int> depth(list.size(), 0);
    std::vector<std::size_t> path;
    for (std::size_t i = 0; i < list.size(); ++i) {
      path.clear();
      std::optional<std::size_t> at = i;
      while (at && state[*at] == 0) {
        state[*at] = 1;
        path.push_back(*at);
        at = parent[*at];
      }
      if (at && state[*at] == 1) {
        fail(fmt::format("/nodes/{}", *at), "the node hierarchy has a cycle through this node");
      }
      int d = at ? depth[*at] + 1 : 0;
      for (auto p = path.rbegin(); p != path.rend(); ++p, ++d) {
        state[*p] = 2;
        depth[*p] = d;
        if (d > kMaxGltfNodeDepth) {
          fail(fmt::format("/nodes/{}", *p),
               fmt::format("the node hierarchy is deeper than {} levels", kMaxGltfNodeDepth));
        }
      }
    }
    parents_ = std::move(parent);
  }

  Eigen::Matrix4d local_transform(const json& node, const std::string& ptr) const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (member(node, "matrix") != nullptr) {
      const std::vector<double> a = numbers(node, "matrix", ptr, 16);
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) m(r, c) = a[static_cast<std::size_t>(c * 4 + r)];
      }
      return m;
    }
    Eigen::Affine3d t = Eigen::Affine3d::Identity();
    if (member(node, "translation") != nullptr) {
      const std::vector<double> v = numbers(node, "translation", ptr, 3);
      t.translate(Eigen::Vector3d(v[0], v[1], v[2]));
    }
    if (member(node, "rotation") != nullptr) {
      const std::vector<double> q = numbers(node, "rotation", ptr, 4);  // x, y, z, w
      const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
      if (!(quat.norm() > 1e-6)) fail(ptr + "/rotation", "expected a unit quaternion, got zero");
      t.rotate(quat.normalized());
    }
    if (member(node, "scale") != nullptr) {
      const std::vector<double> s = numbers(node, "scale", ptr, 3);
      t.scale(Eigen::Vector3d(s[0], s[1], s[2]));
    }
    return t.matrix();
  }

  void read_scene() {
    const json& scenes = array_field(doc, "scenes", "");
    if (scenes.empty()) {
      if (member(doc, "scene") != nullptr) fail("/scene", "refers to a scene but there is none");
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (!parents_[i]) roots.push_back(i);
      }
      return;
    }
    const std::size_t s = member(doc, "scene") != nullptr
                              ? index_field(doc, "scene", "", scenes.size(), "a scene")
                              : 0;
    const std::string ptr = fmt::format("/scenes/{}", s);
    require_object(scenes[s], ptr);
    const json& list = array_field(scenes[s], "nodes", ptr);
    std::vector<char> seen(nodes.size(), 0);
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string np = fmt::format("{}/nodes/{}", ptr, k);
      const std::size_t n = index_value(list[k], np, nodes.size(), "a node");
      if (parents_[n])
        fail(np, fmt::format("node {} is not a root (its parent is node {})", n, *parents_[n]));
      if (seen[n] != 0) fail(np, fmt::format("node {} is listed twice", n));
      seen[n] = 1;
      roots.push_back(n);
    }
  }

  // ---- decoding (after validation) -----------------------------------------------------------

  // Element `i` of accessor `a`, component `c`, as read (no normalisation).
  std::uint32_t index_at(const Accessor& a, u64 i) const {
    if (!a.view) return 0;
    const BufferView& view = views[*a.view];
    const u64 stride = view.stride != 0 ? view.stride : a.element_size;
    const std::uint8_t* p = buffers[view.buffer].data() + view.offset + a.offset + i * stride;
    if (a.component_type == 5121) return *p;
    if (a.component_type == 5123) {
      std::uint16_t v = 0;
      std::memcpy(&v, p, 2);
      return v;
    }
    std::uint32_t v = 0;
    std::memcpy(&v, p, 4);
    return v;
  }
  Eigen::Vector3d position_at(const Accessor& a, u64 i) const {
    if (!a.view) return Eigen::Vector3d::Zero();
    const BufferView& view = views[*a.view];
    const u64 stride = view.stride != 0 ? view.stride : a.element_size;
    float xyz[3];
    std::memcpy(xyz, buffers[view.buffer].data() + view.offset + a.offset + i * stride, 12);
    return {xyz[0], xyz[1], xyz[2]};
  }

  void decode_mesh(std::size_t mesh_index, int node_order, const std::string& node_name,
                   const Eigen::Matrix4d& world, std::vector<MeshPart>* parts) const {
    const Mesh& mesh = meshes[mesh_index];
    for (std::size_t k = 0; k < mesh.primitives.size(); ++k) {
      const Primitive& prim = mesh.primitives[k];
      if (!prim.position) continue;
      MeshPart part;
      part.node = node_order;
      part.node_name = node_name;
      part.mesh_name = mesh.name;
      part.mesh_id = static_cast<int>(mesh_index);
      part.material = prim.material;
      part.world = world;
      const Accessor& pos = accessors[*prim.position];
      std::vector<std::uint32_t> indices;
      if (prim.indices) {
        const Accessor& acc = accessors[*prim.indices];
        indices.resize(static_cast<std::size_t>(acc.count));
        for (u64 i = 0; i < acc.count; ++i) {
          indices[i] = index_at(acc, i);
          if (indices[i] >= pos.count) {
            fail(fmt::format("/meshes/{}/primitives/{}/indices", mesh_index, k),
                 fmt::format("index {} is {}, past the POSITION accessor's count {}", i, indices[i],
                             pos.count));
          }
        }
      } else {
        indices.resize(static_cast<std::size_t>(pos.count));
        std::iota(indices.begin(), indices.end(), 0u);
      }
      const std::size_t n = indices.size();
      std::vector<std::array<std::uint32_t, 3>> tris;
      if (prim.mode == 0) part.points += static_cast<int>(n);
      if (prim.mode == 1) part.lines += static_cast<int>(n / 2);
      if (prim.mode == 2 && n >= 2) part.lines += static_cast<int>(n);
      if (prim.mode == 3 && n >= 2) part.lines += static_cast<int>(n - 1);
      if (prim.mode == 4) {
        for (std::size_t i = 0; i + 2 < n; i += 3)
          tris.push_back({indices[i], indices[i + 1], indices[i + 2]});
      }
      if (prim.mode == 5) {
        for (std::size_t i = 0; i + 2 < n; ++i) {
          if (i % 2 == 0)
            tris.push_back({indices[i], indices[i + 1], indices[i + 2]});
          else
            tris.push_back({indices[i + 1], indices[i], indices[i + 2]});
        }
      }
      if (prim.mode == 6) {
        for (std::size_t i = 1; i + 1 < n; ++i)
          tris.push_back({indices[0], indices[i], indices[i + 1]});
      }
      // Only the referenced vertices: the Dutch tiles share one accessor among all meshes.
      std::unordered_map<std::uint32_t, int> local;
      local.reserve(tris.size() * 2);
      for (const auto& t : tris) {
        std::array<int, 3> tri{};
        for (int c = 0; c < 3; ++c) {
          auto [it, inserted] = local.emplace(t[c], static_cast<int>(part.positions.size()));
          if (inserted) part.positions.push_back(position_at(pos, t[c]));
          tri[c] = it->second;
        }
        part.triangles.push_back(tri);
      }
      parts->push_back(std::move(part));
    }
  }

  MeshFileContent decode() const {
    MeshFileContent content;
    content.declares_unit = true;  // glTF is metres by definition
    // Pre-order, children in file order, with an explicit stack: each node once (the graph is
    // a forest of depth <= kMaxGltfNodeDepth, checked above).
    struct Item {
      std::size_t node;
      Eigen::Matrix4d parent;
    };
    int order = 0;
    std::vector<Item> stack;
    for (auto r = roots.rbegin(); r != roots.rend(); ++r) {
      stack.push_back({*r, Eigen::Matrix4d::Identity()});
    }
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const Node& node = nodes[item.node];
      const Eigen::Matrix4d world = item.parent * node.local;
      const int node_order = order++;
      if (node.mesh) decode_mesh(*node.mesh, node_order, node.name, world, &content.parts);
      for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) {
        stack.push_back({*c, world});
      }
    }
    return content;
  }

  std::vector<std::optional<std::size_t>> parents_;
};

GltfFile::GltfFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GltfFile::GltfFile(GltfFile&&) noexcept = default;
GltfFile& GltfFile::operator=(GltfFile&&) noexcept = default;
GltfFile::~GltfFile() = default;

GltfFile GltfFile::open(const std::filesystem::path& path) {
  const std::string data = read_whole(path, "mesh file");
  GltfFile f = from_bytes(data, path, true);
  return f;
}

GltfFile GltfFile::from_bytes(std::string bytes, const std::filesystem::path& name,
                              bool allow_buffer_files) {
  auto impl = std::make_unique<Impl>();
  impl->file = name.string();
  impl->dir = name.parent_path();
  impl->allow_buffer_files = allow_buffer_files;
  impl->parse(bytes);
  if (impl->route == GltfRoute::kAssimp) {
    // Checked in full above; assimp re-reads the file, so free the bytes now.
    impl->buffers.clear();
  }
  return GltfFile(std::move(impl));
}

GltfRoute GltfFile::route() const { return impl_->route; }
const std::string& GltfFile::route_reason() const { return impl_->reason; }

MeshFileContent GltfFile::read_parts() const {
  if (impl_->route != GltfRoute::kOwnReader) {
    throw Error(impl_->file + ": read_parts: this file is read by assimp (" + impl_->reason + ")");
  }
  return impl_->decode();
}

}  // namespace uavrhc::internal
