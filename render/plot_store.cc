// A Plotter's life and what leaves it: its graph (made and used in MathGL's turn), PNG bytes
// (render/png.h's encoder) and SVG text (MathGL's writer, titled and described for search and
// screen readers), and the storing thread that encodes figures and hands them to their sink while
// the next one is drawn.
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <mgl2/mgl.h>

#include "render/markup.h"
#include "render/plot.h"
#include "render/png.h"
#include "sim/guarded.h"

// libgomp's, which MathGL links (declared here: clang, which builds the sanitizer tree, has no
// omp.h without its own OpenMP runtime).
extern "C" void omp_set_num_threads(int threads);

namespace boomsim::render {
namespace {

// The graph (MathGL touches all of its 62 MB canvas here), in mathgl_turn.
// MathGL rasterises with OpenMP, whose idle threads spin (GOMP's default wait policy): half the
// CPU time of drawing the six paper figures went to that, for no gain in wall time on 2 cores
// (figures_bench). One thread per drawing thread (an OpenMP setting is the calling thread's;
// studies draw on several); MathGL's own thread count too. Set before the graph is made: its
// constructor clears the canvas with OpenMP loops already.
std::unique_ptr<mglGraph> new_graph(const Canvas& canvas) {
  omp_set_num_threads(1);
  static std::once_flag one_mathgl_thread;
  std::call_once(one_mathgl_thread, [] { mgl_set_num_thr(1); });
  return std::make_unique<mglGraph>(0, canvas.width, canvas.height);
}

tl::expected<std::vector<std::uint8_t>, std::string> encoded(const std::vector<std::uint8_t>& rgb,
                                                             const Canvas& canvas) {
  if (rgb.empty()) return tl::unexpected(std::string("MathGL gave no picture"));
  return encode_png(rgb.data(), canvas.width, canvas.height, canvas.dpi, canvas.png_compression);
}

// One stored figure, taken from the graph: what the storing thread encodes and hands on.
struct Taken {
  std::string name;
  std::vector<FigureFormat> formats;
  std::vector<std::uint8_t> rgb;  // where formats have PNG
  std::string svg;                // where formats have SVG
  FigureSink sink;
};

}  // namespace

// The storing thread: takes figures in order, at most kWaiting waiting (each a 4.8 MB picture
// at the paper's canvas), and keeps the first error.
class Plotter::Storing {
 public:
  Storing(const Canvas& canvas, bool png) : canvas_(canvas), thread_([this, png] { run(png); }) {}
  ~Storing() {
    {
      std::lock_guard lock(mutex_);
      closing_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }

  tl::expected<void, std::string> add(Taken figure) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return error_ || waiting_.size() < kWaiting; });
    if (error_) return tl::unexpected(*error_);
    waiting_.push_back(std::move(figure));
    changed_.notify_all();
    return {};
  }

  tl::expected<void, std::string> done() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return waiting_.empty() && !busy_; });
    if (error_) return tl::unexpected(*error_);
    return {};
  }

 private:
  static constexpr std::size_t kWaiting = 2;

  // An exception must not leave this thread (it would end the process): it is the error.
  void run(bool png) {
    // The PNG encoder's module loads here, while the first figure is drawn (once per process);
    // an error where it cannot be loaded comes with the first PNG.
    std::optional<std::string> thrown;
    if (png) thrown = exception_from([] { (void)prepare_png_encoder(); });
    std::unique_lock lock(mutex_);
    if (thrown) error_ = "loading the PNG encoder: " + *thrown;
    for (;;) {
      changed_.wait(lock, [&] { return closing_ || !waiting_.empty(); });
      if (waiting_.empty()) return;
      Taken figure = std::move(waiting_.front());
      waiting_.pop_front();
      busy_ = true;
      const bool skip = error_.has_value();
      lock.unlock();
      std::optional<std::string> failed;
      if (!skip) {
        if (auto e = exception_from([&] { failed = hand_on(figure); }))
          failed = figure.name + ": " + *e;
      }
      lock.lock();
      busy_ = false;
      if (failed && !error_) error_ = std::move(failed);
      changed_.notify_all();
    }
  }

  std::optional<std::string> hand_on(const Taken& figure) const {
    for (FigureFormat format : figure.formats) {
      tl::expected<void, std::string> stored;
      if (format == FigureFormat::png) {
        auto bytes = encoded(figure.rgb, canvas_);
        if (!bytes) return figure.name + ".png: " + bytes.error();
        stored = figure.sink(figure.name + ".png", *bytes);
      } else {
        stored = figure.sink(
            figure.name + ".svg",
            {reinterpret_cast<const std::uint8_t*>(figure.svg.data()), figure.svg.size()});
      }
      if (!stored) return stored.error();
    }
    return std::nullopt;
  }

  const Canvas canvas_;
  std::mutex mutex_;  // guards what follows
  std::condition_variable changed_;
  std::deque<Taken> waiting_;
  bool busy_ = false;
  bool closing_ = false;
  std::optional<std::string> error_;
  std::thread thread_;  // last: it starts once the rest is made
};

