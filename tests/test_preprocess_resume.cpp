// `build --resume` and its plan.json: a build stopped after its chunks resumes from the plan, and a damaged
// plan (a member missing, a short array, a wrong type, values out of range, not JSON at all) makes the
// build start over and write the same store instead of crashing or trusting what it cannot place.
#include "preprocess/build_store.h"

#include "geom/analytic_surfaces.h"

#include "test_tmp.h"
#include "xyz_fixture.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

namespace ps {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string tmp(const std::string& name) {
  return test::scratch("preprocess_resume_" + name);
}

std::map<std::string, std::string> files_of(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "meta.json")  // meta.json holds timings
      out[fs::relative(e.path(), dir).string()] = test::slurp(e.path().string());
  return out;
}

struct Stopped : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// 40k sphere samples at a 16 MiB budget (chunks of at most ~10k samples): several chunks, a few seconds.
BuildOptions options(const std::string& input, const std::string& output) {
  BuildOptions o;
  o.inputs = {input};
  o.output = output;
  o.memory_bytes = 16ull << 20;
  o.threads = 2;
  o.epsilon = 2e-3;
  o.force = true;
  return o;
}

TEST(Resume, ADamagedPlanMakesTheBuildStartOverAndWriteTheSameStore) {
  const std::string input = tmp("sphere.xyz");
  test::write_xyz(input, sample_analytic(AnalyticSurface::sphere, 40000, 21));
  const BuildOptions reference = options(input, tmp("reference.store"));
  ASSERT_GT(build_store(reference).chunks, 1u) << "the fixture should have several chunks";
  const auto expected = files_of(reference.output);

  // A build stopped when its chunks are done (an exception out of the progress callback, as a kill would
  // leave it but deterministic): plan.json and every chunk's results stay in <store>.building.
  BuildOptions o = options(input, tmp("stopped.store"));
  const std::string work = o.output + ".building", pristine = tmp("pristine.building");
  fs::remove_all(o.output);
  fs::remove_all(work);
  BuildProgress stop;
  stop.finished = [](const std::string& phase, double, std::uint64_t) {
    if (phase == "chunks") throw Stopped("stopped after the chunks");
  };
  ASSERT_THROW(build_store(o, stop), Stopped);
  ASSERT_TRUE(fs::exists(work + "/plan.json"));
  fs::remove_all(pristine);
  fs::copy(work, pristine, fs::copy_options::recursive);
  const std::string text = test::slurp(work + "/plan.json");
  const json plan = json::parse(text);
  ASSERT_TRUE(plan.contains("signature") && plan.contains("cube") && plan.contains("chunks")) << text;

  // Damaged plans that keep the signature (so that the reader gets past it), and two that are not plans.
  auto edited = [&](const std::function<void(json&)>& edit) {
    json p = plan;
    edit(p);
    return p.dump();
  };
  const std::vector<std::pair<std::string, std::string>> damaged = {
      {"no cube", edited([](json& p) { p.erase("cube"); })},
      {"a cube of 3 numbers", edited([](json& p) { p["cube"].erase(3); })},
      {"an empty cube", edited([](json& p) { p["cube"] = json::array(); })},
      {"a cube size as a string", edited([](json& p) { p["cube"][3] = "big"; })},
      {"no count_level", edited([](json& p) { p.erase("count_level"); })},
      {"a count_level as a string", edited([](json& p) { p["count_level"] = "3"; })},
      {"a count_level of 200", edited([](json& p) { p["count_level"] = 200; })},
      {"no points", edited([](json& p) { p.erase("points"); })},
      {"bounds of 5 numbers", edited([](json& p) { p["bounds"].erase(5); })},
      {"no chunks", edited([](json& p) { p.erase("chunks"); })},
      {"chunks as an object", edited([](json& p) { p["chunks"] = json::object(); })},
      {"a chunk of 3 numbers", edited([](json& p) {
         p["chunks"][0] = {0, 0, 0};
       })},
      {"a chunk key outside its level", edited([](json& p) { p["chunks"][0][1] = 1u << 30; })},
      {"a chunk dropped", edited([](json& p) { p["chunks"].erase(0); })},
      {"truncated", text.substr(0, text.size() / 2)},
      {"an array", "[1, 2, 3]"},
      {"empty", ""},
  };
  o.resume = true;
  auto resume_with = [&](const std::string& plan_text) {
    fs::remove_all(o.output);
    fs::remove_all(work);
    fs::copy(pristine, work, fs::copy_options::recursive);
    std::ofstream(work + "/plan.json", std::ios::binary | std::ios::trunc) << plan_text;
    return build_store(o);
  };
  // The intact plan is reused (so the cases below do reach the plan reader).
  {
    const BuildReport r = resume_with(text);
    EXPECT_TRUE(r.resumed);
    EXPECT_TRUE(files_of(o.output) == expected) << "the resumed store differs";
  }
  for (const auto& [name, bytes] : damaged) {
    SCOPED_TRACE(name);
    BuildReport r;
    ASSERT_NO_THROW(r = resume_with(bytes));
    EXPECT_FALSE(r.resumed) << "a plan.json with " << name << " was trusted";
    EXPECT_TRUE(files_of(o.output) == expected) << "the store rebuilt after a plan.json with " << name << " differs";
  }
}

}  // namespace
}  // namespace ps
