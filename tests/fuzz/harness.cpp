#include "harness.h"

#include "io/input_error.h"
#include "io/mesh.h"
#include "io/point_source.h"
#include "io/splat_ply.h"
#include "preprocess/store_verify.h"
#include "render/camera.h"
#include "render/camera_path.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <typeinfo>

namespace ps::fuzz {
namespace {

namespace fs = std::filesystem;

const char* kStoreFiles[] = {"meta.json", "hierarchy.bin", "chunks/top.bin", "chunks/0.bin", "occupancy.vdb"};

// A private scratch folder in memory when there is one (each run writes its input as a file).
const std::string& scratch() {
  static const std::string dir = [] {
    const std::string base = fs::exists("/dev/shm") ? "/dev/shm" : fs::temp_directory_path().string();
    const std::string d = base + "/phongsplat-fuzz-" + std::to_string(getpid());
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void write(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

void read_points(const std::string& path) {
  MeshSampling sampling;
  sampling.samples = 64;  // meshes are sampled: keep that cheap
  const auto source = open_point_source(path, sampling);
  PointSet batch;
  while (source->read(batch, 4096) > 0) {
  }
}

void store(const std::uint8_t* data, std::size_t size) {
  const std::string dir = scratch() + "/input.store";
  fs::remove_all(dir);
  fs::create_directories(dir + "/chunks");
  std::size_t at = 0;
  for (const char* name : kStoreFiles) {
    if (size - at < 4) break;
    const std::uint32_t n = std::uint32_t(data[at]) | std::uint32_t(data[at + 1]) << 8 |
                            std::uint32_t(data[at + 2]) << 16 | std::uint32_t(data[at + 3]) << 24;
    at += 4;
    const std::size_t take = std::min<std::size_t>(n, size - at);
    write(dir + "/" + name, data + at, take);
    at += take;
  }
  verify_store(dir);  // opens meta.json and the hierarchy, reads every payload and the occupancy grid
}

}  // namespace

const std::vector<std::string>& targets() {
  static const std::vector<std::string> t = {"ply", "xyz", "las", "mesh", "splat_ply", "camera", "store"};
  return t;
}

void run(const std::string& target, const std::uint8_t* data, std::size_t size) {
  try {
    if (target == "ply" || target == "xyz" || target == "las") {
      // LAS with a compression bit is LAZ, which goes to the Node.js helper (milliseconds a request, and
      // tests/test_io_laz.cpp's cases): here it stops at "LAZ input needs Node.js", so the target fuzzes
      // the C++ header checks at full speed.
      if (target == "las") ::setenv("PHONGSPLAT_NODE", "/nonexistent/node", 1);
      const std::string path = scratch() + "/input." + target;
      write(path, data, size);
      read_points(path);
    } else if (target == "mesh") {  // the first byte picks the format
      const std::string path = scratch() + (size > 0 && data[0] & 1 ? "/input.obj" : "/input.off");
      write(path, data + (size > 0), size - (size > 0));
      read_points(path);
    } else if (target == "splat_ply") {
      const std::string path = scratch() + "/input.ply";
      write(path, data, size);
      read_splat_ply(path);
    } else if (target == "camera") {  // the first byte picks a camera or a camera path
      const std::string path = scratch() + "/input.json";
      write(path, data + (size > 0), size - (size > 0));
      if (size > 0 && data[0] & 1)
        render::read_camera_path(path);
      else
        render::read_camera_json(path);
    } else if (target == "store") {
      store(data, size);
    } else {
      std::fprintf(stderr, "fuzz: unknown target %s\n", target.c_str());
      std::abort();
    }
  } catch (const InputError&) {
    // the contract for bad input
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: a %s escaped instead of an InputError: %s\n", target.c_str(),
                 typeid(e).name(), e.what());
    std::abort();
  }
}

std::vector<std::uint8_t> store_input(const std::string& store_dir) {
  std::vector<std::uint8_t> out;
  for (const char* name : kStoreFiles) {
    std::ifstream in(store_dir + "/" + name, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    const auto n = std::uint32_t(bytes.size());
    for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(n >> (8 * k)));
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  return out;
}

}  // namespace ps::fuzz
