// `uavform compare`: two images within a tolerance.

#include <cstdio>

#include "app/cli.hpp"
#include "render/image_compare.hpp"
#include "render/png_io.hpp"

namespace uavform::app {

Command AddCompareCommand(CLI::App& app) {
  struct Args {
    std::string a, b;
    std::optional<std::string> diff;
    render::CompareTolerance tol;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("compare", "Compare two PNGs with a tolerance; exit 0 if they match, 1 if not, 2 if one cannot be read");
  c->add_option("A", a->a, "first image")->required();
  c->add_option("B", a->b, "second image")->required();
  c->add_option("--tolerance", a->tol.channel_tolerance, "per-channel difference a pixel may have and still pass")->capture_default_str();
  c->add_option("--min-pass", a->tol.min_pass_fraction, "fraction of pixels that must pass")->capture_default_str();
  c->add_option("--max-mean", a->tol.max_mean_abs_diff, "largest mean absolute channel difference")->capture_default_str();
  c->add_option("--diff", a->diff, "write an amplified difference image here");
  return {c, [a] {
            // An image that cannot be read is bad input (exit 2), not a difference (exit 1).
            auto read = [](const std::string& path) {
              try {
                return render::ReadPng(path);
              } catch (const std::exception& e) {
                throw BadInput(e.what());
              }
            };
            const render::RgbImage ia = read(a->a), ib = read(a->b);
            const render::CompareResult r = render::CompareImages(ia, ib, a->tol);
            std::printf("%s\n", r.Describe().c_str());
            if (a->diff && r.same_size) render::WritePng(*a->diff, render::DiffImage(ia, ib, a->tol));
            return r.match ? 0 : 1;
          }};
}

}  // namespace uavform::app
