// `phongsplat tradeoff`: the speed/accuracy trade of flat, Gouraud-blended and Phong splats, measured
// (tradeoff.h) and written as a CSV, plots, contact sheets and a report.
#include "app/commands.h"
#include "app/render_store.h"
#include "app/stream_options.h"
#include "app/tradeoff.h"
#include "io/store_format.h"
#include "render/gl_context.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <tuple>

namespace ps::app {
namespace {

constexpr const char* kHelp =
    "usage: phongsplat tradeoff INPUT -o REPORT_DIR [options]\n"
    "       phongsplat tradeoff STORE -o REPORT_DIR [--sse LIST] [--budgets LIST] [options]\n"
    "\n"
    "Fits INPUT (a mesh, sampled, or a point set) at several tolerances, renders every shading mode from the\n"
    "same views, and measures each picture against a reference: the mesh itself drawn by the ground-truth\n"
    "renderer (per-pixel Phong shading of its triangles), or for point sets the finest fit in Phong mode.\n"
    "\n"
    "Metrics, per mode, epsilon and view (results.csv; rows with view \"all\" average the views):\n"
    "  psnr_db, ssim         colour on the pixels both pictures cover, --inset pixels inside both silhouettes\n"
    "                        (full-image PSNR is dominated by where the edges fall and hides the shading)\n"
    "  median_normal_deg,    angle between the eye-space normals of the two pictures on those pixels\n"
    "  rms_normal_deg        (orientation ignored), from the renderers' normal images\n"
    "  silhouette_fraction   pixels covered by one picture and not the other, over the reference's pixels\n"
    "  splats, bytes         splats drawn and their size as a store holds them (32 bytes each)\n"
    "  ms_frame              median wall time of --repeat frames, all passes, on this machine's GL\n"
    "Equal quality: for each mode the splats needed to reach the best PSNR (and the smallest median angle)\n"
    "every mode reaches, interpolated between measured points; the ratios gouraud/phong and flat/phong.\n"
    "\n"
    "Writes REPORT_DIR/results.csv, report.md, contact_sheet.png (view 0: the reference, then one column per\n"
    "epsilon, one row per mode), error_sheet.png (the same as heat maps: black = equal, red, yellow, white =\n"
    "32 levels or more; blue = silhouette), and plots/*.png through tools/plot_tradeoff.py (needs\n"
    "python3-matplotlib; $PHONGSPLAT_PLOT names another script).\n"
    "\n"
    "options:\n"
    "  -o, --output DIR        the report folder (created; files in it are replaced)\n"
    "  --modes LIST            of flat, gouraud, phong (default all three)\n"
    "  --epsilons LIST         tolerances as fractions of the bounding-box diagonal\n"
    "                          (default 0.001,0.002,0.004,0.008,0.016); auto, auto/N, auto*F: relative to\n"
    "                          `fit --epsilon auto` of INPUT (3 x its noise, at least 1/10 of its spacing)\n"
    "  --reference-input FILE  the reference is FILE's mesh or finest fit instead of INPUT's (e.g. the same\n"
    "                          surface sampled without noise)\n"
    "  --reference R           mesh (default for mesh input) or finest (a fit at a quarter of the smallest\n"
    "                          epsilon, Phong splats; the only choice for point sets)\n"
    "  --views N               views around the model, 360/N degrees apart from --view (default 4)\n"
    "  --inset PX              shading compared this many pixels inside both silhouettes (default 2)\n"
    "  --repeat N              frames timed per picture, the median kept (default 3)\n"
    "  --crease-angle DEG|auto the fits' crease angle, as for `fit` (default auto; 180: no clip lines)\n"
    "  --samples N             mesh input: samples to fit (default 400000)\n"
    "  --size WxH              picture size (default 400x400)\n"
    "  --view, --up, --fov, --background, --sigma, --blend-depth: as for `render`\n"
    "  --quiet                 no progress on stderr\n"
    "STORE (from `phongsplat build`): every mode at every --sse (default 4,2,1,0.5) and splat budget (default\n"
    "none; e.g. 20k,100k,none), each picture the deterministic runtime's converged frame; the reference is the\n"
    "converged frame at --reference-sse PX (default 0.1), no budget, Phong splats, or with --reference-input\n"
    "FILE ground truth: FILE's mesh drawn as a mesh (or with --reference finest, and for a point set, FILE fitted\n"
    "at a quarter of the store's epsilon), from the same views, in the input's coordinates (it must overlap\n"
    "the store's bounds). splats = splats drawn.\n"
    "  -h, --help              this text\n";

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, sep);) out.push_back(item);
  return out;
}