namespace {

std::mutex& mathgl() {
  static std::mutex turn;
  // A process forked while another thread draws (a study's plug-in variants, forked by the
  // Python package from its workers) would inherit the turn taken by a thread it lacks, and its
  // own figures would wait for ever: fork waits for the turn, and both sides give it back.
  static const int at_fork =
      pthread_atfork([] { mathgl().lock(); }, [] { mathgl().unlock(); }, [] { mathgl().unlock(); });
  (void)at_fork;
  return turn;
}

}  // namespace

std::unique_lock<std::mutex> mathgl_turn() {
  return std::unique_lock(mathgl());
}

Plotter::Plotter(const Canvas& canvas, bool png)
    : canvas_(canvas), storing_(std::make_unique<Storing>(canvas, png)) {
  const auto turn = mathgl_turn();
  graph_ = new_graph(canvas);
  graph_->LoadFont("heros");
}

Plotter::Plotter(const FigureSpec& spec) : Plotter(spec.canvas, draws_png(spec)) {}

Plotter::~Plotter() {
  storing_.reset();  // what was stored is in its sink (or failed) first
  const auto turn = mathgl_turn();
  graph_.reset();
}

std::vector<std::uint8_t> Plotter::picture() const {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(canvas_.width) * canvas_.height * 3);
  const auto turn = mathgl_turn();  // MathGL rasterises here
  if (!graph_->GetRGB(reinterpret_cast<char*>(rgb.data()), static_cast<int>(rgb.size())))
    rgb.clear();
  return rgb;
}

tl::expected<std::vector<std::uint8_t>, std::string> Plotter::png() const {
  return encoded(picture(), canvas_);
}

tl::expected<void, std::string> Plotter::store(const PlotSpec& spec, const std::string& name,
                                               const std::vector<FigureFormat>& formats,
                                               const FigureSink& sink) {
  Taken figure{name, formats, {}, {}, sink};
  for (FigureFormat format : formats) {
    if (format == FigureFormat::png) {
      figure.rgb = picture();
    } else {
      auto text = svg(spec);
      if (!text) return tl::unexpected(name + ".svg: " + text.error());
      figure.svg = std::move(*text);
    }
  }
  return storing_->add(std::move(figure));
}

tl::expected<void, std::string> Plotter::stored() {
  return storing_->done();
}

tl::expected<std::string, std::string> Plotter::svg(const PlotSpec& spec) const {
  // MathGL writes SVG only to a file: a private temp file, read back and removed. The name must
  // end in ".svg": MathGL gzips when it ends in 'z'. Its SVG writer sets the process's
  // LC_NUMERIC (two threads writing at once gave empty files), one more reason for the turn.
  char path[] = "/tmp/boomsim-figure-XXXXXX.svg";
  const int fd = mkstemps(path, 4);
  if (fd < 0) return tl::unexpected(std::string("cannot create a temp file for the SVG"));
  close(fd);
  {
    const auto turn = mathgl_turn();
    graph_->WriteSVG(path, spec.title.c_str());
  }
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
