// The fuzz targets' bodies, shared by the libFuzzer executables (tests/fuzz/fuzz_main.cpp, clang builds
// with PHONGSPLAT_FUZZ=ON) and by the regular suite, which replays every kept input
// (tests/test_app_fuzz_regressions.cpp) so that a fixed crash stays fixed in every build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ps::fuzz {

/// The targets: "ply", "xyz", "las", "mesh" (OFF and OBJ), "splat_ply", "camera" (camera and camera
/// path JSON) and "store" (meta.json, hierarchy.bin, payloads and occupancy.vdb, see store_parts).
const std::vector<std::string>& targets();

/// Feeds `data` to target `target`'s reader as a file. Returns normally when the reader accepted the
/// input or rejected it with an InputError (the contract for bad input); any other exception, and any
/// crash or sanitizer report, is a finding: it calls std::abort() after printing what escaped.
void run(const std::string& target, const std::uint8_t* data, std::size_t size);

/// The store target's input: the store's files, each as a little-endian u32 length and its bytes, in
/// the order meta.json, hierarchy.bin, chunks/top.bin, chunks/0.bin, occupancy.vdb (missing files at the
/// end stay missing). store_input builds one from a store directory (for seed corpora).
std::vector<std::uint8_t> store_input(const std::string& store_dir);

}  // namespace ps::fuzz