// Pictures side by side: `cells` in row-major order, `columns` wide, a 4-pixel white gap.
render::Image sheet(const std::vector<const render::Image*>& cells, int columns) {
  const int gap = 4, w = cells.front()->width, h = cells.front()->height;
  const int rows = int((cells.size() + std::size_t(columns) - 1) / std::size_t(columns));
  render::Image out;
  out.width = columns * w + (columns + 1) * gap, out.height = rows * h + (rows + 1) * gap;
  out.rgba.assign(std::size_t(out.width) * std::size_t(out.height) * 4, 255);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!cells[i]) continue;
    const int x0 = gap + int(i % std::size_t(columns)) * (w + gap), y0 = gap + int(i / std::size_t(columns)) * (h + gap);
    for (int y = 0; y < h; ++y)
      std::copy_n(&cells[i]->rgba[std::size_t(y) * std::size_t(w) * 4], std::size_t(w) * 4,
                  &out.rgba[(std::size_t(y0 + y) * std::size_t(out.width) + std::size_t(x0)) * 4]);
  }
  return out;
}

struct Summary {  // one (mode, setting), averaged over the views
  render::ShadingMode mode;
  double sse = 0.0;
  std::uint64_t budget = 0;
  double epsilon_relative = 0.0, psnr = 0.0, ssim = 0.0, median_deg = 0.0, rms_deg = 0.0, silhouette = 0.0, ms = 0.0;
  std::size_t splats = 0, clipped = 0, views = 0;
};

using tradeoff_detail::number;

std::vector<render::ShadingMode> parse_modes(const std::string& text) {
  std::vector<render::ShadingMode> out;
  for (const std::string& m : split(text, ',')) out.push_back(render::parse_shading_mode(m));
  return out;
}

/// --epsilons: fractions of the diagonal in (0, 1), and auto, auto/N, auto*F (relative to the data-driven
/// tolerance): the fractions and the factors.
std::pair<std::vector<double>, std::vector<double>> parse_epsilons(const std::string& text) {
  std::pair<std::vector<double>, std::vector<double>> out;
  for (const std::string& e : split(text, ',')) {
    if (e.rfind("auto", 0) == 0) {
      double f = 1.0;
      if (e.size() > 4) {
        if (e[4] != '/' && e[4] != '*') throw std::invalid_argument("expected auto, auto/N or auto*F, got '" + e + "'");
        try {
          f = parse_number(e.substr(5), 1e-300, 1e300);
        } catch (const std::invalid_argument&) {
          throw std::invalid_argument("expected auto, auto/N or auto*F, got '" + e + "'");
        }
        if (e[4] == '/') f = 1.0 / f;
      }
      out.second.push_back(f);
      continue;
    }
    double v = 0.0;
    try {
      v = parse_number(e, 0.0, 1.0);
    } catch (const std::invalid_argument&) {
      v = 0.0;
    }
    if (!(v > 0.0) || !(v < 1.0))
      throw std::invalid_argument("expected fractions of the diagonal in (0, 1), got '" + e + "'");
    out.first.push_back(v);
  }
  return out;
}

std::vector<double> parse_sse_list(const std::string& text) {
  std::vector<double> out;
  for (const std::string& v : split(text, ',')) {
    double x = 0.0;
    try {
      x = parse_number(v, 0.0, 1e300);
    } catch (const std::invalid_argument&) {
    }
    if (!(x > 0.0)) throw std::invalid_argument("expected pixels > 0, got '" + v + "'");
    out.push_back(x);
  }
  return out;
}

std::vector<std::uint64_t> parse_budget_list(const std::string& text) {
  std::vector<std::uint64_t> out;
  for (const std::string& v : split(text, ',')) out.push_back(v == "none" ? 0 : parse_count(v));
  return out;
}

}  // namespace

