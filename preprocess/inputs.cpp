#include "preprocess/inputs.h"

#include "io/input_error.h"
#include "io/laz.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace ps {

InputSet expand_inputs(const std::vector<std::string>& paths, const MeshSampling& sampling) {
  namespace fs = std::filesystem;
  static const std::vector<std::string> known = {".ply", ".xyz", ".pwn", ".xyzn", ".pts", ".las", ".laz", ".off", ".obj"};
  // (.csv files are read when named, but not gathered from folders: tile folders often hold an index.csv.)
  InputSet out;
  out.sampling = sampling;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      fs::directory_iterator it(p, ec);
      if (ec) throw InputError(p, 0, 0, "a readable folder (" + ec.message() + ")");
      for (const auto& e : it) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        std::error_code fe;
        if (e.is_regular_file(fe) && std::find(known.begin(), known.end(), ext) != known.end())
          found.push_back(e.path().string());
      }
      if (found.empty()) throw InputError(p, 0, 0, "a folder holding .ply, .xyz, .pwn, .xyzn, .pts, .las, .laz, .off or .obj files");
      std::sort(found.begin(), found.end());
      out.files.insert(out.files.end(), found.begin(), found.end());
    } else if (fs::exists(p, ec)) {
      out.files.push_back(p);
    } else {
      throw InputError(p, 0, 0, "an existing input file or folder");
    }
  }
  return out;
}

