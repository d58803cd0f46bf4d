// uavrhc-mesh-reader: assimp in its own process, run once per mesh file by import_mesh
// (world/mesh_import.cpp). assimp 5.2 parses hostile files unguarded (the fuzz smoke found a
// crash, a hang, an abort, a leak and an out-of-bounds read in four of its readers): here such
// a file ends this process, not the program that loads a scene. Not a user command.
//
//   uavrhc-mesh-reader FILE 3>reply
//
// The reply (world/internal/mesh_wire.h) goes to fd 3: the parts read, or assimp's refusal.
// Exit 0 with a whole reply; anything else is a crash. Run by hand with `3>/dev/null` to see
// what a crash prints on stderr.
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "world/internal/fd_io.h"
#include "world/internal/mesh_wire.h"

#if defined(__SANITIZE_ADDRESS__)
#define UAVRHC_MESH_READER_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define UAVRHC_MESH_READER_SANITIZED 1
#endif
#endif

namespace {

using uavrhc::internal::MeshFileContent;
using uavrhc::internal::MeshPart;

constexpr int kReplyFd = 3;

struct Refusal : std::exception {
  explicit Refusal(std::string m) : message(std::move(m)) {}
  const char* what() const noexcept override { return message.c_str(); }
  std::string message;
};

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  for (unsigned r = 0; r < 4; ++r) {
    for (unsigned c = 0; c < 4; ++c) e(r, c) = m[r][c];
  }
  return e;
}

MeshFileContent read_with_assimp(const char* path) {
  Assimp::Importer importer;
  // Keep COLLADA's own up axis: the scene's up_axis then means the same for every format.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No JoinIdenticalVertices / GenBoundingBoxes: import_mesh welds vertices by position only
  // (assimp's step also compares normals and UVs, which cuts a box into six faces for
  // `component` splitting) and takes bounds from the transformed vertices.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    const std::string why = importer.GetErrorString();
    throw Refusal(why.empty() ? "assimp gave no reason" : why);
  }
  MeshFileContent content;
  // Depth first, parents before children, with an explicit stack: a deep node tree costs
  // memory here, not the call stack.
  std::vector<std::pair<const aiNode*, Eigen::Matrix4d>> stack = {
      {scene->mRootNode, Eigen::Matrix4d::Identity()}};
  int order = 0;
  while (!stack.empty()) {
    const auto [node, parent] = stack.back();
    stack.pop_back();
    const Eigen::Matrix4d world = parent * to_eigen(node->mTransformation);
    const int node_order = order++;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      if (node->mMeshes[k] >= scene->mNumMeshes) {
        throw Refusal("node '" + std::string(node->mName.C_Str()) + "' names mesh " +
                      std::to_string(node->mMeshes[k]) + " of " +
                      std::to_string(scene->mNumMeshes));
      }
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
      MeshPart part;
      part.node = node_order;
      part.node_name = node->mName.C_Str();
      part.mesh_name = mesh->mName.C_Str();
      part.mesh_id = static_cast<int>(node->mMeshes[k]);
      part.material = static_cast<int>(mesh->mMaterialIndex);
      part.world = world;
      part.positions.reserve(mesh->mNumVertices);
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D& p = mesh->mVertices[v];
        part.positions.emplace_back(p.x, p.y, p.z);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices == 1) ++part.points;
        if (face.mNumIndices == 2) ++part.lines;
        if (face.mNumIndices == 3) {  // import_mesh checks the indices against the vertices
          part.triangles.push_back({static_cast<int>(face.mIndices[0]),
                                    static_cast<int>(face.mIndices[1]),
                                    static_cast<int>(face.mIndices[2])});
        }
      }
      content.parts.push_back(std::move(part));
    }
    for (unsigned c = node->mNumChildren; c-- > 0;) stack.emplace_back(node->mChildren[c], world);
  }
  return content;
}

// Three quarters of the machine's memory: a file that makes assimp allocate without bound ends
// this process with bad_alloc, before the kernel's out-of-memory killer picks a victim. Not
// under a sanitizer, whose shadow memory reserves terabytes of address space.
void limit_memory() {
#ifndef UAVRHC_MESH_READER_SANITIZED
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return;
  const rlim_t limit = static_cast<rlim_t>(pages) / 4 * 3 * static_cast<rlim_t>(page);
  rlimit r{limit, limit};
  ::setrlimit(RLIMIT_AS, &r);
#endif
}

}  // namespace

// Under ASan or LSan (the sanitizer builds, the fuzz smoke), the runtime's; absent otherwise.
extern "C" void __lsan_disable() __attribute__((weak));

int main(int argc, char** argv) {
  if (argc != 2 || ::fcntl(kReplyFd, F_GETFD) < 0) {
    std::fprintf(stderr,
                 "usage: uavrhc-mesh-reader FILE 3>REPLY (not a user command: import_mesh runs "
                 "it with fd 3 a pipe)\n");
    return 2;
  }
  limit_memory();
  // assimp's leaks are not reported here (whatever ASAN_OPTIONS says): this process ends right
  // after one file, so a leak costs nothing, and a report would turn the exit status of a file
  // that read well into a failure. Memory errors still end the process.
  if (__lsan_disable != nullptr) __lsan_disable();
  std::string reply;
  try {
    reply = uavrhc::internal::encode_mesh_parts(read_with_assimp(argv[1]));
  } catch (const Refusal& e) {
    reply = uavrhc::internal::encode_mesh_refusal(e.message);
  } catch (const std::bad_alloc&) {
    reply = uavrhc::internal::encode_mesh_refusal("out of memory reading it");
  } catch (const std::exception& e) {
    reply = uavrhc::internal::encode_mesh_refusal(std::string("assimp threw: ") + e.what());
  }
  return uavrhc::internal::write_all(kReplyFd, reply) ? 0 : 1;
}