int cmd_tradeoff(const Arguments& args) {
  CLI::App app("phongsplat tradeoff", "tradeoff");
  setup_cli(app, kHelp);
  TradeoffOptions o;
  std::optional<std::string> output;
  std::optional<std::vector<double>> sse_list;
  std::optional<std::vector<std::uint64_t>> budget_list;
  std::optional<long long> views, inset, repeat;
  std::optional<double> reference_sse;
  std::vector<std::string> inputs;
  add_text(app, "-o,--output", output, "DIR");
  add_render_options(app, o.render);
  add_parsed(app, "--modes", o.modes, parse_modes, "LIST");
  add_value(app, "--epsilons", parse_epsilons, [&o](const std::pair<std::vector<double>, std::vector<double>>& e) {
    o.epsilons = e.first, o.auto_factors = e.second;
  }, "LIST");
  add_value(app, "--reference", [](const std::string& t) {
    if (t != "mesh" && t != "finest") throw std::invalid_argument("expected mesh or finest, got '" + t + "'");
    return t == "mesh";
  }, [&o](bool mesh) { o.mesh_reference = mesh; }, "R");
  add_whole(app, "--views", views, 1, 64);
  add_whole(app, "--inset", inset, 0, 32);
  add_whole(app, "--repeat", repeat, 1, 100);
  add_number_or_word(app, "--crease-angle", o.crease_angle_deg, "auto", 0.0, 180.0);
  add_parsed(app, "--reference-input", o.reference_input, [](const std::string& t) { return t; }, "FILE");
  add_parsed(app, "--sse", sse_list, parse_sse_list, "LIST");
  add_parsed(app, "--budgets", budget_list, parse_budget_list, "LIST");
  add_number(app, "--reference-sse", reference_sse, 0.01, 100.0);
  add_positionals(app, inputs);
  if (!parse_cli(app, args)) return 0;
  if (app.get_option("--mode")->count()) throw UsageError("--mode is not an option of tradeoff: use --modes");
  if (!o.render.size_given) o.render.width = o.render.height = 400;
  if (!o.render.samples_given) o.render.sampling.samples = 400000;
  o.views = int(views.value_or(o.views));
  o.inset = int(inset.value_or(o.inset));
  o.repeat = int(repeat.value_or(o.repeat));
  o.quiet = o.render.quiet;
  if (inputs.size() != 1) throw UsageError("expected exactly one INPUT, got " + std::to_string(inputs.size()));
  if (!output) throw UsageError("-o REPORT_DIR is required");
  const bool store = is_store(inputs[0]);
  if (o.modes.empty() || (o.epsilons.empty() && o.auto_factors.empty()))
    throw UsageError("--modes and --epsilons need at least one entry");
  std::sort(o.epsilons.begin(), o.epsilons.end());

  if (!store && (sse_list || budget_list || reference_sse))
    throw UsageError("--sse, --budgets and --reference-sse need a STORE");
  if (store && app.get_option("--epsilons")->count())
    throw UsageError("--epsilons are a fit's settings: a STORE's are --sse and --budgets");
  if (store && o.reference_input.empty() && app.get_option("--reference")->count())
    throw UsageError("--reference chooses how --reference-input is drawn: a STORE without it is its own reference "
                     "(--reference-sse)");
  if (store && !o.reference_input.empty() && reference_sse)
    throw UsageError("--reference-sse is the store's own reference: not with --reference-input");
  auto context = render::create_headless_context();
  auto say = [&](const std::string& line) {
    if (!o.quiet) std::fprintf(stderr, "tradeoff: %s\n", line.c_str());
  };
  std::vector<double> sse = sse_list.value_or(std::vector<double>{4.0, 2.0, 1.0, 0.5});
  std::sort(sse.rbegin(), sse.rend());
  const std::vector<std::uint64_t> budgets = budget_list.value_or(std::vector<std::uint64_t>{0});
  namespace fs = std::filesystem;
  fs::create_directories(*output);  // first: a folder that cannot be made fails before the sweep, not after
  const TradeoffResult r = store ? run_store_tradeoff(inputs[0], o, sse, budgets, reference_sse.value_or(0.1), say)
                                 : run_tradeoff(inputs[0], o, say);
  const std::string dir = *output;

  // results.csv: one row per picture, then one per (mode, epsilon) over all views.
  using Key = std::tuple<int, double, double, std::uint64_t>;  // mode, epsilon, sse, budget
  std::map<Key, Summary> summaries;
  std::ostringstream csv;
  csv << "mode,epsilon_relative,epsilon,splats,clipped_splats,bytes,view,compared_pixels,psnr_db,ssim,"
         "median_normal_deg,rms_normal_deg,silhouette_pixels,silhouette_fraction,ms_frame,sse_px,budget_splats\n";
  for (const TradeoffRow& row : r.rows) {
    const ShadingErrors& e = row.errors;
    csv << render::to_string(row.mode) << ',' << row.epsilon_relative << ',' << number(row.epsilon, 8) << ','
        << row.splats << ',' << row.clipped_splats << ',' << row.bytes << ',' << row.view << ',' << e.compared << ','
        << number(e.psnr_db) << ',' << number(e.ssim, 5) << ',' << number(e.median_normal_deg) << ','
        << number(e.rms_normal_deg) << ',' << e.silhouette_pixels << ',' << number(e.silhouette_fraction) << ','
        << number(row.ms_frame) << ',' << row.sse_px << ',' << row.budget_splats << '\n';
    Summary& s = summaries[Key{int(row.mode), row.epsilon_relative, -row.sse_px, row.budget_splats}];
    s.mode = row.mode, s.epsilon_relative = row.epsilon_relative, s.clipped = row.clipped_splats;
    s.sse = row.sse_px, s.budget = row.budget_splats;
    s.splats = std::max(s.splats, row.splats);  // a store draws a different cut per view: the largest
    s.psnr += e.psnr_db, s.ssim += e.ssim, s.median_deg += e.median_normal_deg, s.rms_deg += e.rms_normal_deg;
    s.silhouette += e.silhouette_fraction, s.ms += row.ms_frame, ++s.views;
  }
  for (auto& [key, s] : summaries) {
    const double n = double(s.views);
    s.psnr /= n, s.ssim /= n, s.median_deg /= n, s.rms_deg /= n, s.silhouette /= n, s.ms /= n;
    csv << render::to_string(s.mode) << ',' << s.epsilon_relative << ',' << number(s.epsilon_relative * r.diagonal, 8)
        << ',' << s.splats << ',' << s.clipped << ',' << 32 * s.splats << ",all,," << number(s.psnr) << ','
        << number(s.ssim, 5) << ',' << number(s.median_deg) << ',' << number(s.rms_deg) << ",," << number(s.silhouette)
        << ',' << number(s.ms) << ',' << s.sse << ',' << s.budget << '\n';
  }
  const std::string csv_text = csv.str();
  write_file_atomic(dir + "/results.csv", csv_text.data(), csv_text.size());

  // Sheets: the reference, then a column per epsilon; a row per mode.
  const std::size_t settings = r.settings;
  const int columns = int(settings) + 1;
  std::vector<const render::Image*> pictures, heats;
  for (std::size_t m = 0; m < o.modes.size(); ++m) {
    pictures.push_back(&r.reference_image);
    heats.push_back(&r.reference_image);
    for (std::size_t e = 0; e < settings; ++e) {
      pictures.push_back(&r.images[e * o.modes.size() + m]);
      heats.push_back(&r.heat_maps[e * o.modes.size() + m]);
    }
  }
  render::write_png(dir + "/contact_sheet.png", sheet(pictures, columns));
  render::write_png(dir + "/error_sheet.png", sheet(heats, columns));

  // Equal quality: the best PSNR (smallest median angle) every mode reaches, and the splats each needs.
  double psnr_level = 1e300, angle_level = -1e300;
  std::map<int, std::vector<std::pair<double, double>>> psnr_curve, angle_curve;
  for (const auto& [key, s] : summaries) {
    psnr_curve[std::get<0>(key)].push_back({double(s.splats), s.psnr});
    angle_curve[std::get<0>(key)].push_back({double(s.splats), s.median_deg});
  }
  for (const auto& [mode, curve] : psnr_curve) {
    double best = -1e300;
    for (const auto& p : curve) best = std::max(best, p.second);
    psnr_level = std::min(psnr_level, best);
  }
  for (const auto& [mode, curve] : angle_curve) {
    double best = 1e300;
    for (const auto& p : curve) best = std::min(best, p.second);
    angle_level = std::max(angle_level, best);
  }
  std::ostringstream md, ratios;
  auto ratio_lines = [&](const char* metric, double level, bool higher, const auto& curves, const char* unit) {
    std::map<int, std::optional<Reach>> need;
    for (const auto& [mode, curve] : curves) need[mode] = splats_to_reach(curve, level, higher);
    ratios << "At " << metric << " " << number(level) << unit << ":";
    for (const auto& [mode, n] : need)
      ratios << " " << render::to_string(render::ShadingMode(mode)) << " "
             << (n ? (n->at_coarsest ? "<= " : "") + number(n->splats, 5) : "-") << " splats;";
    const auto phong = need.find(int(render::ShadingMode::phong));
    if (phong != need.end() && phong->second)
      for (const render::ShadingMode m : {render::ShadingMode::gouraud, render::ShadingMode::flat}) {
        const auto it = need.find(int(m));
        if (it == need.end() || !it->second) continue;
        // Phong reached at its coarsest setting: it might need fewer, so the ratio is a lower bound.
        const char* bound = phong->second->at_coarsest && !it->second->at_coarsest ? ">= " : "";
        ratios << " " << render::to_string(m) << "/phong " << bound
               << number(it->second->splats / phong->second->splats, 3) << ";";
      }
    ratios << "\n";
  };
  ratio_lines("PSNR", psnr_level, true, psnr_curve, " dB");
  ratio_lines("median normal angle", angle_level, false, angle_curve, " deg");
  std::fputs(ratios.str().c_str(), stdout);

  md << "# Speed/accuracy trade: " << fs::path(inputs[0]).filename().string() << "\n\n"
     << "`phongsplat tradeoff " << inputs[0] << "` : " << r.samples << " samples, bounding-box diagonal "
     << number(r.diagonal) << ", " << o.views << " views of " << o.render.width << "x" << o.render.height
     << ", reference: " << r.reference << ". Shading compared " << o.inset
     << " pixels inside both silhouettes; silhouettes separately. ";
  if (!store)
    md << "The samples' noise about their local planes " << number(r.noise) << ", spacing " << number(r.spacing)
       << ": auto epsilon " << number(r.auto_epsilon) << " = " << number(r.auto_epsilon / r.diagonal)
       << " x diagonal. Median angle between neighbouring normals " << number(r.neighbor_angle_deg, 3)
       << " degrees; crease angle of the fits " << number(r.crease_angle_deg, 3) << " degrees"
       << (o.crease_angle_deg ? " (given). " : " (auto). ");
  md << "GL: " << context->description() << ".\n\n"
     << (store ? "| mode | --sse | splat budget | splats drawn (most of the views) | PSNR dB | SSIM | median angle | "
                 "RMS angle | silhouette | ms / frame |\n|---|---|---|---|---|---|---|---|---|---|\n"
               : "| mode | epsilon / diagonal | splats | clip-lined | PSNR dB | SSIM | median angle | RMS angle | "
                 "silhouette | ms / frame |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [key, s] : summaries) {
    md << "| " << render::to_string(s.mode) << " | ";
    if (store) md << s.sse << " | " << (s.budget ? std::to_string(s.budget) : std::string("none")) << " | " << s.splats;
    else md << s.epsilon_relative << " | " << s.splats << " | " << s.clipped;
    md << " | " << number(s.psnr) << " | " << number(s.ssim, 4) << " | " << number(s.median_deg, 3) << "° | "
       << number(s.rms_deg, 3) << "° | " << number(100.0 * s.silhouette, 3) << "% | " << number(s.ms, 4) << " |\n";
  }
  md << "\n## Equal quality\n\n" << ratios.str()
     << "\n(Splats interpolated log-linearly between the measured settings that bracket the level; \"-\": not "
        "reached; \"<=\": reached at the coarsest setting measured, so the ratio against it is a lower bound "
        "\">=\": add coarser --epsilons to close it.)\n\n## Pictures\n\n![contact sheet](contact_sheet.png)\n\n![errors](error_sheet.png)\n\n"
        "First column: the reference; then one column per setting (epsilons smallest first; for a store each "
        "--sse, largest first, with each budget); one row per mode (";
  for (std::size_t m = 0; m < o.modes.size(); ++m) md << (m ? ", " : "") << render::to_string(o.modes[m]);
  md << "). Heat maps: black = equal, red, yellow, white = 32 levels or more; blue = covered by one only.\n\n";

  // Plots: a maintained library (matplotlib) through a script; the report says when it could not run.
  const char* script_env = std::getenv("PHONGSPLAT_PLOT");
  const std::string script = script_env ? script_env : PHONGSPLAT_PLOT_SCRIPT;
  // Debian's interpreter first: python3-matplotlib is installed for it (a python3 earlier on PATH, e.g.
  // a pyenv one, may lack it).
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string command = python + " '" + script + "' '" + dir + "/results.csv' '" + dir + "/plots'";
  const bool plotted = fs::exists(script) && std::system(command.c_str()) == 0;
  if (plotted)
    md << "## Plots\n\n![PSNR against splats](plots/psnr_vs_splats.png)\n![angle against splats]"
          "(plots/angle_vs_splats.png)\n![PSNR against frame time](plots/psnr_vs_ms.png)\n";
  else
    std::fprintf(stderr, "tradeoff: no plots (%s failed: is python3-matplotlib installed?)\n", command.c_str());
  const std::string report = md.str();
  write_file_atomic(dir + "/report.md", report.data(), report.size());
  if (!o.quiet) std::fprintf(stderr, "tradeoff: wrote %s/report.md\n", dir.c_str());
  return 0;
}

}  // namespace ps::app
