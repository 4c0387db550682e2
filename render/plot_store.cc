// A drawn figure out of its Plotter: PNG bytes (render/png.h's encoder) and SVG text (MathGL's
// writer, titled and described for search and screen readers).
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>

#include <mgl2/mgl.h>

#include "render/markup.h"
#include "render/plot.h"
#include "render/png.h"

namespace boomsim::render {

tl::expected<std::vector<std::uint8_t>, std::string> Plotter::png() const {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(canvas_.width) * canvas_.height * 3);
  if (!graph_->GetRGB(reinterpret_cast<char*>(rgb.data()), static_cast<int>(rgb.size()))) {
    return tl::unexpected(std::string("MathGL gave no picture"));
  }
  return encode_png(rgb.data(), canvas_.width, canvas_.height, canvas_.dpi,
                    canvas_.png_compression);
}

tl::expected<void, std::string> Plotter::store(const PlotSpec& spec, const std::string& name,
                                               const std::vector<FigureFormat>& formats,
                                               const FigureSink& sink) const {
  for (FigureFormat format : formats) {
    tl::expected<void, std::string> stored;
    if (format == FigureFormat::png) {
      auto bytes = png();
      if (!bytes) return tl::unexpected(name + ".png: " + bytes.error());
      stored = sink(name + ".png", *bytes);
    } else {
      auto text = svg(spec);
      if (!text) return tl::unexpected(name + ".svg: " + text.error());
      stored =
          sink(name + ".svg", {reinterpret_cast<const std::uint8_t*>(text->data()), text->size()});
    }
    if (!stored) return tl::unexpected(stored.error());
  }
  return {};
}

tl::expected<std::string, std::string> Plotter::svg(const PlotSpec& spec) const {
  // MathGL writes SVG only to a file: a private temp file, read back and removed. The name must
  // end in ".svg": MathGL gzips when it ends in 'z'. Its SVG writer is not thread-safe (it sets
  // the process's LC_NUMERIC; two threads writing at once gave empty files): one at a time.
  static std::mutex one_at_a_time;
  std::lock_guard lock(one_at_a_time);
  char path[] = "/tmp/boomsim-figure-XXXXXX.svg";
  const int fd = mkstemps(path, 4);
  if (fd < 0) return tl::unexpected(std::string("cannot create a temp file for the SVG"));
  close(fd);
  graph_->WriteSVG(path, spec.title.c_str());
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  std::remove(path);
  std::string svg = text.str();
  const std::size_t open = svg.find("<svg");
  const std::size_t open_end = open == std::string::npos ? open : svg.find('>', open);
  if (open_end == std::string::npos) return tl::unexpected(std::string("MathGL wrote no SVG"));
  // The creation date would make every file differ; the labels go in as <title> and <desc>,
  // since MathGL draws text as glyph outlines.
  if (std::size_t date = svg.find("<!--CreationDate:"); date != std::string::npos) {
    svg.erase(date, svg.find("-->", date) + 3 - date);
  }
  const std::size_t insert_at = svg.find('>', svg.find("<svg")) + 1;
  std::string meta = "\n<title>" + escape_xml(spec.title) +
                     "</title>\n<desc>x: " + escape_xml(spec.x.label) +
                     "; y: " + escape_xml(spec.y.label);
  for (const Curve& c : spec.curves) {
    if (!c.label.empty()) meta += "; curve: " + escape_xml(c.label);
  }
  svg.insert(insert_at, meta + "</desc>");
  return svg;
}

}  // namespace boomsim::render