std::uint64_t decode_compressed_inputs(InputSet& inputs, const std::string& dir, int threads,
                                       const std::function<void(std::uint64_t, std::uint64_t)>& progress,
                                       std::size_t first_file, std::size_t last_file) {
  namespace fs = std::filesystem;
  // Ranges of a multiple of LASzip's default chunk (50,000 points), so that with that chunk size no
  // helper decodes points before its range only to drop them.
  constexpr std::uint64_t kRangePoints = 20 * 50000;
  std::vector<std::size_t> laz;
  for (std::size_t f = 0; f < inputs.files.size(); ++f)
    if (is_laz(inputs.files[f])) laz.push_back(f);
  inputs.read_from.assign(inputs.files.size(), std::string());
  for (const std::size_t f : laz) {
    char name[32];
    std::snprintf(name, sizeof name, "/%06zu.las", f);
    inputs.read_from[f] = dir + name;
  }
  laz.erase(std::remove_if(laz.begin(), laz.end(), [&](std::size_t f) { return f < first_file || f >= last_file; }),
            laz.end());
  if (laz.empty()) return 0;
  fs::create_directories(dir);
  struct Range {
    const LazToLas* file;
    std::uint64_t first, count;
  };
  std::vector<std::unique_ptr<LazToLas>> twins;
  std::vector<Range> ranges;
  std::uint64_t total = 0;
  for (const std::size_t f : laz) {
    twins.push_back(std::make_unique<LazToLas>(inputs.files[f], inputs.read_from[f]));
    const LazToLas& t = *twins.back();
    for (std::uint64_t first = 0; first < t.points(); first += kRangePoints)
      ranges.push_back({&t, first, std::min(kRangePoints, t.points() - first)});
    total += t.points();
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards done, error and progress
  std::uint64_t done = 0;
  std::exception_ptr error;
  auto worker = [&] {
    try {
      for (std::size_t i; !failed && (i = next++) < ranges.size();) {
        ranges[i].file->decode(ranges[i].first, ranges[i].count);
        std::lock_guard<std::mutex> lock(mutex);
        done += ranges[i].count;
        if (progress && !failed) progress(done, total);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  const std::size_t count = std::min<std::size_t>(std::size_t(std::max(1, threads)), ranges.size());
  std::vector<std::thread> workers;
  for (std::size_t w = 1; w < count; ++w) workers.emplace_back(worker);
  worker();  // this thread is one of them
  for (std::thread& t : workers) t.join();
  if (error) std::rethrow_exception(error);
  return total;
}

InputSet input_block(const InputSet& inputs, std::size_t first, std::size_t last) {
  InputSet out;
  out.sampling = inputs.sampling;
  out.expected_bounds = inputs.expected_bounds;
  last = std::min(last, inputs.files.size());
  first = std::min(first, last);
  out.files.assign(inputs.files.begin() + std::ptrdiff_t(first), inputs.files.begin() + std::ptrdiff_t(last));
  if (!inputs.read_from.empty())
    out.read_from.assign(inputs.read_from.begin() + std::ptrdiff_t(first), inputs.read_from.begin() + std::ptrdiff_t(last));
  if (!inputs.expected_counts.empty())
    out.expected_counts.assign(inputs.expected_counts.begin() + std::ptrdiff_t(first),
                               inputs.expected_counts.begin() + std::ptrdiff_t(last));
  return out;
}

std::pair<std::size_t, std::size_t> rank_block(const InputSet& inputs, int rank, int ranks) {
  // Rank r starts after the files that end by r/ranks of the running total of file sizes: each rank
  // about its share of the bytes (+1 a file, so empty files count).
  std::vector<std::uint64_t> ends;
  std::uint64_t total = 0;
  for (const std::string& f : inputs.files) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(f, ec);
    total += ec ? 1 : std::uint64_t(size) + 1;
    ends.push_back(total);
  }
  auto cut = [&](int r) -> std::size_t {
    if (r <= 0) return 0;
    if (r >= ranks) return inputs.files.size();
    const std::uint64_t target = std::uint64_t((long double)(total) * r / ranks);
    return std::size_t(std::upper_bound(ends.begin(), ends.end(), target) - ends.begin());  // files ending by it
  };
  return {cut(rank), cut(rank + 1)};
}

InputScan stream_inputs(const InputSet& inputs, const std::function<void(const PointSet&)>& visit,
                        const std::function<void(std::uint64_t)>& progress, const glm::dvec3& frame_origin) {
  InputScan scan;
  PointSet batch;
  const bool check = !inputs.expected_counts.empty();
  if (check && inputs.expected_counts.size() != inputs.files.size())
    throw std::logic_error("stream_inputs: expected_counts is not one count per file");
  for (std::size_t f = 0; f < inputs.files.size(); ++f) {
    const std::string& file = inputs.files[f];
    auto changed = [&](const std::string& what) {
      throw InputError(file, 0, 0,
                       "the contents the build's first pass read (" + what +
                           "): the file changed or became unreadable during the build; restore it and build again");
    };
    const bool twin = f < inputs.read_from.size() && !inputs.read_from[f].empty();
    auto source = open_point_source(twin ? inputs.read_from[f] : file, inputs.sampling);
    scan.has_normals |= source->info().has_normals;
    scan.all_normals &= source->info().has_normals;
    scan.has_colors |= source->info().has_colors;
    std::uint64_t from_file = 0;
    while (source->read(batch, 1 << 16)) {
      from_file += batch.size();
      if (check && from_file > inputs.expected_counts[f])
        changed(std::to_string(inputs.expected_counts[f]) + " samples, now more");
      for (const auto& p : batch.positions) {
        scan.bounds.extend(p);
        if (check && !inputs.expected_bounds.contains(p))
          changed("all samples inside the scanned bounds, now one outside");
      }
      if (frame_origin != glm::dvec3(0.0))
        for (auto& p : batch.positions) p -= frame_origin;
      scan.points += batch.size();
      visit(batch);
      if (progress) progress(scan.points);
    }
    if (check && from_file != inputs.expected_counts[f])
      changed(std::to_string(inputs.expected_counts[f]) + " samples, now " + std::to_string(from_file));
    scan.file_points.push_back(from_file);
    const ReadStats& s = source->stats();
    scan.stats.records += s.records;
    scan.stats.accepted += s.accepted;
    scan.stats.skipped_nonfinite += s.skipped_nonfinite;
    scan.stats.normals_invalid += s.normals_invalid;
  }
  return scan;
}

}  // namespace ps
