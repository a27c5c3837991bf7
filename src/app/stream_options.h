// Options of the streaming runtime shared by `render STORE` (and the viewer of stores): budgets, the
// screen-space error threshold, deterministic I/O, loader threads.
#pragma once

#include "app/usage_error.h"
#include "stream/streamer.h"

#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace ps::app {

#define STREAM_OPTIONS_HELP                                                                                 \
  "  --sse PIXELS            refine while a node's error projects to more than this (default 1)\n"          \
  "  --budget-splats N       splats drawn per frame, e.g. 500k, 4M (default 4M)\n"                          \
  "  --budget-gpu SIZE       GPU splat pool, e.g. 256M, 1G (default 1G; 32 bytes a splat)\n"                \
  "  --budget-upload SIZE    bytes uploaded to the GPU per frame (default 64M)\n"                           \
  "  --budget-cache SIZE     host cache of loaded payloads (default 1G)\n"                                  \
  "  --deterministic         model I/O: each frame loads what its upload budget allows and waits for it,\n" \
  "                          so frames and stats are reproducible (budgeted-frame tests)\n"                 \
  "  --threads N             loader threads (default 2; results never depend on it with --deterministic)\n"  \
  "  --fade FRAMES           cross-fade newly loaded children over their parents for FRAMES frames\n"        \
  "                          (default 4; 0 = switch at once). One converged image never fades.\n"

/// Sizes: a number with an optional K, M, G or T suffix (powers of 1024), e.g. 64M; std::invalid_argument
/// saying what was expected otherwise.
std::uint64_t parse_byte_size(const std::string& text);
/// Counts: a number with an optional k, M or G suffix (powers of 1000), e.g. 500k.
std::uint64_t parse_count(const std::string& text);

/// Registers the options above on `app`; each writes into `config` when given (what `config` holds
/// stays the default). Returns them, for any_given() ("stream options need a STORE").
std::vector<CLI::Option*> add_stream_options(CLI::App& app, stream::StreamConfig& config);

}  // namespace ps::app
