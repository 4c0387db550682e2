// remux_faststart and probe_mp4 on libavformat 59 (FFmpeg 5.1).
#include "render/mp4.h"

#include <cstdint>
#include <fstream>
#include <memory>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixdesc.h>
}

namespace boomsim::render {
namespace {

std::string av_error(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

struct InputCloser {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
using Input = std::unique_ptr<AVFormatContext, InputCloser>;

tl::expected<Input, std::string> open_input(const std::filesystem::path& file) {
  AVFormatContext* raw = nullptr;
  if (int e = avformat_open_input(&raw, file.c_str(), nullptr, nullptr); e < 0) {
    return tl::unexpected("cannot open " + file.string() + ": " + av_error(e));
  }
  Input in(raw);
  if (int e = avformat_find_stream_info(in.get(), nullptr); e < 0) {
    return tl::unexpected("cannot read the streams of " + file.string() + ": " + av_error(e));
  }
  return in;
}

}  // namespace

tl::expected<void, std::string> remux_faststart(const std::filesystem::path& in_path,
                                                const std::filesystem::path& out_path) {
  auto in = open_input(in_path);
  if (!in) return tl::unexpected(in.error());
  AVFormatContext* out = nullptr;
  if (int e = avformat_alloc_output_context2(&out, nullptr, "mp4", out_path.c_str()); e < 0) {
    return tl::unexpected("cannot create " + out_path.string() + ": " + av_error(e));
  }
  auto close_out = [&] {
    if (!(out->oformat->flags & AVFMT_NOFILE)) avio_closep(&out->pb);
    avformat_free_context(out);
  };
  auto fail = [&](const std::string& what, int e) {
    close_out();
    return tl::unexpected(what + " " + out_path.string() + ": " + av_error(e));
  };
  for (unsigned i = 0; i < (*in)->nb_streams; ++i) {
    AVStream* s = avformat_new_stream(out, nullptr);
    if (!s) return fail("cannot add a stream to", AVERROR(ENOMEM));
    if (int e = avcodec_parameters_copy(s->codecpar, (*in)->streams[i]->codecpar); e < 0) {
      return fail("cannot copy stream parameters into", e);
    }
    s->codecpar->codec_tag = 0;
    s->time_base = (*in)->streams[i]->time_base;
    s->avg_frame_rate = (*in)->streams[i]->avg_frame_rate;
  }
  if (int e = avio_open(&out->pb, out_path.c_str(), AVIO_FLAG_WRITE); e < 0) {
    avformat_free_context(out);
    return tl::unexpected("cannot open " + out_path.string() + " for writing: " + av_error(e));
  }
  AVDictionary* options = nullptr;
  av_dict_set(&options, "movflags", "+faststart", 0);
  const int header = avformat_write_header(out, &options);
  av_dict_free(&options);
  if (header < 0) return fail("cannot write the header of", header);
  AVPacket* packet = av_packet_alloc();
  int e = 0;
  while ((e = av_read_frame(in->get(), packet)) >= 0) {
    const AVStream* from = (*in)->streams[packet->stream_index];
    const AVStream* to = out->streams[packet->stream_index];
    av_packet_rescale_ts(packet, from->time_base, to->time_base);
    packet->pos = -1;
    if (int w = av_interleaved_write_frame(out, packet); w < 0) {
      av_packet_free(&packet);
      return fail("cannot write a packet to", w);
    }
  }
  av_packet_free(&packet);
  if (e != AVERROR_EOF) return fail("cannot read all packets for", e);
  if (int t = av_write_trailer(out); t < 0) return fail("cannot finish", t);
  const int closed = avio_closep(&out->pb);
  avformat_free_context(out);
  if (closed < 0) {
    return tl::unexpected("cannot close " + out_path.string() + ": " + av_error(closed));
  }
  return {};
}

tl::expected<Mp4Info, std::string> probe_mp4(const std::filesystem::path& file) {
  auto in = open_input(file);
  if (!in) return tl::unexpected(in.error());
  const int index = av_find_best_stream(in->get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (index < 0) return tl::unexpected(file.string() + " holds no video stream");
  const AVStream* s = (*in)->streams[index];
  const AVCodecParameters* p = s->codecpar;
  Mp4Info info;
  info.codec = avcodec_get_name(p->codec_id);
  if (const char* profile = avcodec_profile_name(p->codec_id, p->profile)) info.profile = profile;
  if (const char* format = av_get_pix_fmt_name(static_cast<AVPixelFormat>(p->format))) {
    info.pixel_format = format;
  }
  info.width = p->width;
  info.height = p->height;
  info.frames = s->nb_frames;
  info.fps = av_q2d(s->avg_frame_rate);
  info.duration = (*in)->duration > 0 ? static_cast<double>((*in)->duration) / AV_TIME_BASE : 0;

  std::ifstream bytes(file, std::ios::binary);
  std::uint64_t offset = 0;
  while (bytes) {
    unsigned char head[16];
    bytes.seekg(static_cast<std::streamoff>(offset));
    if (!bytes.read(reinterpret_cast<char*>(head), 8)) break;
    std::uint64_t size =
        (std::uint64_t{head[0]} << 24) | (head[1] << 16) | (head[2] << 8) | head[3];
    const std::string type(reinterpret_cast<char*>(head) + 4, 4);
    if (size == 1) {
      if (!bytes.read(reinterpret_cast<char*>(head) + 8, 8)) break;
      size = 0;
      for (int i = 8; i < 16; ++i) size = (size << 8) | head[i];
    }
    if (type == "moov") {
      info.index_at_front = true;
      break;
    }
    if (type == "mdat" || size < 8) break;
    offset += size;
  }
  return info;
}

std::string h264_encoder_description() {
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  return std::string(codec ? codec->name : "no libx264 encoder") + " via " LIBAVCODEC_IDENT +
         " (OpenCV VideoWriter, avc1)";
}

}  // namespace boomsim::render
